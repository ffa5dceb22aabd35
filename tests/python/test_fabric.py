"""The measured-fabric model from Python: check values, conversions, round trips, errors.

References: docs/fabric-model.md (check values of the seed's Table I), the seed's eqs. 9-18,
and an independent numerical rotation of the full elastic tensor (numpy)."""

import json
import math
import subprocess
import sys

import numpy as np
import pytest

import fabricdrape
from fabricdrape import Fabric, InvalidInputError, fabrics

TABLE_I = dict(rho=0.125, D1=3657, D2=3627, Ds=36.8, nu1=0.096, nu2=0.086,
               H1=5.07e-6, H2=4.41e-6, Hs=1.55e-6)


def reciprocal_cotton():
    """Seed Table II cotton 1 with nu2 made exactly reciprocal (nu2 = nu1 D2 / D1)."""
    return Fabric(rho=0.218, D1=3475, D2=2865, Ds=191, nu1=0.215, nu2=0.215 * 2865 / 3475,
                  H1=87.7e-6, H2=61.4e-6, Hs=11.42e-6)


def test_check_values_of_table_I():
    f = fabrics.get("cotton-rayon")
    assert f.D45 == pytest.approx(144.6, abs=0.05)          # N/m
    assert f.H45 == pytest.approx(3.74e-6, abs=0.005e-6)    # N*m
    assert f.bending_length_m(0) == pytest.approx(16.1e-3, abs=0.05e-3)
    assert f.reciprocity_mismatch == pytest.approx(abs(0.096 * 3627 - 0.086 * 3657)
                                                   / (0.096 * 3627), rel=1e-12)
    assert any("not reciprocal" in w for w in f.validate())


def test_library_holds_the_seed_tables():
    assert fabrics.names() == ["cotton-rayon", "cotton-1", "cotton-2", "rayon", "cotton",
                               "polyester", "silk"]
    silk = fabrics.get("silk")
    assert (silk.rho, silk.D1, silk.H1, silk.Hs) == pytest.approx((0.076, 1388, 0.81e-6,
                                                                   0.089e-6), rel=1e-12)
    assert fabrics.get("rayon").nu1 == 0.185
    for name in fabrics.names():
        assert fabrics.get(name).name == name


def _rotated_strip(C, theta):
    """Modulus and Poisson ratio along theta by rotating the full 4th-order tensor."""
    idx = {(0, 0): 0, (1, 1): 1, (0, 1): 2, (1, 0): 2}
    T = np.zeros((2, 2, 2, 2))
    for (a, b), I in idx.items():
        for (c, d), J in idx.items():
            T[a, b, c, d] = C[I, J]  # engineering shear: sigma = C_I2 (eps12 + eps21)
    R = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    Tr = np.einsum("ai,bj,ck,dl,abcd->ijkl", R, R, R, R, T)
    Cr = np.array([[Tr[i][j][k][l] for (k, l) in ((0, 0), (1, 1), (0, 1))]
                   for (i, j) in ((0, 0), (1, 1), (0, 1))])
    S = np.linalg.inv(Cr)
    return 1 / S[0, 0], -S[1, 0] / S[0, 0]


@pytest.mark.parametrize("angle_deg", [0, 15, 30, 45, 60, 90, 120])
def test_off_axis_formulas_match_rotated_tensor(angle_deg):
    f = reciprocal_cotton()
    D, nu = _rotated_strip(f.C_membrane(), math.radians(angle_deg))
    H, _ = _rotated_strip(f.C_bending(), math.radians(angle_deg))
    assert f.D_theta(angle_deg) == pytest.approx(D, rel=1e-12)
    assert f.nu_theta(angle_deg) == pytest.approx(nu, rel=1e-10, abs=1e-14)
    assert f.H_theta(angle_deg) == pytest.approx(H, rel=1e-12)


