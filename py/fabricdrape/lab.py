"""The virtual textile lab: the standard fabric tests, simulated on the engine's own energies.

Each test cuts a specimen of a ``fabricdrape.Fabric`` (a strip or square on the engine's
mesh, warp at ``angle_deg`` from the specimen's length), applies the test's boundary
conditions and loads, and finds the static equilibrium with the engine's Newton solver
(cpp/fabricdrape/sim/static_solver.hpp) on its membrane, bending and gravity terms. The
closed-form moduli of the seed paper (Wu, Au & Yuen 2003, eqs. 9-16: ``Fabric.D_theta``,
``H_theta``, ...) are not used to compute any result: they are what the lab is checked
against (tests/python/test_lab.py).

    >>> from fabricdrape import fabrics, lab
    >>> round(lab.tensile(fabrics.get("cotton-1"), 0)["D_N_per_m"])  # N/m
    3475

Angles are in degrees here (radians in the C++ core). Every function validates its
arguments and raises InvalidInputError naming each bad one; SimulationError if an
equilibrium is not found. Results are dicts in SI units with the unit in each key.
"""

from __future__ import annotations

import math
from numbers import Integral, Real
from typing import Any

from . import _core
from .errors import InvalidInputError
from .fabric import Fabric

__all__ = ["tensile", "shear", "bending", "twisting", "cantilever", "bending_length"]


def _check(context: str, fabric: Any, numbers: dict[str, tuple[Any, str]],
           integers: dict[str, tuple[Any, int]]) -> None:
    """Raises InvalidInputError listing every bad argument.

    ``numbers``: name -> (value, rule) with rule "finite", "positive" or "optional-positive";
    ``integers``: name -> (value, minimum)."""
    problems = []
    if not isinstance(fabric, Fabric):
        problems.append(f"fabric = {fabric!r}: must be a fabricdrape.Fabric")
    for name, (value, rule) in numbers.items():
        if rule == "optional-positive" and value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, Real) or not math.isfinite(value):
            problems.append(f"{name} = {value!r}: must be a finite number")
        elif rule.endswith("positive") and not value > 0:
            problems.append(f"{name} = {value!r}: must be > 0")
    for name, (value, minimum) in integers.items():
        if isinstance(value, bool) or not isinstance(value, Integral) or value < minimum:
            problems.append(f"{name} = {value!r}: must be an integer >= {minimum}")
    if problems:
        n = len(problems)
        raise InvalidInputError(f"{context}: {n} problem{'s' if n > 1 else ''}\n  "
                                + "\n  ".join(problems))


def _fields(result: Any, names: tuple[str, ...]) -> dict[str, Any]:
    return {name: getattr(result, name) for name in names}


def tensile(fabric: Fabric, angle_deg: float, *, length_m: float = 0.1, width_m: float = 0.02,
            nx: int = 21, ny: int = 5, strain: float = 1e-4) -> dict[str, Any]:
    """Strip tensile test: a ``length_m`` x ``width_m`` strip (nx x ny nodes) pulled along its
    length by +-``strain`` (engineering), ends held only axially, out of plane locked.

    Returns ``D_N_per_m`` (reaction per rest width over engineering strain, central
    difference: the small-strain modulus), ``nu`` (-width strain / strain at mid-length),
    ``shear_coupling``, ``newton_iterations``, ``residual``, ``angle_deg``."""
    _check("lab.tensile", fabric,
           {"angle_deg": (angle_deg, "finite"), "length_m": (length_m, "positive"),
            "width_m": (width_m, "positive"), "strain": (strain, "positive")},
           {"nx": (nx, 3), "ny": (ny, 3)})
    o = _core.TensileOptions()
    o.length_m, o.width_m, o.nx, o.ny, o.strain = length_m, width_m, nx, ny, strain
    r = _core.tensile_test(fabric.native, math.radians(angle_deg), o)
    out = _fields(r, ("D_N_per_m", "nu", "shear_coupling", "newton_iterations", "residual"))
    return out | {"angle_deg": float(angle_deg)}


def shear(fabric: Fabric, *, size_m: float = 0.05, n: int = 11,
          gamma: float = 1e-4) -> dict[str, Any]:
    """Simple shear of a square patch (n x n nodes, warp along an edge): every boundary node
    moved by u = gamma * y, interior free, out of plane locked.

    Returns ``Ds_N_per_m`` (from the energy, E = A Ds gamma^2 / 2), ``Ds_reaction_N_per_m``
    (from the grip force on the top edge), ``newton_iterations``, ``residual``."""
    _check("lab.shear", fabric, {"size_m": (size_m, "positive"), "gamma": (gamma, "positive")},
           {"n": (n, 3)})
    o = _core.ShearOptions()
    o.size_m, o.n, o.gamma = size_m, n, gamma
    r = _core.shear_test(fabric.native, o)
    return _fields(r, ("Ds_N_per_m", "Ds_reaction_N_per_m", "newton_iterations", "residual"))


