"""Body measurements of the generated mannequins: names, defaults, rules, size chart.

Names follow ISO 8559-1:2017 ("Size designation of clothes - Anthropometric definitions for
body measurement"); all values are in centimetres. Girths are tape measurements: a tape held
horizontally bridges concavities (between the breasts, over the lumbar hollow), so a girth is
the perimeter of the convex hull of the horizontal section at its landmark height.

Landmark heights (``*_height``, cm above the floor) are not in a size chart; their defaults
are fractions of the body height for a standing woman (proportions after the ISO 7250-1 /
CAESAR-style means for women of about 168 cm: bust point at 0.722 H, waist at 0.625 H, hip
at 0.505 H, crotch at 0.46 H). Each can be given.

Size chart (``SIZE_CHART``): EN 13402-3 designates women's sizes by bust and hip girth
control dimensions in steps of 4 cm (6 cm above 100-104 cm bust); the German (DOB) size
numbers 34-46 of the common German charts map onto these steps. The anchor, size 38 =
bust 88 / waist 72 / hip 97 cm at height 168 cm, is the one this project's issue gives; sizes
step bust / waist / hip by 4 cm up to 42 and by 6 cm above, the "approximately" of the issue
(German retail charts, e.g. the DOB tables of the Hohenstein-derived charts, differ by about
1 cm in hip steps). Height stays 168 cm for every size (the German charts use one height
for the standard sizes 34-46; short and long sizes are separate series).
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Callable, Dict

from ..errors import InvalidInputError

#: EN 13402 / German DOB size -> (height, bust, waist, hip) in cm. See the module docstring.
SIZE_CHART: Dict[int, tuple] = {
    34: (168.0, 80.0, 64.0, 89.0),
    36: (168.0, 84.0, 68.0, 93.0),
    38: (168.0, 88.0, 72.0, 97.0),
    40: (168.0, 92.0, 76.0, 101.0),
    42: (168.0, 96.0, 80.0, 105.0),
    44: (168.0, 102.0, 86.0, 111.0),
    46: (168.0, 108.0, 92.0, 117.0),
}

#: The girths the generator calibrates and ``measure_girths`` measures, with the landmark
#: height field of each.
GIRTH_LANDMARKS: Dict[str, str] = {
    "bust_girth": "bust_height",
    "underbust_girth": "underbust_height",
    "waist_girth": "waist_height",
    "high_hip_girth": "high_hip_height",
    "hip_girth": "hip_height",
    "neck_girth": "neck_height",
}

M = Dict[str, float]

# name -> (default from the already resolved values, description). Order matters: a default
# may use only names above it.
_FIELDS: Dict[str, tuple] = {
    "height": (lambda m: 168.0, "stature, floor to the top of the head"),
    "bust_girth": (lambda m: 88.0 * m["height"] / 168.0, "horizontal girth over the bust points"),
    "waist_girth": (lambda m: 72.0 * m["height"] / 168.0, "horizontal girth at the natural waist"),
    "hip_girth": (lambda m: 97.0 * m["height"] / 168.0, "horizontal girth over the buttocks (max)"),
    "underbust_girth": (lambda m: m["bust_girth"] * 75.0 / 88.0, "horizontal girth just below the breasts"),
    "high_hip_girth": (lambda m: m["waist_girth"] + 0.6 * (m["hip_girth"] - m["waist_girth"]),
                       "horizontal girth between waist and hip"),
    "neck_girth": (lambda m: 34.0 * m["height"] / 168.0 + 0.2 * (m["bust_girth"] - 88.0 * m["height"] / 168.0),
                   "girth of the neck below the larynx"),
    "head_girth": (lambda m: 56.0 + 0.05 * (m["height"] - 168.0), "maximum head girth above the brows"),
    "shoulder_width": (lambda m: 38.0 * m["height"] / 168.0 + 0.1 * (m["bust_girth"] - 88.0 * m["height"] / 168.0),
                       "straight distance between the acromion points"),
    "arm_length": (lambda m: 0.35 * m["height"], "acromion over the elbow to the wrist"),
    "upper_arm_girth": (lambda m: 28.0 * m["height"] / 168.0 + 0.4 * (m["bust_girth"] - 88.0 * m["height"] / 168.0),
                        "girth of the upper arm, midway shoulder-elbow"),
    "wrist_girth": (lambda m: 15.5 * m["height"] / 168.0 + 0.05 * (m["bust_girth"] - 88.0 * m["height"] / 168.0),
                    "girth of the wrist over the ulna styloid"),
    "thigh_girth": (lambda m: 56.0 * m["height"] / 168.0 + 0.55 * (m["hip_girth"] - 97.0 * m["height"] / 168.0),
                    "girth of the thigh just below the crotch"),
    "knee_girth": (lambda m: 37.0 * m["height"] / 168.0 + 0.25 * (m["hip_girth"] - 97.0 * m["height"] / 168.0),
                   "girth of the knee"),
    "calf_girth": (lambda m: 35.0 * m["height"] / 168.0 + 0.25 * (m["hip_girth"] - 97.0 * m["height"] / 168.0),
                   "maximum girth of the calf"),
    "ankle_girth": (lambda m: 22.0 * m["height"] / 168.0, "minimum girth above the ankle bones"),
    "inside_leg_length": (lambda m: 0.46 * m["height"], "crotch to floor"),
    "neck_height": (lambda m: 0.845 * m["height"], "height of the neck girth"),
    "shoulder_height": (lambda m: 0.815 * m["height"], "acromion height"),
    "bust_height": (lambda m: 0.722 * m["height"], "bust point height"),
    "underbust_height": (lambda m: 0.675 * m["height"], "height of the underbust girth"),
    "waist_height": (lambda m: 0.625 * m["height"], "natural waist height"),
    "high_hip_height": (lambda m: 0.565 * m["height"], "height of the high hip girth"),
    "hip_height": (lambda m: 0.505 * m["height"], "height of the hip girth"),
    "knee_height": (lambda m: 0.285 * m["height"], "height of the knee joint centre"),
}

#: Every accepted measurement name (cm).
FIELDS = tuple(_FIELDS)

# Plausibility rules: (description, predicate on the resolved set, fields named).
_RATIO_RULES = [
    ("height", lambda m: 100.0 <= m["height"] <= 230.0, "must be within 100..230 cm"),
    ("waist_girth", lambda m: m["waist_girth"] <= 1.5 * m["hip_girth"], "must be <= 1.5 x hip_girth"),
    ("waist_girth", lambda m: m["waist_girth"] <= 1.5 * m["bust_girth"], "must be <= 1.5 x bust_girth"),
    ("hip_girth", lambda m: m["hip_girth"] <= 2.0 * m["waist_girth"], "must be <= 2 x waist_girth"),
    ("underbust_girth", lambda m: m["underbust_girth"] <= m["bust_girth"], "must be <= bust_girth"),
    ("underbust_girth", lambda m: m["underbust_girth"] >= m["bust_girth"] - 35.0, "must be >= bust_girth - 35 cm"),
    ("high_hip_girth", lambda m: min(m["waist_girth"], m["hip_girth"]) - 5.0 <= m["high_hip_girth"]
     <= max(m["waist_girth"], m["hip_girth"]) + 5.0, "must lie between waist_girth and hip_girth (+-5 cm)"),
    ("bust_girth", lambda m: 0.35 * m["height"] <= m["bust_girth"] <= 1.0 * m["height"],
     "must be within 0.35..1.0 x height"),
    ("hip_girth", lambda m: 0.4 * m["height"] <= m["hip_girth"] <= 1.0 * m["height"], "must be within 0.4..1.0 x height"),
    ("waist_girth", lambda m: 0.3 * m["height"] <= m["waist_girth"], "must be >= 0.3 x height"),
    ("neck_girth", lambda m: 0.25 * m["bust_girth"] <= m["neck_girth"] <= 0.55 * m["bust_girth"],
     "must be within 0.25..0.55 x bust_girth"),
    ("neck_girth", lambda m: m["neck_girth"] < m["waist_girth"], "must be < waist_girth"),
    ("head_girth", lambda m: 0.28 * m["height"] <= m["head_girth"] <= 0.42 * m["height"]
     and m["head_girth"] > m["neck_girth"], "must be within 0.28..0.42 x height and > neck_girth"),
    ("shoulder_width", lambda m: 0.17 * m["height"] <= m["shoulder_width"] <= 0.29 * m["height"],
     "must be within 0.17..0.29 x height"),
    ("shoulder_width", lambda m: m["shoulder_width"] >= 0.33 * m["bust_girth"], "must be >= 0.33 x bust_girth"),
    ("arm_length", lambda m: 0.28 * m["height"] <= m["arm_length"] <= 0.42 * m["height"],
     "must be within 0.28..0.42 x height"),
    ("upper_arm_girth", lambda m: 0.17 * m["bust_girth"] <= m["upper_arm_girth"] <= 0.5 * m["bust_girth"],
     "must be within 0.17..0.5 x bust_girth"),
    ("wrist_girth", lambda m: 0.3 * m["upper_arm_girth"] <= m["wrist_girth"] <= 0.8 * m["upper_arm_girth"],
     "must be within 0.3..0.8 x upper_arm_girth"),
    ("thigh_girth", lambda m: 0.35 * m["hip_girth"] <= m["thigh_girth"] <= 0.7 * m["hip_girth"],
     "must be within 0.35..0.7 x hip_girth"),
    ("knee_girth", lambda m: 0.45 * m["thigh_girth"] <= m["knee_girth"] <= 0.95 * m["thigh_girth"],
     "must be within 0.45..0.95 x thigh_girth"),
    ("calf_girth", lambda m: 0.6 * m["knee_girth"] <= m["calf_girth"] <= 1.3 * m["knee_girth"],
     "must be within 0.6..1.3 x knee_girth"),
    ("ankle_girth", lambda m: 0.45 * m["calf_girth"] <= m["ankle_girth"] <= 0.95 * m["calf_girth"],
     "must be within 0.45..0.95 x calf_girth"),
    ("inside_leg_length", lambda m: 0.38 * m["height"] <= m["inside_leg_length"] <= 0.52 * m["height"],
     "must be within 0.38..0.52 x height"),
]

# Landmark heights must be ordered bottom to top with at least this gap (cm) between them.
_HEIGHT_ORDER = ("knee_height", "inside_leg_length", "hip_height", "high_hip_height", "waist_height",
                 "underbust_height", "bust_height", "shoulder_height", "neck_height", "height")
_MIN_GAP_CM = {("inside_leg_length", "hip_height"): 4.0, ("bust_height", "shoulder_height"): 0.07}


def resolve(given: Dict[str, object]) -> Dict[str, float]:
    """Complete ``given`` (name -> cm) with defaults and check it.

    Returns the full resolved set (every name of ``FIELDS``, floats, cm). Raises
    InvalidInputError listing every problem at once: unknown names, values that are not
    finite numbers > 0, and broken plausibility rules (each naming field, value and rule).
    """
    problems = []
    for name in given:
        if name not in _FIELDS:
            problems.append(f"{name}: unknown measurement (rule: one of {', '.join(FIELDS)})")
    for name, value in given.items():
        if name in _FIELDS and (isinstance(value, bool) or not isinstance(value, Real)
                                or not math.isfinite(float(value)) or not float(value) > 0.0):
            problems.append(f"{name} = {value!r}: must be a finite number > 0 (cm)")
    if problems:
        _raise(problems)
    m: Dict[str, float] = {}
    for name, (default, _) in _FIELDS.items():
        m[name] = float(given[name]) if name in given else float(default(m))
    for name, ok, rule in _RATIO_RULES:
        if not ok(m):
            problems.append(f"{name} = {m[name]:g}: {rule}")
    for lo, hi in zip(_HEIGHT_ORDER, _HEIGHT_ORDER[1:]):
        gap = _MIN_GAP_CM.get((lo, hi), 2.0)
        if gap < 1.0:
            gap *= m["height"]
        if not m[hi] - m[lo] >= gap:
            problems.append(f"{hi} = {m[hi]:g}: must be at least {gap:g} cm above {lo} = {m[lo]:g}")
    if problems:
        _raise(problems)
    return m


def describe(name: str) -> str:
    """One-line description of a measurement name."""
    return _FIELDS[name][1]


def size_measurements(size: int) -> Dict[str, float]:
    """The chart values (height, bust, waist, hip, cm) of an EN 13402 / German size."""
    if isinstance(size, bool) or size not in SIZE_CHART:
        raise InvalidInputError(f"size = {size!r}: must be one of {sorted(SIZE_CHART)}")
    h, b, w, hip = SIZE_CHART[size]
    return {"height": h, "bust_girth": b, "waist_girth": w, "hip_girth": hip}


def _raise(problems):
    n = len(problems)
    raise InvalidInputError(f"mannequin measurements: {n} problem{'s' if n > 1 else ''}\n  "
                            + "\n  ".join(problems))
