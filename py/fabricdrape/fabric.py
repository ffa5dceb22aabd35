"""The measured fabric: ``Fabric``, a validated orthotropic shell material in SI units.

The numbers live in the C++ core (``fabricdrape._core.Fabric``, cpp/fabricdrape/fabric/);
this class gives it a Pythonic surface: keyword construction with every problem reported at
once, angles in degrees, numpy tensors. Formulas: Wu, Au & Yuen 2003 (the seed paper),
eqs. 7-18, restated in docs/fabric-model.md.
"""

from __future__ import annotations

import math
from numbers import Real
from typing import Any

import numpy as np

from . import _core
from .errors import InvalidInputError

#: Inputs of a Fabric, in SI, in the order they are printed.
INPUT_NAMES = ("rho", "D1", "D2", "Ds", "nu1", "nu2", "H1", "H2", "Hs",
               "mu1", "mu2", "thickness_m", "friction")
_REQUIRED = INPUT_NAMES[:9]
_UNITS = {"rho": "kg/m^2", "D1": "N/m", "D2": "N/m", "Ds": "N/m", "H1": "N*m", "H2": "N*m",
          "Hs": "N*m", "thickness_m": "m"}

_KES_NAMES = ("W", "B1", "B2", "G", "EMT1", "EMT2", "LT1", "LT2", "D1", "D2", "Fm",
              "nu1", "nu2", "D45", "Hs", "B45", "T", "friction")
_BIAS_NAMES = ("rho", "D1", "D2", "Ds", "D45", "H1", "H2", "H45", "mu1", "mu2",
               "thickness_m", "friction")


def _number(context: str, field: str, value: Any, problems: list[str]) -> float | None:
    """``value`` as float, or None after appending a problem naming ``field``."""
    if isinstance(value, bool) or not isinstance(value, Real):
        try:
            if isinstance(value, (str, bytes)) or isinstance(value, bool):
                raise TypeError
            value = float(value)  # numpy scalars and 0-d arrays
        except (TypeError, ValueError):
            problems.append(f"{field} = {value!r}: must be a number")
            return None
    return float(value)


def _raise(context: str, problems: list[str]) -> None:
    if problems:
        n = len(problems)
        raise InvalidInputError(
            f"{context}: {n} problem{'s' if n > 1 else ''}\n  " + "\n  ".join(problems))


def _collect(context: str, names: tuple[str, ...], kwargs: dict[str, Any],
             required: tuple[str, ...] = ()) -> dict[str, float]:
    """Numbers of ``kwargs`` checked against ``names``; raises listing every problem."""
    problems = []
    for key in kwargs:
        if key not in names:
            problems.append(f"{key}: unknown field (known: {', '.join(names)})")
    for key in required:
        if kwargs.get(key) is None:
            unit = _UNITS.get(key, "dimensionless")
            problems.append(f"{key} = missing: required ({unit})")
    out = {}
    for key, value in kwargs.items():
        if key in names and value is not None:
            x = _number(context, key, value, problems)
            if x is not None:
                out[key] = x
    _raise(context, problems)
    return out


