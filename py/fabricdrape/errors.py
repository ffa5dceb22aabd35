"""Exceptions of fabricdrape.

``InvalidInputError`` (a ValueError) is raised for any input that breaks a rule; its message
names every offending field, its value and the rule. ``SimulationError`` (a RuntimeError) is
raised when a computation cannot go on (a diverged integration); it says which call failed.
Both come from the C++ core, which never aborts the interpreter.
"""

from ._core import InvalidInputError, SimulationError

__all__ = ["InvalidInputError", "SimulationError"]
