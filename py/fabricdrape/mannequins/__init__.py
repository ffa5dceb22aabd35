"""Parametric mannequins: bodies and dress forms from ISO 8559-1 measurements.

    >>> from fabricdrape import mannequins
    >>> body = mannequins.generate(height=180, bust_girth=100, waist_girth=90, hip_girth=104)
    >>> form = mannequins.get(38, kind="dress-form")   # committed library, EN 13402 size 38
    >>> mannequins.measure_girths(body)["bust_girth"]  # cm, tape-style     # doctest: +SKIP
    >>> arm_up = mannequins.posable(mannequins.get(38), pose_deg={"shoulder_l": (0, 0, 40)})  # doctest: +SKIP

posable.py makes a generated body a posable multibody obstacle (joint angles set or
prescribed over time). See measurements.py for the names, defaults, rules and the size chart, generator.py for the
geometry, library.py for the committed files and their rebuild
(``python -m fabricdrape.mannequins build``).
"""

from .generator import ARM_ABDUCTION_DEG, BODY_PARTS, DRESS_FORM_PARTS, generate
from .library import get
from .measure import measure_girths
from .measurements import FIELDS, SIZE_CHART
from .posable import JOINTS, SEGMENTS, PosableMannequin, posable

__all__ = ["generate", "get", "measure_girths", "FIELDS", "SIZE_CHART", "BODY_PARTS",
           "DRESS_FORM_PARTS", "ARM_ABDUCTION_DEG", "posable", "PosableMannequin", "JOINTS", "SEGMENTS"]
