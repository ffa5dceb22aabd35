"""Schema of fabric files: every key's kind, unit, default and meaning.

A fabric entry is a table (TOML or JSON) with a ``model`` that says which measurements it
holds:

- ``moduli``: the seed paper's moduli (Wu, Au & Yuen 2003, Tables I-IV) -- rho, D1, D2, Ds,
  nu1, nu2, H1, H2, Hs, optional mu1, mu2, thickness_m, friction;
- ``kes``: Kawabata KES-F values in lab units (W, B1, B2, G, EMT1/EMT2 with LT1/LT2 or D1/D2,
  nu1 or D45, Hs or B45, T, friction), converted by ``Fabric.from_kes``;
- ``bias``: warp, weft and 45-degree moduli (D45, H45 instead of nu1, nu2, Hs; seed eqs. 17-18).

For ``moduli`` and ``bias`` entries a ``units`` table may give any field a unit other than
its SI default (for example ``units = { H1 = "uN*m" }``); the value is converted to SI on
input and nowhere else. KES entries use the fixed KES units listed below.
"""

from __future__ import annotations

from dataclasses import dataclass

#: Units accepted per physical kind, with their factor to the SI unit (first entry).
UNITS: dict[str, dict[str, float]] = {
    "areal_density": {"kg/m^2": 1.0, "g/m^2": 1e-3, "mg/cm^2": 1e-2},
    "force_per_length": {"N/m": 1.0, "gf/cm": 0.980665, "kN/m": 1e3},
    # a shear stiffness per degree of shear angle, as KES reports G
    "shear_per_angle": {"N/m": 1.0, "gf/(cm*deg)": 0.980665 * 57.29577951308232},
    "bending_moment": {
        "N*m": 1.0,
        "mN*m": 1e-3,
        "uN*m": 1e-6,
        "gf*cm^2/cm": 9.80665e-5,
    },
    "length": {"m": 1.0, "mm": 1e-3, "cm": 1e-2},
    "dimensionless": {"1": 1.0},
}


@dataclass(frozen=True)
class Field:
    """One key of a fabric entry."""

    kind: str  #: a key of UNITS
    required: bool
    doc: str
    default: float | None = None


_MODULI = {
    "rho": Field("areal_density", True, "areal density (mass per area)"),
    "D1": Field("force_per_length", True, "tensile modulus along the warp"),
    "D2": Field("force_per_length", True, "tensile modulus along the weft"),
    "Ds": Field("shear_per_angle", True, "in-plane shear modulus, N12 = Ds * gamma12"),
    "nu1": Field("dimensionless", True, "Poisson ratio: eps2 = -nu1 eps1 under warp load"),
    "nu2": Field("dimensionless", True, "Poisson ratio: eps1 = -nu2 eps2 under weft load"),
    "H1": Field("bending_moment", True, "bending modulus along the warp (moment/width/curvature)"),
    "H2": Field("bending_moment", True, "bending modulus along the weft"),
    "Hs": Field("bending_moment", True, "twisting modulus, M12 = Hs * 2 kappa12"),
    "mu1": Field("dimensionless", False, "bending Poisson ratio, warp (seed eq. 6)", 0.0),
    "mu2": Field("dimensionless", False, "bending Poisson ratio, weft", 0.0),
    "thickness_m": Field("length", False, "thickness used as contact offset"),
    "friction": Field("dimensionless", False, "Coulomb friction coefficient against bodies"),
}

_BIAS = {
    k: v for k, v in _MODULI.items() if k not in ("nu1", "nu2", "Hs")
} | {
    "D45": Field("force_per_length", True, "tensile modulus of a strip cut at 45 degrees"),
    "H45": Field("bending_moment", True, "bending modulus of a strip cut at 45 degrees"),
}

#: KES fields (kind "kes") in their fixed lab units.
KES_UNITS: dict[str, str] = {
    "W": "mg/cm^2",
    "B1": "gf*cm^2/cm",
    "B2": "gf*cm^2/cm",
    "G": "gf/(cm*deg)",
    "EMT1": "%",
    "EMT2": "%",
    "LT1": "1",
    "LT2": "1",
    "D1": "N/m",
    "D2": "N/m",
    "Fm": "gf/cm",
    "nu1": "1",
    "nu2": "1",
    "D45": "N/m",
    "Hs": "N*m",
    "B45": "gf*cm^2/cm",
    "T": "mm",
    "friction": "1",
}

_KES = {
    "W": Field("kes", True, "mass per area"),
    "B1": Field("kes", True, "bending rigidity, warp"),
    "B2": Field("kes", True, "bending rigidity, weft"),
    "G": Field("kes", True, "shear stiffness"),
    "EMT1": Field("kes", False, "extension at Fm along warp (or give D1)"),
    "EMT2": Field("kes", False, "extension at Fm along weft (or give D2)"),
    "LT1": Field("kes", False, "tensile linearity, warp (energy-equivalent modulus)"),
    "LT2": Field("kes", False, "tensile linearity, weft"),
    "D1": Field("kes", False, "tensile modulus along warp (instead of EMT1)"),
    "D2": Field("kes", False, "tensile modulus along weft (instead of EMT2)"),
    "Fm": Field("kes", False, "KES maximum load", 500.0),
    "nu1": Field("kes", False, "Poisson ratio, warp (or give D45)"),
    "nu2": Field("kes", False, "Poisson ratio, weft (default nu1*D2/D1)"),
    "D45": Field("kes", False, "45-degree tensile modulus (instead of nu1)"),
    "Hs": Field("kes", False, "twisting modulus (or give B45)"),
    "B45": Field("kes", False, "45-degree bending rigidity"),
    "T": Field("kes", False, "thickness"),
    "friction": Field("kes", False, "Coulomb friction coefficient"),
}

#: Fields of each model.
MODELS: dict[str, dict[str, Field]] = {"moduli": _MODULI, "bias": _BIAS, "kes": _KES}

#: Keys every entry may carry besides its model's fields.
META_KEYS: dict[str, str] = {
    "model": "which measurements the entry holds: moduli (default), kes or bias",
    "name": "the fabric's name",
    "description": "free text",
    "source": "provenance: where the numbers come from",
    "units": "table of field -> unit for fields not in their SI unit (moduli, bias)",
    "notes": "free text",
}


def si_unit(kind: str) -> str:
    """The SI unit of a kind, e.g. ``si_unit("bending_moment") == "N*m"``."""
    return next(iter(UNITS[kind]))


def describe() -> str:
    """The schema as text, for ``fabricdrape fabric schema``."""
    lines = ["Fabric entry keys (TOML or JSON).", ""]
    for key, doc in META_KEYS.items():
        lines.append(f"  {key:12s} {doc}")
    for model, fields in MODELS.items():
        lines += ["", f"model = \"{model}\":"]
        for key, f in fields.items():
            if model == "kes":
                unit = KES_UNITS[key]
            else:
                unit = " | ".join(UNITS[f.kind])
            req = "required" if f.required else (
                f"default {f.default}" if f.default is not None else "optional")
            lines.append(f"  {key:12s} [{unit}] {req}: {f.doc}")
    return "\n".join(lines)