class Fabric:
    """A validated orthotropic fabric (immutable), SI units.

    Args (keyword only):
        rho: areal density, kg/m^2.
        D1, D2: tensile moduli along warp and weft, N/m.
        Ds: in-plane shear modulus, N/m (N12 = Ds * gamma12).
        nu1, nu2: Poisson ratios (eps2 = -nu1 eps1 under a warp load).
        H1, H2: bending moduli along warp and weft, N*m.
        Hs: twisting modulus, N*m (M12 = Hs * 2 kappa12).
        mu1, mu2: bending Poisson ratios, default 0 (neglected by the seed).
        thickness_m: thickness, m, optional (contact offset).
        friction: Coulomb friction coefficient against bodies, optional.
        name: a label, optional.

    Raises:
        InvalidInputError (a ValueError) naming every missing, non-numeric or invalid field.
    """

    __slots__ = ("_native", "_name", "_source")

    def __init__(self, *, name: str | None = None, source: str | None = None, **kwargs: Any):
        values = _collect("fabric", INPUT_NAMES, kwargs, _REQUIRED)
        moduli = _core.FabricModuli()
        for key, value in values.items():
            setattr(moduli, key, value)
        self._native = _core.Fabric(moduli)
        self._name = name
        self._source = source

    @classmethod
    def _wrap(cls, native: "_core.Fabric", name: str | None = None,
              source: str | None = None) -> "Fabric":
        obj = cls.__new__(cls)
        obj._native = native
        obj._name = name
        obj._source = source
        return obj

    @classmethod
    def from_kes(cls, *, name: str | None = None, source: str | None = None,
                 **kes: Any) -> "Fabric":
        """From Kawabata KES-F values in lab units, named as in KES.

        W (mg/cm^2), B1, B2 (gf*cm^2/cm), G (gf/(cm*deg)); per direction EMT1/EMT2 (%,
        with optional LT1/LT2: D = LT*Fm/EMT, else D = Fm/EMT) or D1/D2 (N/m); Fm (gf/cm,
        default 500); nu1 (nu2 defaults to nu1*D2/D1) or D45 (N/m, seed eq. 17); Hs (N*m) or
        B45 (gf*cm^2/cm, seed eq. 18); T (mm), friction.
        """
        values = _collect("KES measurements", _KES_NAMES, kes, ("W", "B1", "B2", "G"))
        k = _core.KesMeasurements()
        for key, value in values.items():
            setattr(k, key, value)
        return cls._wrap(_core.Fabric.from_kes(k), name, source)

    @classmethod
    def from_bias(cls, *, name: str | None = None, source: str | None = None,
                  **bias: Any) -> "Fabric":
        """From warp, weft and 45-degree moduli in SI: rho, D1, D2, Ds, D45 (N/m), H1, H2,
        H45 (N*m), optional mu1, mu2, thickness_m, friction. nu1, nu2 and Hs follow from seed
        eqs. 17 and 18; data that give nu1*nu2 >= 1 or no positive Hs are refused."""
        values = _collect("45-degree measurements", _BIAS_NAMES, bias,
                          ("rho", "D1", "D2", "Ds", "D45", "H1", "H2", "H45"))
        b = _core.BiasMeasurements()
        for key, value in values.items():
            setattr(b, key, value)
        return cls._wrap(_core.Fabric.from_bias(b), name, source)

    # --- inputs -----------------------------------------------------------------------------
    def __getattr__(self, key: str) -> Any:
        if key in INPUT_NAMES:
            return getattr(self._native.moduli, key)
        raise AttributeError(f"Fabric has no attribute {key!r}")

    def __setattr__(self, key: str, value: Any) -> None:
        if key in Fabric.__slots__ and not hasattr(self, key):
            object.__setattr__(self, key, value)
        else:
            raise AttributeError("Fabric is immutable; use Fabric.replace(...) for a variant")

    @property
    def name(self) -> str | None:
        """The fabric's label, if it has one."""
        return self._name

    @property
    def source(self) -> str | None:
        """Where the numbers come from, if known."""
        return self._source

    @property
    def native(self) -> "_core.Fabric":
        """The C++ object, for the engine."""
        return self._native

    def inputs(self) -> dict[str, float | None]:
        """The SI inputs as a dict (keys INPUT_NAMES)."""
        return {k: getattr(self, k) for k in INPUT_NAMES}

    def replace(self, *, name: str | None = None, **changes: Any) -> "Fabric":
        """A new Fabric with some inputs changed (SI), named ``name`` (default: this name)."""
        values = self.inputs() | changes
        return Fabric(name=name or self._name, source=self._source,
                      **{k: v for k, v in values.items() if v is not None})

    def with_bending_scale(self, scale: float) -> "Fabric":
        """H1, H2 and Hs multiplied by ``scale`` (the seed's Example 2 uses 5, 1 and 1/5)."""
        problems: list[str] = []
        s = _number("bending scale", "bending_scale", scale, problems)
        if s is not None and not (math.isfinite(s) and s > 0):
            problems.append(f"bending_scale = {scale!r}: must be a finite number > 0")
        _raise("bending scale", problems)
        label = f"{self._name} (bending x{s:g})" if self._name else None
        return self.replace(name=label, H1=self.H1 * s, H2=self.H2 * s, Hs=self.Hs * s)

    # --- derived quantities -----------------------------------------------------------------
    def C_membrane(self) -> np.ndarray:
        """Membrane tensor C_G, 3x3, Voigt [11, 22, 12] with engineering shear, N/m."""
        return np.array(self._native.C_membrane())

    def C_bending(self) -> np.ndarray:
        """Bending tensor C_B, 3x3, Voigt [11, 22, 12] with twist 2 kappa12, N*m."""
        return np.array(self._native.C_bending())

    def D_theta(self, angle_deg: float) -> float:
        """Tensile modulus of a strip at ``angle_deg`` from warp, N/m (seed eq. 15)."""
        return self._native.D_theta(math.radians(angle_deg))

    def H_theta(self, angle_deg: float) -> float:
        """Bending modulus of a strip at ``angle_deg`` from warp, N*m (seed eq. 16)."""
        return self._native.H_theta(math.radians(angle_deg))

    def nu_theta(self, angle_deg: float) -> float:
        """Poisson ratio of a strip at ``angle_deg`` from warp (contraction across it)."""
        return self._native.nu_theta(math.radians(angle_deg))

    def bending_length_m(self, angle_deg: float = 0.0) -> float:
        """Bending length (H_theta / (rho g))^(1/3) at ``angle_deg`` from warp, m."""
        return self._native.bending_length_m(math.radians(angle_deg))

    @property
    def D45(self) -> float:
        """Tensile modulus of a 45-degree strip, N/m."""
        return self._native.D45()

    @property
    def H45(self) -> float:
        """Bending modulus of a 45-degree strip, N*m."""
        return self._native.H45()

    @property
    def reciprocity_mismatch(self) -> float:
        """|nu1 D2 - nu2 D1| / max(|nu1 D2|, |nu2 D1|) (0 for reciprocal data, seed eq. 5)."""
        return self._native.reciprocity_mismatch()

    def validate(self) -> list[str]:
        """Checks the inputs again and returns the non-fatal warnings (empty when clean).

        Raises InvalidInputError if the inputs break a rule (cannot happen for a Fabric that
        was constructed, since construction validates)."""
        problems = _core.check_moduli(self._native.moduli)
        _raise("fabric", problems)
        return list(self._native.warnings())

    def summary(self) -> dict[str, Any]:
        """Inputs and derived quantities, JSON-ready (the keys of ``fabric show --json``)."""
        out: dict[str, Any] = {"name": self._name, "source": self._source}
        out |= self.inputs()
        out |= {
            "D45": self.D45,
            "H45": self.H45,
            "bending_length_1_m": self.bending_length_m(0.0),
            "bending_length_2_m": self.bending_length_m(90.0),
            "reciprocity_mismatch": self.reciprocity_mismatch,
            "warnings": self.validate(),
        }
        return out

    def __repr__(self) -> str:
        label = f"{self._name!r}, " if self._name else ""
        return (f"Fabric({label}rho={self.rho:g} kg/m^2, D1={self.D1:g}, D2={self.D2:g}, "
                f"Ds={self.Ds:g} N/m, H1={self.H1:.3g}, H2={self.H2:.3g}, Hs={self.Hs:.3g} N*m)")
