"""Every native dependency is really linked and works, in one Python process."""

import pytest

from fabricdrape import _core, doctor


def test_simbody_pendulum_realized_to_acceleration():
    for angle in (0.1, 1.0, 2.0):
        r = _core.check_simbody_pendulum(0.8, angle, 1.5)
        assert r.angular_acceleration_rad_s2 == pytest.approx(r.expected_rad_s2, rel=1e-12)


def test_doctor_all_ok():
    assert [c.name for c in doctor.run_all()] == ["simbody", "cvode", "cgal", "assimp"]
    checks = doctor.run_all()
    assert all(c.ok for c in checks), [c for c in checks if not c.ok]
