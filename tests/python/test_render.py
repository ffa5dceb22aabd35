"""Tests of fabricdrape.render: headless VTK rendering checked against analytic geometry.

The honest numbers: a sphere of radius R seen from distance d by a perspective camera of
vertical field of view 2*alpha has a circular silhouette of angular radius asin(R/d), i.e. an
image-plane disc of radius r_px = tan(asin(R/d)) / tan(alpha) * H/2 pixels when centred.
Its covered pixel fraction pi r_px^2 / (W H) must match the rendered one within 5 %.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from fabricdrape import render


def uv_sphere(radius=1.0, n_lat=48, n_lon=96, centre=(0.0, 0.0, 0.0)):
    """Closed UV sphere, outward (counter-clockwise) winding: V (n, 3), F (m, 3)."""
    th = np.linspace(0.0, np.pi, n_lat + 1)[1:-1]
    ph = np.linspace(0.0, 2.0 * np.pi, n_lon, endpoint=False)
    T, P = np.meshgrid(th, ph, indexing="ij")
    ring = np.stack([np.sin(T) * np.cos(P), np.cos(T), np.sin(T) * np.sin(P)], -1).reshape(-1, 3)
    V = np.vstack([[0.0, 1.0, 0.0], ring, [0.0, -1.0, 0.0]]) * radius + np.asarray(centre)
    idx = lambda i, j: 1 + i * n_lon + (j % n_lon)  # noqa: E731
    F = [[0, idx(0, j + 1), idx(0, j)] for j in range(n_lon)]
    for i in range(n_lat - 2):
        for j in range(n_lon):
            a, b, c, d = idx(i, j), idx(i, j + 1), idx(i + 1, j), idx(i + 1, j + 1)
            F += [[a, b, d], [a, d, c]]
    s = len(V) - 1
    F += [[s, idx(n_lat - 2, j), idx(n_lat - 2, j + 1)] for j in range(n_lon)]
    return V, np.asarray(F, dtype=np.int64)


def square_sheet(n=8, size=1.0):
    """Flat n x n grid in the XZ plane (y = 0) whose winding gives normals +Y."""
    x = np.linspace(0.0, size, n + 1)
    X, Z = np.meshgrid(x, x, indexing="ij")
    V = np.stack([X, np.zeros_like(X), Z], -1).reshape(-1, 3)
    F = []
    for i in range(n):
        for j in range(n):
            a, b, c, d = i * (n + 1) + j, (i + 1) * (n + 1) + j, i * (n + 1) + j + 1, (i + 1) * (n + 1) + j + 1
            F += [[a, c, b], [b, c, d]]  # (dz x dx) = +Y
    F = np.asarray(F, dtype=np.int64)
    e1, e2 = V[F[0, 1]] - V[F[0, 0]], V[F[0, 2]] - V[F[0, 0]]
    assert np.cross(e1, e2)[1] > 0  # the helper's own claim: front faces +Y
    return V, F


W, H = 320, 240
BLACK = (0.0, 0.0, 0.0)


def covered(rgb, bg=BLACK, tol=10):
    """Mask of pixels whose max channel differs from the background by more than tol/255."""
    bg8 = np.round(np.asarray(bg) * 255).astype(int)
    return np.abs(rgb.astype(int) - bg8).max(axis=2) > tol


def test_sphere_coverage_matches_projected_disc(tmp_path):
    R, d, fov = 1.0, 4.0, 30.0
    V, F = uv_sphere(R)
    cam = render.Camera(position_m=(0.0, 0.0, d), focal_point_m=(0.0, 0.0, 0.0), view_angle_deg=fov)
    png = render.render_scene(tmp_path / "sphere.png", obstacles=[(V, F)], width=W, height=H,
                              camera=cam, background=BLACK, ground=False)
    from PIL import Image

    rgb = np.asarray(Image.open(png).convert("RGB"))
    assert rgb.shape == (H, W, 3)
    frac = covered(rgb).mean()
    r_px = math.tan(math.asin(R / d)) / math.tan(math.radians(fov / 2)) * H / 2
    expected = math.pi * r_px**2 / (W * H)  # 0.5474
    assert abs(frac / expected - 1.0) < 0.05, (frac, expected)
    # And it is where it should be: the disc's centroid at the image centre within 1 px.
    ys, xs = np.nonzero(covered(rgb))
    assert abs(xs.mean() - (W - 1) / 2) < 1.0 and abs(ys.mean() - (H - 1) / 2) < 1.0


def test_lit_sphere_shows_key_light_gradient():
    V, F = uv_sphere(1.0)
    cam = render.Camera(position_m=(0.0, 0.0, 4.0), focal_point_m=(0.0, 0.0, 0.0))
    rgb = render.render_image(obstacles=[(V, F)], width=W, height=H, camera=cam,
                              background=BLACK, ground=False)
    mask = covered(rgb)
    lum = rgb.astype(float) @ np.array([0.2126, 0.7152, 0.0722])
    obj = lum[mask]
    assert obj.max() - obj.min() > 100.0, (obj.max(), obj.min())  # shading, not a flat disc
    # The key light comes from the upper left (camera frame): that quadrant is brighter.
    yy, xx = np.mgrid[0:H, 0:W]
    ul = mask & (xx < W / 2) & (yy < H / 2)
    lr = mask & (xx >= W / 2) & (yy >= H / 2)
    assert lum[ul].mean() > lum[lr].mean() + 20.0, (lum[ul].mean(), lum[lr].mean())


def test_cloth_back_face_is_drawn_in_back_colour():
    V, F = square_sheet()
    cam = render.Camera(position_m=(0.5, 2.0, 0.5), focal_point_m=(0.5, 0.0, 0.5), view_up=(0.0, 0.0, -1.0))
    kw = dict(width=W, height=H, camera=cam, background=BLACK, ground=False,
              cloth_color=(0.9, 0.1, 0.1), cloth_back_color=(0.1, 0.1, 0.9))
    front = render.render_image(cloth=(V, F), **kw)  # camera above: sees the +Y front
    back = render.render_image(cloth=(V, F[:, ::-1]), **kw)  # winding flipped: sees the back
    mf, mb = covered(front), covered(back)
    assert mf.mean() > 0.2 and abs(mb.mean() / mf.mean() - 1.0) < 0.01  # not culled
    cf = front[mf].mean(axis=0)
    cb = back[mb].mean(axis=0)
    assert cf[0] > 2.0 * cf[2], cf  # red front
    assert cb[2] > 2.0 * cb[0], cb  # blue back, lit (two-sided lighting), not black
    assert cb[2] > 80.0, cb


def test_animation_has_requested_frames_and_cloth_moves(tmp_path):
    from PIL import Image

    V, F = square_sheet(n=6)
    body = uv_sphere(0.3, 16, 32, centre=(0.5, -0.5, 0.5))
    frames = [V + np.array([0.0, -0.1 * k, 0.0]) for k in range(5)]
    out = render.render_animation(tmp_path / "fall.gif", frames, F, [body], fps=10,
                                  width=96, height=72)
    with Image.open(out) as gif:
        assert gif.n_frames == 5
        assert gif.info["duration"] == 100
        gif.seek(0)
        f0 = np.asarray(gif.convert("RGB")).astype(int)
        gif.seek(4)
        f4 = np.asarray(gif.convert("RGB")).astype(int)
    assert (np.abs(f0 - f4).max(axis=2) > 30).mean() > 0.01  # the cloth moved on screen


def test_nan_vertices_raise_value_error_naming_each_argument(tmp_path):
    V, F = square_sheet(n=2)
    Vn = V.copy()
    Vn[3, 1] = np.nan
    Vs, Fs = uv_sphere(0.5, 8, 16)
    Vsn = Vs.copy()
    Vsn[0, 0] = np.inf
    with pytest.raises(ValueError, match=r"cloth vertices V: 1 vertices not finite, first at row 3"):
        render.render_scene(tmp_path / "x.png", cloth=(Vn, F))
    with pytest.raises(ValueError) as err:
        render.render_scene(tmp_path / "x.png", cloth=(Vn, F), obstacles=[(Vs, Fs), (Vsn, Fs)])
    assert "cloth vertices V" in str(err.value) and "obstacles[1] vertices V" in str(err.value)
    assert "obstacles[0]" not in str(err.value)
    with pytest.raises(ValueError, match=r"frames\[2\]"):
        render.render_animation(tmp_path / "x.gif", [V, V, Vn], F)
    with pytest.raises(ValueError, match=r"cloth faces F: indices span \[0, 99\]"):
        render.render_scene(tmp_path / "x.png", cloth=(V, np.array([[0, 1, 99]])))
    assert not (tmp_path / "x.png").exists() and not (tmp_path / "x.gif").exists()


def test_missing_vtk_gives_error_naming_the_package(monkeypatch):
    monkeypatch.setitem(sys.modules, "vtkmodules", None)  # makes `import vtkmodules` fail
    with pytest.raises(ImportError, match=r"PyPI package 'vtk'"):
        render._import_vtk()


def test_auto_camera_frames_every_point():
    """Independent of VTK: with the auto camera every vertex projects inside the image."""
    V, _ = uv_sphere(0.4, 8, 16, centre=(1.0, 0.5, -2.0))
    pts = np.vstack([V, [[3.0, 0.0, 0.0]]])
    cam = render.auto_camera(pts)
    p, f = np.asarray(cam.position_m), np.asarray(cam.focal_point_m)
    fwd = (f - p) / np.linalg.norm(f - p)
    right = np.cross(fwd, cam.view_up)
    right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    rel = pts - p
    z = rel @ fwd
    t = math.tan(math.radians(cam.view_angle_deg / 2))
    assert (z > 0).all()
    assert (np.abs(rel @ up / z) <= t).all() and (np.abs(rel @ right / z) <= t * 4 / 3).all()
    assert p[1] > f[1]  # elevated view
