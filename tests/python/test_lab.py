"""The virtual textile lab (fabricdrape.lab) against independent references.

References: the seed paper's off-axis formulas (Wu, Au & Yuen 2003, eqs. 9-16, as
Fabric.D_theta / nu_theta / H_theta), the fabric's own Ds and Hs, the inextensible elastica of
a self-weight cantilever (solved here by RK4 shooting, no scipy), and Peirce's bending length
(H / (rho g))^(1/3) for ASTM D1388. Fabric: seed Table II cotton 1 made reciprocal
(nu2 = nu1 D2 / D1); the non-reciprocal library fabrics are checked for what they give.
"""

import math

import pytest

from fabricdrape import InvalidInputError, fabrics, lab


@pytest.fixture(scope="module")
def cotton():
    c = fabrics.get("cotton-1")
    return c.replace(nu2=c.nu1 * c.D2 / c.D1, name="cotton-1 reciprocal")


@pytest.mark.parametrize("angle", [0.0, 45.0, 90.0])
def test_tensile_matches_off_axis_formulas(cotton, angle):
    r = lab.tensile(cotton, angle)
    assert r["D_N_per_m"] == pytest.approx(cotton.D_theta(angle), rel=0.02)
    assert r["nu"] == pytest.approx(cotton.nu_theta(angle), rel=0.02)
    # measured: both within 1e-7 (central difference over +-1e-4 strain)
    assert r["D_N_per_m"] == pytest.approx(cotton.D_theta(angle), rel=1e-5)
    assert r["nu"] == pytest.approx(cotton.nu_theta(angle), rel=1e-5)


@pytest.mark.parametrize("angle", [0.0, 45.0, 90.0])
def test_bending_matches_H_theta(cotton, angle):
    r = lab.bending(cotton, angle)
    assert r["H_Nm"] == pytest.approx(cotton.H_theta(angle), rel=0.02)
    assert r["H_Nm"] == pytest.approx(cotton.H_theta(angle), rel=2e-3)  # measured < 0.1 %


def test_shear_and_twisting(cotton):
    s = lab.shear(cotton)
    assert s["Ds_N_per_m"] == pytest.approx(cotton.Ds, rel=0.02)
    assert s["Ds_reaction_N_per_m"] == pytest.approx(cotton.Ds, rel=0.02)
    t = lab.twisting(cotton)
    assert t["Hs_Nm"] == pytest.approx(cotton.Hs, rel=0.02)  # measured +0.44 %


def test_non_reciprocal_fabric_reports_the_symmetrised_tensor():
    # Table I (10 % non-reciprocal): the engine's C12 = sqrt(nu1 nu2 D1 D2)/(1 - nu1 nu2), so
    # the warp strip has D = D1 but nu = sqrt(nu1 nu2 D1 / D2) instead of the printed nu1,
    # and nu_theta's formula (which uses nu1) is off by that much; H does not depend on nu.
    f = fabrics.get("cotton-rayon")
    r = lab.tensile(f, 0.0)
    assert r["D_N_per_m"] == pytest.approx(f.D1, rel=1e-5)
    assert r["nu"] == pytest.approx(math.sqrt(f.nu1 * f.nu2 * f.D1 / f.D2), rel=1e-5)
    assert abs(r["nu"] / f.nu_theta(0.0) - 1) > 0.03
    # The same tensor written with reciprocal ratios nu1' = sqrt(nu1 nu2 D1/D2),
    # nu2' = nu1' D2/D1 (same product, same C12): the formulas of that fabric hold at 45 deg.
    n1 = math.sqrt(f.nu1 * f.nu2 * f.D1 / f.D2)
    g = f.replace(nu1=n1, nu2=n1 * f.D2 / f.D1)
    r45 = lab.tensile(f, 45.0)
    assert r45["D_N_per_m"] == pytest.approx(g.D_theta(45.0), rel=1e-5)
    assert r45["nu"] == pytest.approx(g.nu_theta(45.0), rel=1e-5)
    assert r45["D_N_per_m"] == pytest.approx(f.D_theta(45.0), rel=0.02)  # 1e-4 apart
    assert abs(r45["nu"] / f.nu_theta(45.0) - 1) > 1e-4