def test_tensors_symmetric_positive_definite():
    for name in fabrics.names():
        for C in (fabrics.get(name).C_membrane(), fabrics.get(name).C_bending()):
            assert C.shape == (3, 3)
            np.testing.assert_array_equal(C, C.T)
            assert np.linalg.eigvalsh(C).min() > 0


def test_bias_round_trip():
    f = reciprocal_cotton()
    g = Fabric.from_bias(rho=f.rho, D1=f.D1, D2=f.D2, Ds=f.Ds, D45=f.D45,
                         H1=f.H1, H2=f.H2, H45=f.H45)
    assert g.nu1 == pytest.approx(f.nu1, rel=1e-12)
    assert g.nu2 == pytest.approx(f.nu2, rel=1e-12)
    assert g.Hs == pytest.approx(f.Hs, rel=1e-12)


def test_from_kes_converts_lab_units():
    f = Fabric.from_kes(W=12.5, B1=0.0517, B2=0.045, G=0.655, EMT1=13.4, EMT2=13.5,
                        LT1=0.98, D45=144.6, B45=0.0381, T=0.4)
    assert f.rho == pytest.approx(0.125, rel=1e-15)                 # mg/cm^2 -> kg/m^2
    assert f.H1 == pytest.approx(0.0517 * 9.80665e-5, rel=1e-15)    # gf*cm^2/cm -> N*m
    assert f.Ds == pytest.approx(0.655 * 0.980665 * 180 / math.pi, rel=1e-15)  # per rad
    assert f.D1 == pytest.approx(0.98 * 500 * 0.980665 / 0.134, rel=1e-14)     # LT*Fm/EMT
    assert f.D2 == pytest.approx(500 * 0.980665 / 0.135, rel=1e-14)            # Fm/EMT
    assert f.thickness_m == pytest.approx(0.4e-3, rel=1e-15)
    # seed eqs. 17-18 from the 45-degree values
    assert f.nu1 == pytest.approx(0.5 * f.D1 * (1 / f.D1 + 1 / f.D2 + 1 / f.Ds - 4 / 144.6),
                                  rel=1e-12)
    H45 = 0.0381 * 9.80665e-5
    assert f.Hs == pytest.approx(1 / (4 / H45 - 1 / f.H1 - 1 / f.H2), rel=1e-12)
    assert f.D45 == pytest.approx(144.6, rel=1e-12)


def test_bending_scale_and_immutability():
    f = fabrics.get("cotton-rayon")
    g = f.with_bending_scale(5)
    assert (g.H1, g.H2, g.Hs) == pytest.approx((5 * f.H1, 5 * f.H2, 5 * f.Hs))
    assert g.D1 == f.D1
    with pytest.raises(AttributeError):
        f.D1 = 1.0
    with pytest.raises(InvalidInputError, match="bending_scale"):
        f.with_bending_scale(-1)


@pytest.mark.parametrize("change, field", [
    (dict(D1=-5.0), "D1 = -5"),
    (dict(Hs=float("nan")), "Hs = nan"),
    (dict(rho=0.0), "rho = 0"),
    (dict(nu1=2.0, nu2=0.9), "nu1*nu2 = 1.8"),
    (dict(D2="stiff"), "D2 = 'stiff'"),
    (dict(thickness_m=-1e-3), "thickness_m"),
    (dict(Dx=3.0), "Dx: unknown field"),
])
def test_invalid_fabric_names_the_field(change, field):
    with pytest.raises(InvalidInputError) as e:
        Fabric(**(TABLE_I | change))
    assert field in str(e.value)
    assert isinstance(e.value, ValueError)


def test_missing_fields_are_all_reported():
    with pytest.raises(InvalidInputError) as e:
        Fabric(rho=0.1, D1=1000)
    msg = str(e.value)
    for key in ("D2", "Ds", "nu1", "nu2", "H1", "H2", "Hs"):
        assert f"{key} = missing" in msg
    assert "7 problems" in msg


def test_bias_without_positive_twist_is_refused():
    with pytest.raises(InvalidInputError, match="no positive Hs"):
        Fabric.from_bias(rho=0.1, D1=1000, D2=1000, Ds=50, D45=150, H1=1e-5, H2=1e-5,
                         H45=2.5e-5)


