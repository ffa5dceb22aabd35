"""Self-checks of the native dependencies, each against an independent answer.

``run_all()`` exercises Simbody (a pendulum realized to Acceleration against -g/L sin theta)
and reports the linked SUNDIALS; further checks join as the engine gains them. Used by
``python -m fabricdrape doctor`` and by tests/python/test_doctor.py.
"""

from __future__ import annotations

from dataclasses import dataclass

from . import _core


@dataclass(frozen=True)
class Check:
    name: str
    ok: bool
    detail: str


def check_simbody() -> Check:
    r = _core.check_simbody_pendulum(0.5, 0.4)
    err = abs(r.angular_acceleration_rad_s2 - r.expected_rad_s2)
    ok = err <= 1e-12 * abs(r.expected_rad_s2)
    return Check("simbody", ok,
                 f"Simbody {r.simbody_version}: pendulum alpha = "
                 f"{r.angular_acceleration_rad_s2:.12g} rad/s^2, -g/L sin(theta) = "
                 f"{r.expected_rad_s2:.12g}")


def check_sundials() -> Check:
    v = _core.sundials_version()
    return Check("sundials", v.startswith("6."), f"SUNDIALS {v}")


def run_all() -> list[Check]:
    return [check_simbody(), check_sundials()]


__all__ = ["Check", "run_all", "check_simbody", "check_sundials"]
