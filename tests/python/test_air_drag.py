"""The air drag through the whole engine (cpp/fabricdrape/energy/air_drag.hpp): a flat sheet
falling freely reaches the terminal speed of the flat-plate law, and without drag it follows
the closed form of the linear damping alone."""
import math

import numpy as np
import pytest

from fabricdrape import _core, fabrics
from fabricdrape.drape import DrapeScene, EngineOptions, run
from fabricdrape.errors import InvalidInputError

G = 9.80665
# Tight tolerances: with the drape defaults (0.1 m/s on velocities) CVODE's Newton iterates
# leave the nodes of a free fall differing by up to 10 % after 0.5 s; here the physics is on
# trial, not the defaults (nor their BDF order 1, which would need tiny steps at rtol 1e-7).
TIGHT = dict(rtol=1e-7, atol_position_m=1e-8, atol_velocity_m_s=1e-6, max_order=5)


def fall(options: EngineOptions, time_s: float):
    """A 0.2 m cotton-rayon square (5 x 5 nodes) falling flat from 10 m, no obstacle;
    returns the fabric and the nodes' velocities (#V x 3, m/s) at time_s."""
    fabric = fabrics.get("cotton-rayon")
    mesh = _core.make_rectangle(0.2, 0.2, 5, 5)
    x0 = _core.horizontal_sheet(mesh.pattern_uv_m, 10.0)
    res = run(DrapeScene("fall", fabric, mesh, x0, []), time_s=time_s, options=options,
              progress=False, render=False)
    return fabric, np.asarray(res.final.drape.v).reshape(-1, 3)


def test_a_falling_sheet_reaches_the_flat_plate_terminal_speed():
    """Every node of a flat sheet has the same drag per mass (both go by area), so the sheet
    stays flat and falls like one plate: rho_A g = k v^2 + alpha rho_A v at the terminal
    speed, k = rho_air C_d / 2. After 1.5 s the approach (rate 2 k v / rho_A + alpha ~ 15 1/s)
    has died out to 1e-10; what is left is CVODE's error (rtol 1e-7): 1e-5 allowed."""
    opt = EngineOptions(**TIGHT)
    fabric, v = fall(opt, 1.5)
    k = 0.5 * opt.air_density_kg_m3 * opt.air_drag_coefficient
    rho, a = fabric.rho, opt.alpha_1_s
    vt = (-a * rho + math.sqrt((a * rho) ** 2 + 4 * k * rho * G)) / (2 * k)
    assert vt == pytest.approx(1.276, abs=1e-3)  # m/s, for the seed's cotton-rayon
    assert np.mean(v[:, 1]) == pytest.approx(-vt, rel=1e-5)
    assert np.ptp(v[:, 1]) < 1e-5 * vt  # flat: every node alike
    assert np.abs(v[:, [0, 2]]).max() < 1e-5 * vt


def test_without_drag_the_fall_follows_the_linear_damping_alone():
    """With air_drag_coefficient 0 only -alpha m v acts: v(t) = -(g / alpha)(1 - e^-alpha t)."""
    opt = EngineOptions(air_drag_coefficient=0.0, **TIGHT)
    _, v = fall(opt, 0.5)
    a = opt.alpha_1_s
    expected = -(G / a) * (1 - math.exp(-a * 0.5))
    assert np.mean(v[:, 1]) == pytest.approx(expected, rel=1e-5)
    assert np.ptp(v[:, 1]) < 1e-5 * abs(expected)


def test_a_negative_drag_coefficient_is_refused_by_name():
    with pytest.raises(InvalidInputError, match="drag_coefficient"):
        fall(EngineOptions(air_drag_coefficient=-1.0), 0.01)