# --- the elastica reference -------------------------------------------------------------------
def _shoot(w, p, n):
    """theta'' = -w (1 - s) cos theta on s in [0, 1], theta(0) = 0, theta'(0) = p, by RK4;
    returns (theta'(1), drop / L, reach / L)."""
    def f(s, y):
        th, dth, _, _ = y
        return (dth, -w * (1 - s) * math.cos(th), math.sin(th), math.cos(th))
    y = (0.0, p, 0.0, 0.0)
    h = 1.0 / n
    for k in range(n):
        s = k * h
        k1 = f(s, y)
        k2 = f(s + h / 2, tuple(a + h / 2 * b for a, b in zip(y, k1)))
        k3 = f(s + h / 2, tuple(a + h / 2 * b for a, b in zip(y, k2)))
        k4 = f(s + h, tuple(a + h * b for a, b in zip(y, k3)))
        y = tuple(a + h / 6 * (b + 2 * c + 2 * d + e) for a, b, c, d, e in zip(y, k1, k2, k3, k4))
    return y[1], y[2], y[3]


def elastica(w, n=400):
    """Tip (drop / L, reach / L) of the inextensible self-weight cantilever, w = rho g L^3 / H.

    Derivation: theta(s) the slope below horizontal, q = rho g the weight per length per
    width; the moment of the outboard weight about s is M(s) = q int_s^L (x(t) - x(s)) dt
    = H theta'(s), so M' = -q (L - s) cos theta: H theta'' = -q (L - s) cos theta. Clamp:
    theta(0) = 0; free end: M(L) = 0, theta'(L) = 0. Shooting on p = theta'(0): theta'(1) < 0
    at p = 0 and >= 0 at p = w / 2 (as theta'(0) = w int (1 - s) cos theta <= w / 2), so
    bisection brackets it, then a secant step polishes."""
    lo, hi = 0.0, w / 2
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        if _shoot(w, mid, n)[0] < 0:
            lo = mid
        else:
            hi = mid
    _, drop, reach = _shoot(w, 0.5 * (lo + hi), n)
    return drop, reach


def test_elastica_reference_limits():
    assert elastica(1e-3)[0] == pytest.approx(1e-3 / 8, rel=1e-3)  # linear beam: w / 8
    d, r = elastica(8.0)
    assert math.degrees(math.atan2(d, r)) == pytest.approx(41.5, abs=0.05)  # ASTM: L = 2 c


@pytest.mark.parametrize("w", [0.1, 1.0, 5.0, 20.0, 50.0])
def test_cantilever_matches_elastica(cotton, w):
    L = (w * cotton.H1 / (cotton.rho * 9.80665)) ** (1 / 3)
    r = lab.cantilever(cotton, L, 0.0)  # 40 x 4 elements
    drop, reach = elastica(w)
    assert r["tip_drop_m"] / L == pytest.approx(drop, rel=0.03)
    assert r["tip_drop_m"] / L == pytest.approx(drop, rel=3e-3)  # measured < 0.1 %
    assert r["tip_reach_m"] / L == pytest.approx(reach, abs=3e-3)


@pytest.mark.parametrize("name", ["cotton-1", "silk"])
def test_bending_length_matches_peirce(name):
    f = fabrics.get(name)
    assert lab.bending_length(f, 0.0) == pytest.approx(f.bending_length_m(0.0), rel=0.03)


def test_bending_length_weft_and_fine_cantilever(cotton):
    """Finer meshes (80 elements): weft bending length within 1 %, w = 50 drop within 0.1 %."""
    assert lab.bending_length(cotton, 90.0, n_length=80) == pytest.approx(
        cotton.bending_length_m(90.0), rel=0.01)
    L = (50 * cotton.H1 / (cotton.rho * 9.80665)) ** (1 / 3)
    r = lab.cantilever(cotton, L, n_length=80, n_width=4)
    assert r["tip_drop_m"] / L == pytest.approx(elastica(50.0, n=1000)[0], rel=1e-3)


def test_inputs_are_validated_naming_each_argument(cotton):
    with pytest.raises(InvalidInputError) as e:
        lab.tensile("cotton", float("nan"), nx=2)
    msg = str(e.value)
    assert "fabric" in msg and "angle_deg" in msg and "nx" in msg
    with pytest.raises(InvalidInputError, match="overhang_m"):
        lab.cantilever(cotton, -0.1)
    with pytest.raises(InvalidInputError, match="n = 10"):
        lab.twisting(cotton, n=10)
    with pytest.raises(InvalidInputError, match="width_m"):
        lab.bending_length(cotton, width_m=0)
    with pytest.raises(InvalidInputError, match="strain"):  # C++ rule: strain <= 0.05
        lab.tensile(cotton, 0.0, strain=0.5)