def bending(fabric: Fabric, angle_deg: float, *, length_m: float = 0.1, width_m: float = 0.02,
            nx: int = 41, ny: int = 9, rotation: float = 1e-3) -> dict[str, Any]:
    """Pure bending of a free strip by end couples (no clamp, so anticlastic curvature and
    the off-axis bending-twisting coupling are free: the uniaxial-moment state).

    Returns ``H_Nm`` (moment per width / axial curvature of the middle third, read from
    the node positions), ``moment_N``, ``curvature_1_m``, ``lateral_curvature_1_m``,
    ``twist_1_m``, ``newton_iterations``, ``residual``, ``angle_deg``."""
    _check("lab.bending", fabric,
           {"angle_deg": (angle_deg, "finite"), "length_m": (length_m, "positive"),
            "width_m": (width_m, "positive"), "rotation": (rotation, "positive")},
           {"nx": (nx, 7), "ny": (ny, 3)})
    o = _core.BendingTestOptions()
    o.length_m, o.width_m, o.nx, o.ny, o.rotation = length_m, width_m, nx, ny, rotation
    r = _core.bending_test(fabric.native, math.radians(angle_deg), o)
    out = _fields(r, ("H_Nm", "moment_N", "curvature_1_m", "lateral_curvature_1_m",
                      "twist_1_m", "newton_iterations", "residual"))
    return out | {"angle_deg": float(angle_deg)}


def twisting(fabric: Fabric, *, size_m: float = 0.05, n: int = 21,
             twist: float = 1e-3) -> dict[str, Any]:
    """Pure twist of a free square patch (n x n nodes, n odd) by corner forces P.

    Returns ``Hs_Nm`` (= P / (4 k), k the interior twist d2w/dxdy), ``corner_force_N``,
    ``twist_1_m``, ``newton_iterations``, ``residual``."""
    _check("lab.twisting", fabric, {"size_m": (size_m, "positive"), "twist": (twist, "positive")},
           {"n": (n, 5)})
    if isinstance(n, Integral) and not isinstance(n, bool) and n % 2 == 0:
        raise InvalidInputError(f"lab.twisting: 1 problem\n  n = {n!r}: must be odd")
    o = _core.TwistingOptions()
    o.size_m, o.n, o.twist = size_m, n, twist
    r = _core.twisting_test(fabric.native, o)
    return _fields(r, ("Hs_Nm", "corner_force_N", "twist_1_m", "newton_iterations",
                       "residual"))


def _cantilever_options(width_m: float | None, n_length: int, n_width: int,
                        load_steps: int) -> Any:
    o = _core.CantileverOptions()
    o.width_m = 0.0 if width_m is None else width_m
    o.n_length, o.n_width, o.load_steps = n_length, n_width, load_steps
    return o


def cantilever(fabric: Fabric, overhang_m: float, angle_deg: float = 0, *,
               width_m: float | None = None, n_length: int = 40, n_width: int = 4,
               load_steps: int = 0) -> dict[str, Any]:
    """Self-weight cantilever at rest: a strip ``overhang_m`` beyond a horizontal clamp
    (three fixed node rows), n_length x n_width elements over the overhang, width
    ``width_m`` (default overhang / 5), gravity ramped in ``load_steps`` (0: automatic).

    Returns ``tip_drop_m``, ``tip_reach_m`` (from the clamp line), ``chord_angle_deg``,
    ``newton_iterations``, ``load_steps``, ``residual``."""
    _check("lab.cantilever", fabric,
           {"overhang_m": (overhang_m, "positive"), "angle_deg": (angle_deg, "finite"),
            "width_m": (width_m, "optional-positive")},
           {"n_length": (n_length, 4), "n_width": (n_width, 2), "load_steps": (load_steps, 0)})
    r = _core.cantilever_test(fabric.native, overhang_m, math.radians(angle_deg),
                              _cantilever_options(width_m, n_length, n_width, load_steps))
    out = _fields(r, ("tip_drop_m", "tip_reach_m", "newton_iterations", "load_steps",
                      "residual"))
    return out | {"chord_angle_deg": math.degrees(r.chord_angle_rad)}


def bending_length(fabric: Fabric, angle_deg: float = 0, *, width_m: float | None = None,
                   n_length: int = 40, n_width: int = 4) -> float:
    """ASTM D1388 bending length, m: half the overhang at which the line from the clamp edge
    to the tip of a simulated cantilever makes 41.5 degrees with the horizontal (found by
    bracketing and regula falsi on the overhang, each trial a ``cantilever`` with these
    resolution arguments)."""
    _check("lab.bending_length", fabric,
           {"angle_deg": (angle_deg, "finite"), "width_m": (width_m, "optional-positive")},
           {"n_length": (n_length, 4), "n_width": (n_width, 2)})
    r = _core.bending_length_test(fabric.native, math.radians(angle_deg),
                                  _cantilever_options(width_m, n_length, n_width, 0))
    return r.bending_length_m