def test_unknown_fabric_name_suggests():
    with pytest.raises(InvalidInputError, match="did you mean cotton"):
        fabrics.get("coton")


def test_user_files(tmp_path):
    good = tmp_path / "twill.toml"
    good.write_text('name = "twill"\nsource = "lab 2026"\nrho = 200\nunits = { rho = "g/m^2",'
                    ' H1 = "gf*cm^2/cm", H2 = "gf*cm^2/cm", Hs = "uN*m", Ds = "gf/(cm*deg)" }\n'
                    'D1 = 3000\nD2 = 2500\nDs = 1.2\nnu1 = 0.2\nnu2 = 0.17\n'
                    'H1 = 0.12\nH2 = 0.1\nHs = 3.0\n')
    f = fabrics.get(good)
    assert f.rho == pytest.approx(0.2)
    assert f.H1 == pytest.approx(0.12 * 9.80665e-5)
    assert f.Hs == pytest.approx(3e-6)
    assert f.Ds == pytest.approx(1.2 * 0.980665 * 180 / math.pi, rel=1e-12)
    js = tmp_path / "kes.json"
    js.write_text(json.dumps({"fabrics": {"a": {"model": "kes", "W": 20, "B1": 0.1, "B2": 0.1,
                                                "G": 1.0, "D1": 2000, "D2": 2000,
                                                "nu1": 0.2, "Hs": 2e-6}, "b": {}}}))
    assert fabrics.get(f"{js}#a").rho == pytest.approx(0.2)
    with pytest.raises(InvalidInputError, match="holds 2 fabrics"):
        fabrics.get(js)


@pytest.mark.parametrize("text, message", [
    ("rho = [1, 2\n", "not valid TOML"),
    ("rho = 0.1\n", "D1 = missing"),
    ('rho = "heavy"\nD1=1\nD2=1\nDs=1\nnu1=0\nnu2=0\nH1=1\nH2=1\nHs=1\n', "must be a number"),
    ('units = { H1 = "furlong" }\nrho=1\nD1=1\nD2=1\nDs=1\nnu1=0\nnu2=0\nH1=1\nH2=1\nHs=1\n',
     "units.H1 = 'furlong'"),
    ("rhoo = 0.1\n", "did you mean 'rho'"),
])
def test_malformed_fabric_files(tmp_path, text, message):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    with pytest.raises(InvalidInputError) as e:
        fabrics.get(p)
    assert message in str(e.value)
    assert str(p) in str(e.value)


def test_missing_file_is_named(tmp_path):
    with pytest.raises(InvalidInputError, match="no such file"):
        fabrics.get(tmp_path / "nope.toml")


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "fabricdrape", *args], capture_output=True,
                          text=True, timeout=60)


def test_cli_show_json():
    r = _cli("fabric", "show", "cotton-rayon", "--json")
    assert r.returncode == 0, r.stderr
    s = json.loads(r.stdout)
    assert s["D45"] == pytest.approx(144.6, abs=0.05)
    assert s["H45"] == pytest.approx(3.74e-6, abs=0.005e-6)
    for key in ("rho", "D1", "D2", "Ds", "nu1", "nu2", "H1", "H2", "Hs", "mu1", "mu2", "D45",
                "H45", "bending_length_1_m", "bending_length_2_m", "reciprocity_mismatch",
                "warnings"):
        assert key in s


def test_cli_list_and_errors():
    r = _cli("fabric", "list")
    assert r.returncode == 0 and "silk" in r.stdout
    r = _cli("fabric", "show", "no-such-fabric")
    assert r.returncode == 2
    assert r.stderr.startswith("fabricdrape: error: fabric 'no-such-fabric'")
    assert "Traceback" not in r.stderr


def test_package_docstring_example():
    assert round(fabricdrape.fabrics.get("cotton").D45, 1) == 695.8
