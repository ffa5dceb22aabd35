"""Headless rendering of fabricdrape results (cloth + obstacles) to PNG and animated GIF.

Why VTK: it is a well-kept library whose PyPI wheels (9.4+) choose their OpenGL context at run
time, so the same wheel renders here with no X display and no GPU through Mesa's software
rasterizer (llvmpipe), either over EGL (surfaceless, Debian ``libegl1`` + ``libgl1-mesa-dri``)
or over OSMesa (Debian ``libosmesa6``). No Xvfb is needed. VTK and Pillow are imported lazily
inside the functions, so ``import fabricdrape`` works without them; a missing package raises
an ``ImportError`` that names it.

Conventions: world units are metres, +Y is up (the simulator's gravity is -Y). Meshes are
given as ``(V, F)`` with ``V`` float ``(n, 3)`` vertex positions in metres and ``F`` integer
``(m, 3)`` triangle vertex indices. The cloth's *front* side is the side its triangles'
counter-clockwise winding points to (right-hand normal); its back is drawn in another colour.
Colours are RGB triples in [0, 1].
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

__all__ = [
    "Camera",
    "auto_camera",
    "render_image",
    "render_scene",
    "render_animation",
]

#: Default cloth front colour (a muted fabric red) and back colour (a paler, cooler shade, so
#: that folds showing the underside read at a glance).
DEFAULT_CLOTH_COLOR = (0.72, 0.16, 0.20)
DEFAULT_CLOTH_BACK_COLOR = (0.93, 0.80, 0.55)
#: Obstacles (mannequin, table, sphere): a neutral, slightly warm clay grey.
DEFAULT_OBSTACLE_COLOR = (0.70, 0.70, 0.68)
#: Background gradient (top, bottom).
DEFAULT_BACKGROUND = ((0.80, 0.85, 0.92), (0.98, 0.98, 0.99))
GROUND_COLOR = (0.86, 0.85, 0.82)
GRID_COLOR = (0.74, 0.735, 0.71)


# --------------------------------------------------------------------------------------------
# Camera
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Camera:
    """A perspective pinhole camera.

    Attributes:
        position_m: (3,) camera centre in world coordinates, metres.
        focal_point_m: (3,) point the camera looks at (projects to the image centre), metres.
        view_up: (3,) world direction that appears upward in the image (need not be unit,
            must not be parallel to the viewing direction). Default +Y.
        view_angle_deg: full *vertical* field of view in degrees, in (0, 180). The
            horizontal field follows from the image aspect ratio.
    """

    position_m: tuple[float, float, float]
    focal_point_m: tuple[float, float, float]
    view_up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    view_angle_deg: float = 30.0


def _bounding_ball(points: np.ndarray) -> tuple[np.ndarray, float]:
    """Centre (3,) of the axis-aligned box of ``points`` (k, 3) and the largest distance of a
    point from it (metres). Tighter than the box's half diagonal, cheap, and deterministic."""
    lo = points.min(axis=0)
    hi = points.max(axis=0)
    centre = 0.5 * (lo + hi)
    radius = float(np.sqrt(((points - centre) ** 2).sum(axis=1).max()))
    return centre, max(radius, 1e-6)


def auto_camera(
    points_m: np.ndarray,
    *,
    azimuth_deg: float = 35.0,
    elevation_deg: float = 25.0,
    view_angle_deg: float = 30.0,
    margin: float = 1.08,
) -> Camera:
    """A 3/4 elevated camera (world +Y up) that frames every point of ``points_m``.

    The camera looks at the centre of the points' bounding box from the direction
    (azimuth about +Y measured from +Z towards +X, elevation above the XZ plane), at the
    distance where the bounding ball of radius r just fits the vertical field of view:
    d = margin * r / sin(view_angle / 2) (the ball's silhouette half-angle is asin(r/d)).

    Args:
        points_m: (k, 3) points to frame, metres; k >= 1, all finite.
        azimuth_deg, elevation_deg: view direction in degrees.
        view_angle_deg: vertical field of view in degrees.
        margin: >= 1, extra room around the ball.
    Returns:
        The Camera.
    """
    pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
    centre, radius = _bounding_ball(pts)
    az = math.radians(azimuth_deg)
    el = math.radians(elevation_deg)
    direction = np.array(
        [math.cos(el) * math.sin(az), math.sin(el), math.cos(el) * math.cos(az)]
    )
    dist = margin * radius / math.sin(math.radians(view_angle_deg) / 2.0)
    pos = centre + dist * direction
    return Camera(
        position_m=tuple(float(c) for c in pos),
        focal_point_m=tuple(float(c) for c in centre),
        view_up=(0.0, 1.0, 0.0),
        view_angle_deg=float(view_angle_deg),
    )


# --------------------------------------------------------------------------------------------
# Input checks: every violation is collected, then one ValueError names them all.
# --------------------------------------------------------------------------------------------
def _check_vertices(name: str, V, problems: list[str]) -> np.ndarray | None:
    try:
        arr = np.asarray(V, dtype=float)
    except (TypeError, ValueError):
        problems.append(f"{name}: not convertible to a float array (rule: (n, 3) floats)")
        return None
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 3:
        problems.append(f"{name}: shape {arr.shape} (rule: (n, 3) with n >= 3)")
        return None
    bad = ~np.isfinite(arr).all(axis=1)
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        problems.append(
            f"{name}: {int(bad.sum())} vertices not finite, first at row {first} = "
            f"{arr[first].tolist()} (rule: all coordinates finite)"
        )
        return None
    return np.ascontiguousarray(arr)


def _check_faces(name: str, F, n_vertices: int | None, problems: list[str]) -> np.ndarray | None:
    try:
        arr = np.asarray(F)
    except (TypeError, ValueError):
        problems.append(f"{name}: not convertible to an array (rule: (m, 3) integers)")
        return None
    if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 1:
        problems.append(f"{name}: shape {arr.shape} (rule: (m, 3) with m >= 1)")
        return None
    if not np.issubdtype(arr.dtype, np.integer):
        problems.append(f"{name}: dtype {arr.dtype} (rule: integer vertex indices)")
        return None
    if n_vertices is not None:
        lo, hi = int(arr.min()), int(arr.max())
        if lo < 0 or hi >= n_vertices:
            problems.append(
                f"{name}: indices span [{lo}, {hi}] (rule: within [0, {n_vertices - 1}])"
            )
            return None
    return np.ascontiguousarray(arr, dtype=np.int64)


def _check_color(name: str, c, problems: list[str]) -> tuple[float, float, float] | None:
    try:
        arr = np.asarray(c, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        arr = np.empty(0)
    if arr.shape != (3,) or not np.isfinite(arr).all() or (arr < 0).any() or (arr > 1).any():
        problems.append(f"{name}: {c!r} (rule: RGB triple with components in [0, 1])")
        return None
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _check_camera(camera, problems: list[str]) -> None:
    if camera is None:
        return
    if not isinstance(camera, Camera):
        problems.append(f"camera: {type(camera).__name__} (rule: a fabricdrape.render.Camera or None)")
        return
    p = np.asarray(camera.position_m, dtype=float)
    f = np.asarray(camera.focal_point_m, dtype=float)
    u = np.asarray(camera.view_up, dtype=float)
    for field, v in (("position_m", p), ("focal_point_m", f), ("view_up", u)):
        if v.shape != (3,) or not np.isfinite(v).all():
            problems.append(f"camera.{field}: {v.tolist()} (rule: 3 finite numbers)")
            return
    d = f - p
    if np.linalg.norm(d) <= 0:
        problems.append("camera: position_m == focal_point_m (rule: distinct points)")
    elif np.linalg.norm(np.cross(d, u)) <= 1e-9 * np.linalg.norm(d) * max(np.linalg.norm(u), 1e-300):
        problems.append(f"camera.view_up: {u.tolist()} (rule: not parallel to the view direction)")
    if not (0.0 < float(camera.view_angle_deg) < 180.0):
        problems.append(f"camera.view_angle_deg: {camera.view_angle_deg} (rule: in (0, 180))")


def _check_size(width, height, problems: list[str]) -> None:
    for name, v in (("width", width), ("height", height)):
        if not isinstance(v, (int, np.integer)) or isinstance(v, bool) or not (8 <= int(v) <= 16384):
            problems.append(f"{name}: {v!r} (rule: integer pixels in [8, 16384])")


def _raise_if(problems: list[str]) -> None:
    if problems:
        raise ValueError("invalid render input:\n  " + "\n  ".join(problems))


def _check_obstacles(obstacles, problems: list[str]) -> list[tuple[np.ndarray, np.ndarray]]:
    out = []
    if obstacles is None:
        return out
    for k, item in enumerate(obstacles):
        try:
            Vk, Fk = item
        except (TypeError, ValueError):
            problems.append(f"obstacles[{k}]: not a (V, F) pair")
            continue
        Vc = _check_vertices(f"obstacles[{k}] vertices V", Vk, problems)
        Fc = _check_faces(f"obstacles[{k}] faces F", Fk, None if Vc is None else len(Vc), problems)
        if Vc is not None and Fc is not None:
            out.append((Vc, Fc))
    return out


# --------------------------------------------------------------------------------------------
# VTK plumbing (lazy imports)
# --------------------------------------------------------------------------------------------
def _import_vtk():
    """Import the VTK modules used here; raise an ImportError naming the package if absent."""
    try:
        from vtkmodules import vtkRenderingOpenGL2  # noqa: F401  (registers OpenGL classes)
        from vtkmodules import vtkRenderingFreeType  # noqa: F401  (text rendering)
        from vtkmodules import vtkCommonCore, vtkCommonDataModel, vtkFiltersCore
        from vtkmodules import vtkFiltersSources, vtkRenderingCore
        from vtkmodules.util import numpy_support
    except ImportError as exc:
        raise ImportError(
            "fabricdrape.render needs the PyPI package 'vtk' (>= 9.4, whose wheels render "
            "off-screen through EGL or OSMesa): pip install 'vtk>=9.4'. Original error: "
            f"{exc}"
        ) from exc
    return {
        "gl": vtkRenderingOpenGL2,
        "core": vtkCommonCore,
        "dm": vtkCommonDataModel,
        "fc": vtkFiltersCore,
        "src": vtkFiltersSources,
        "rc": vtkRenderingCore,
        "np": numpy_support,
    }


def _import_pillow():
    try:
        from PIL import Image
    except ImportError as exc:
        raise ImportError(
            "fabricdrape.render.render_animation needs the PyPI package 'pillow' to write GIF "
            f"files: pip install pillow. Original error: {exc}"
        ) from exc
    return Image


#: Off-screen context back-ends tried in order by backend="auto". EGL first: it needs no
#: extra package beyond Mesa's EGL (present wherever libgl1-mesa-dri is), and it is what the
#: VTK wheel itself falls back to without X. OSMesa second.
_BACKENDS = {"egl": "vtkEGLRenderWindow", "osmesa": "vtkOSOpenGLRenderWindow"}


def _make_window(vtk, width: int, height: int, backend: str):
    """Create and initialise an off-screen render window. Failure of a back-end is detected
    with Initialize()/GetInitialized() *before* any drawing, because VTK segfaults if one
    renders into a window whose OpenGL functions failed to load."""
    if backend == "auto":
        order = ["egl", "osmesa"]
    elif backend in _BACKENDS:
        order = [backend]
    else:
        raise ValueError(f"backend: {backend!r} (rule: one of 'auto', 'egl', 'osmesa')")
    for name in order:
        win = getattr(vtk["gl"], _BACKENDS[name])()
        win.SetOffScreenRendering(1)
        win.SetSize(int(width), int(height))
        win.SetMultiSamples(0)  # anti-aliasing is done by FXAA, cheap on llvmpipe
        win.Initialize()
        if win.GetInitialized():
            return win
        win.Finalize()
    raise RuntimeError(
        f"no off-screen OpenGL context could be created (tried {order}). On Debian 12 install "
        "'libegl1 libgl1-mesa-dri' (EGL) or 'libosmesa6' (OSMesa); no X display is needed."
    )


def _polydata(vtk, V: np.ndarray, F: np.ndarray):
    """vtkPolyData of a triangle mesh, sharing nothing with the numpy inputs (deep copies)."""
    nps = vtk["np"]
    pts = vtk["core"].vtkPoints()
    pts.SetData(nps.numpy_to_vtk(np.ascontiguousarray(V, dtype=np.float64), deep=True))
    m = len(F)
    offsets = np.arange(0, 3 * m + 1, 3, dtype=np.int64)
    conn = np.ascontiguousarray(F, dtype=np.int64).reshape(-1)
    cells = vtk["dm"].vtkCellArray()
    cells.SetData(
        nps.numpy_to_vtkIdTypeArray(offsets, deep=True),
        nps.numpy_to_vtkIdTypeArray(conn, deep=True),
    )
    poly = vtk["dm"].vtkPolyData()
    poly.SetPoints(pts)
    poly.SetPolys(cells)
    return poly


def _smooth_normals_filter(vtk, poly):
    """Per-vertex normals, area-weighted over incident triangles, with no feature splitting
    (smooth shading) and no re-orientation (the cloth's winding defines front and back)."""
    nf = vtk["fc"].vtkPolyDataNormals()
    nf.SetInputData(poly)
    nf.SetSplitting(False)
    nf.SetConsistency(False)
    nf.SetAutoOrientNormals(False)
    nf.SetComputePointNormals(True)
    nf.SetComputeCellNormals(False)
    return nf


def _set_material(prop, color, *, specular: float, specular_power: float) -> None:
    prop.SetColor(*color)
    prop.SetInterpolationToPhong()
    prop.SetAmbient(0.18)
    prop.SetDiffuse(0.85)
    prop.SetSpecular(specular)
    prop.SetSpecularPower(specular_power)
    prop.SetSpecularColor(1.0, 1.0, 1.0)


def _nice_step(x: float) -> float:
    """The largest of 1, 2, 5 x 10^k not above x (grid spacing of the ground hint)."""
    e = math.floor(math.log10(x))
    base = 10.0**e
    for m in (5.0, 2.0, 1.0):
        if m * base <= x:
            return m * base
    return base


class _Scene:
    """Mutable VTK scene (window, renderer, actors). Internal: built once per call of the
    public functions, updated per animation frame, then finalised."""

    def __init__(
        self,
        cloth,
        obstacles,
        *,
        width,
        height,
        camera: Camera,
        cloth_color,
        cloth_back_color,
        obstacle_color,
        background,
        ground: bool,
        ground_y_m: float | None,
        frame_points: np.ndarray,
        title,
        shadows: bool,
        backend: str,
    ):
        vtk = self.vtk = _import_vtk()
        rc = vtk["rc"]
        self.window = _make_window(vtk, width, height, backend)
        ren = self.renderer = rc.vtkRenderer()
        self.window.AddRenderer(ren)

        # Background: a vertical gradient reads as "studio", a single colour keeps tests exact.
        bg = np.asarray(background, dtype=float)
        if bg.shape == (2, 3):
            ren.GradientBackgroundOn()
            ren.SetBackground2(*bg[0])  # top
            ren.SetBackground(*bg[1])  # bottom
        else:
            ren.SetBackground(*bg.reshape(3))

        # Cloth: front and back materials (double sided; no culling).
        self.cloth_poly = None
        if cloth is not None:
            Vc, Fc = cloth
            self.cloth_poly = _polydata(vtk, Vc, Fc)
            self.cloth_normals = _smooth_normals_filter(vtk, self.cloth_poly)
            mapper = rc.vtkPolyDataMapper()
            mapper.SetInputConnection(self.cloth_normals.GetOutputPort())
            actor = rc.vtkActor()
            actor.SetMapper(mapper)
            _set_material(actor.GetProperty(), cloth_color, specular=0.12, specular_power=12.0)
            back = rc.vtkProperty()
            _set_material(back, cloth_back_color, specular=0.05, specular_power=8.0)
            actor.SetBackfaceProperty(back)
            ren.AddActor(actor)

        for Vo, Fo in obstacles:
            nf = _smooth_normals_filter(vtk, _polydata(vtk, Vo, Fo))
            mapper = rc.vtkPolyDataMapper()
            mapper.SetInputConnection(nf.GetOutputPort())
            actor = rc.vtkActor()
            actor.SetMapper(mapper)
            _set_material(actor.GetProperty(), obstacle_color, specular=0.25, specular_power=30.0)
            ren.AddActor(actor)

        centre, radius = _bounding_ball(frame_points)
        if ground:
            self._add_ground(centre, radius, frame_points, ground_y_m, grid=not shadows)

        self._add_lights()

        cam = ren.GetActiveCamera()
        cam.SetPosition(*camera.position_m)
        cam.SetFocalPoint(*camera.focal_point_m)
        cam.SetViewUp(*camera.view_up)
        cam.SetViewAngle(camera.view_angle_deg)
        cam.OrthogonalizeViewUp()
        ren.ResetCameraClippingRange()

        if title:
            txt = vtk["rc"].vtkTextActor()
            txt.SetInput(str(title))
            tp = txt.GetTextProperty()
            tp.SetFontSize(max(12, int(height) // 32))
            tp.SetColor(0.15, 0.15, 0.18)
            tp.SetFontFamilyToArial()
            txt.SetDisplayPosition(max(6, int(width) // 100), int(height) - max(12, int(height) // 32) - max(6, int(height) // 60))
            ren.AddViewProp(txt)

        if shadows:
            self._enable_shadows()
        else:
            ren.UseFXAAOn()

    # ----------------------------------------------------------------------------------------
    def _add_ground(self, centre, radius, frame_points, ground_y_m, grid: bool):
        """A large floor plane just below the lowest point, with a faint metric grid (not
        with shadows: VTK's shadow-map shaders fail to compile for line primitives)."""
        vtk = self.vtk
        rc, src = vtk["rc"], vtk["src"]
        y = float(frame_points[:, 1].min()) - 2e-3 * radius if ground_y_m is None else float(ground_y_m)
        half = 15.0 * radius
        cx, cz = float(centre[0]), float(centre[2])
        plane = src.vtkPlaneSource()
        plane.SetOrigin(cx - half, y, cz - half)
        plane.SetPoint1(cx + half, y, cz - half)
        plane.SetPoint2(cx - half, y, cz + half)
        plane.SetNormal(0.0, 1.0, 0.0)
        mapper = rc.vtkPolyDataMapper()
        mapper.SetInputConnection(plane.GetOutputPort())
        actor = rc.vtkActor()
        actor.SetMapper(mapper)
        p = actor.GetProperty()
        p.SetColor(*GROUND_COLOR)
        p.SetAmbient(0.25)
        p.SetDiffuse(0.75)
        p.SetSpecular(0.0)
        self.renderer.AddActor(actor)
        if not grid:
            return

        # Grid lines a hair above the floor (avoids depth fighting), spacing 1/2/5 x 10^k m.
        step = _nice_step(radius / 2.0)
        n = int(math.ceil(half / step))
        x0 = math.floor(cx / step) * step
        z0 = math.floor(cz / step) * step
        pts, lines = [], []
        yg = y + 1e-3 * radius
        for i in range(-n, n + 1):
            xi, zi = x0 + i * step, z0 + i * step
            pts += [(xi, yg, cz - half), (xi, yg, cz + half), (cx - half, yg, zi), (cx + half, yg, zi)]
            k = len(pts)
            lines += [(k - 4, k - 3), (k - 2, k - 1)]
        nps = vtk["np"]
        vpts = vtk["core"].vtkPoints()
        vpts.SetData(nps.numpy_to_vtk(np.asarray(pts, dtype=np.float64), deep=True))
        ca = vtk["dm"].vtkCellArray()
        L = np.asarray(lines, dtype=np.int64)
        ca.SetData(
            nps.numpy_to_vtkIdTypeArray(np.arange(0, 2 * len(L) + 1, 2, dtype=np.int64), deep=True),
            nps.numpy_to_vtkIdTypeArray(L.reshape(-1), deep=True),
        )
        grid = vtk["dm"].vtkPolyData()
        grid.SetPoints(vpts)
        grid.SetLines(ca)
        gm = rc.vtkPolyDataMapper()
        gm.SetInputData(grid)
        ga = rc.vtkActor()
        ga.SetMapper(gm)
        gp = ga.GetProperty()
        gp.SetColor(*GRID_COLOR)
        gp.SetLighting(False)
        self.renderer.AddActor(ga)

    def _add_lights(self):
        """Key, fill and rim lights attached to the camera (positions in camera coordinates:
        the camera at (0, 0, 1) looking at the origin, +y up), so that any view is lit the
        same way: a warm key from the upper left, a cool weaker fill from the right, a rim
        light from behind for silhouettes. Two-sided lighting lights the cloth's back."""
        rc = self.vtk["rc"]
        ren = self.renderer
        ren.AutomaticLightCreationOff()
        ren.RemoveAllLights()
        ren.TwoSidedLightingOn()
        for pos, color, intensity in (
            ((-1.0, 1.2, 1.0), (1.0, 0.97, 0.92), 1.0),  # key
            ((1.2, 0.1, 0.8), (0.85, 0.90, 1.0), 0.45),  # fill
            ((0.3, 0.8, -1.0), (1.0, 1.0, 1.0), 0.30),  # rim
        ):
            light = rc.vtkLight()
            light.SetLightTypeToCameraLight()
            light.SetPosition(*pos)
            light.SetFocalPoint(0.0, 0.0, 0.0)
            light.SetColor(*color)
            light.SetIntensity(intensity)
            ren.AddLight(light)

    def _enable_shadows(self):
        """Shadow maps (vtkShadowMapPass) for every light, plus the opaque/overlay passes."""
        from vtkmodules import vtkRenderingOpenGL2 as gl

        seq = gl.vtkSequencePass()
        passes = gl.vtkRenderPassCollection()
        shadows = gl.vtkShadowMapPass()
        shadows.GetShadowMapBakerPass().SetResolution(2048)  # default 256 gives jagged edges
        passes.AddItem(shadows.GetShadowMapBakerPass())
        passes.AddItem(shadows)
        passes.AddItem(gl.vtkOverlayPass())
        seq.SetPasses(passes)
        cam_pass = gl.vtkCameraPass()
        cam_pass.SetDelegatePass(seq)
        self.renderer.SetPass(cam_pass)

    # ----------------------------------------------------------------------------------------
    def set_cloth_vertices(self, V: np.ndarray) -> None:
        nps = self.vtk["np"]
        self.cloth_poly.GetPoints().SetData(
            nps.numpy_to_vtk(np.ascontiguousarray(V, dtype=np.float64), deep=True)
        )
        self.cloth_poly.Modified()

    def render_rgb(self) -> np.ndarray:
        """Render and return the image as (height, width, 3) uint8, row 0 at the top."""
        self.window.Render()
        rc = self.vtk["rc"]
        grab = rc.vtkWindowToImageFilter()
        grab.SetInput(self.window)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.Update()
        img = grab.GetOutput()
        w, h, _ = img.GetDimensions()
        arr = self.vtk["np"].vtk_to_numpy(img.GetPointData().GetScalars())
        arr = arr.reshape(h, w, -1)[:, :, :3]
        return np.ascontiguousarray(arr[::-1])  # VTK's rows start at the bottom

    def close(self) -> None:
        self.window.Finalize()


def _write_png(path: Path, rgb: np.ndarray, vtk) -> None:
    """Write (h, w, 3) uint8 with VTK's own PNG writer (no extra package for stills)."""
    h, w, _ = rgb.shape
    img = vtk["dm"].vtkImageData()
    img.SetDimensions(w, h, 1)
    flat = np.ascontiguousarray(rgb[::-1]).reshape(-1, 3)
    img.GetPointData().SetScalars(vtk["np"].numpy_to_vtk(flat, deep=True))
    from vtkmodules.vtkIOImage import vtkPNGWriter

    writer = vtkPNGWriter()
    writer.SetFileName(str(path))
    writer.SetInputData(img)
    writer.Write()
    if writer.GetErrorCode() != 0 or not path.exists():
        raise OSError(f"path_png: could not write {str(path)!r}")


def _prepare(cloth, obstacles, width, height, camera, colors: dict, problems: list[str]):
    cloth_c = None
    if cloth is not None:
        try:
            Vc, Fc = cloth
        except (TypeError, ValueError):
            problems.append("cloth: not a (V, F) pair")
        else:
            Vv = _check_vertices("cloth vertices V", Vc, problems)
            Ff = _check_faces("cloth faces F", Fc, None if Vv is None else len(Vv), problems)
            if Vv is not None and Ff is not None:
                cloth_c = (Vv, Ff)
    obs = _check_obstacles(obstacles, problems)
    _check_size(width, height, problems)
    _check_camera(camera, problems)
    checked = {k: _check_color(k, v, problems) for k, v in colors.items()}
    return cloth_c, obs, checked


def _check_background(background, problems):
    bg = np.asarray(background, dtype=float) if background is not None else None
    if bg is None or bg.shape not in ((3,), (2, 3)) or not np.isfinite(bg).all() or (bg < 0).any() or (bg > 1).any():
        problems.append(f"background: {background!r} (rule: an RGB triple or a (top, bottom) pair of them, in [0, 1])")


# --------------------------------------------------------------------------------------------
# Public API
# --------------------------------------------------------------------------------------------
def render_image(
    cloth=None,
    obstacles: Sequence = (),
    *,
    width: int = 1200,
    height: int = 900,
    camera: Camera | None = None,
    cloth_color=DEFAULT_CLOTH_COLOR,
    cloth_back_color=DEFAULT_CLOTH_BACK_COLOR,
    obstacle_color=DEFAULT_OBSTACLE_COLOR,
    background=DEFAULT_BACKGROUND,
    ground: bool = True,
    ground_y_m: float | None = None,
    title: str | None = None,
    shadows: bool = False,
    backend: str = "auto",
) -> np.ndarray:
    """Render the scene off-screen and return the pixels.

    Same arguments as :func:`render_scene` (without the path). Returns a (height, width, 3)
    uint8 RGB array, row 0 at the top of the image.
    """
    problems: list[str] = []
    cloth_c, obs, colors = _prepare(
        cloth, obstacles, width, height, camera,
        {"cloth_color": cloth_color, "cloth_back_color": cloth_back_color, "obstacle_color": obstacle_color},
        problems,
    )
    _check_background(background, problems)
    if cloth is None and not obstacles:
        problems.append("cloth, obstacles: nothing to render (rule: a cloth or at least one obstacle)")
    _raise_if(problems)
    parts = ([cloth_c[0]] if cloth_c else []) + [V for V, _ in obs]
    frame_points = np.concatenate(parts, axis=0)
    cam = camera if camera is not None else auto_camera(frame_points)
    scene = _Scene(
        cloth_c, obs, width=width, height=height, camera=cam,
        cloth_color=colors["cloth_color"], cloth_back_color=colors["cloth_back_color"],
        obstacle_color=colors["obstacle_color"], background=background, ground=ground,
        ground_y_m=ground_y_m, frame_points=frame_points, title=title, shadows=shadows,
        backend=backend,
    )
    try:
        return scene.render_rgb()
    finally:
        scene.close()


def render_scene(
    path_png,
    cloth=None,
    obstacles: Sequence = (),
    *,
    width: int = 1200,
    height: int = 900,
    camera: Camera | None = None,
    cloth_color=DEFAULT_CLOTH_COLOR,
    cloth_back_color=DEFAULT_CLOTH_BACK_COLOR,
    obstacle_color=DEFAULT_OBSTACLE_COLOR,
    background=DEFAULT_BACKGROUND,
    ground: bool = True,
    ground_y_m: float | None = None,
    title: str | None = None,
    shadows: bool = False,
    backend: str = "auto",
) -> Path:
    """Render cloth and obstacles headless (no display, no GPU) to a PNG file.

    Smooth (per-vertex normal, Phong) shading under a key, a fill and a rim light; the cloth
    is double sided (back faces in ``cloth_back_color``); obstacles in a neutral material; a
    floor plane with a faint grid just under the lowest point; 3/4 elevated auto camera.

    Args:
        path_png: output file (str or Path); its directory must exist.
        cloth: ``(V, F)``: V (n, 3) float vertex positions in metres, F (m, 3) int
            triangles, or None for obstacles only.
        obstacles: sequence of ``(V, F)`` meshes, same layout.
        width, height: image size in pixels.
        camera: a :class:`Camera`, or None for :func:`auto_camera` framing every vertex.
        cloth_color, cloth_back_color, obstacle_color: RGB in [0, 1].
        background: RGB, or a (top, bottom) pair of RGB for a vertical gradient.
        ground: draw the floor plane and grid.
        ground_y_m: floor height in metres; None puts it just under the lowest vertex.
        title: text drawn at the top left, or None.
        shadows: shadow maps for all lights (slower; no FXAA anti-aliasing, no floor grid,
            no background gradient).
        backend: "auto" (EGL, then OSMesa), "egl" or "osmesa".
    Returns:
        The Path written.
    Raises:
        ValueError: bad input, naming every offending argument (e.g. non-finite vertices).
        ImportError: the 'vtk' package is not installed.
        RuntimeError: no off-screen OpenGL context could be created.
    """
    rgb = render_image(
        cloth, obstacles, width=width, height=height, camera=camera, cloth_color=cloth_color,
        cloth_back_color=cloth_back_color, obstacle_color=obstacle_color,
        background=background, ground=ground, ground_y_m=ground_y_m, title=title,
        shadows=shadows, backend=backend,
    )
    path = Path(path_png)
    _write_png(path, rgb, _import_vtk())
    return path


def render_animation(
    path,
    frames: Sequence,
    F,
    obstacles: Sequence = (),
    *,
    fps: float = 20.0,
    width: int = 640,
    height: int = 480,
    camera: Camera | None = None,
    cloth_color=DEFAULT_CLOTH_COLOR,
    cloth_back_color=DEFAULT_CLOTH_BACK_COLOR,
    obstacle_color=DEFAULT_OBSTACLE_COLOR,
    background=DEFAULT_BACKGROUND,
    ground: bool = True,
    ground_y_m: float | None = None,
    title: str | None = None,
    loop: bool = True,
    backend: str = "auto",
) -> Path:
    """Render a cloth animation (fixed topology F, one vertex array per frame) to a GIF.

    The camera is fixed: given, or auto-framed on the union of all frames and obstacles, and
    the floor sits under the lowest point of all frames, so the cloth visibly falls onto it.

    Args:
        path: output ``.gif`` file.
        frames: sequence of k >= 1 arrays (n, 3) of cloth vertex positions in metres.
        F: (m, 3) int triangles of the cloth.
        obstacles: sequence of static ``(V, F)`` meshes.
        fps: frames per second, in (0, 100]; the frame delay is rounded to whole ms.
        loop: repeat forever (True) or play once.
        Other arguments as in :func:`render_scene`.
    Returns:
        The Path written.
    Raises:
        ValueError: bad input (names the frame index of non-finite or mis-shaped vertices);
            a path not ending in .gif.
        ImportError: 'vtk' or 'pillow' missing.
    """
    problems: list[str] = []
    path = Path(path)
    if path.suffix.lower() != ".gif":
        problems.append(f"path: {str(path)!r} (rule: a .gif file; MP4 is not supported)")
    if not (isinstance(fps, (int, float)) and math.isfinite(fps) and 0 < fps <= 100):
        problems.append(f"fps: {fps!r} (rule: in (0, 100])")
    frames_c = []
    n0 = None
    try:
        frame_list = list(frames)
    except TypeError:
        frame_list = []
        problems.append("frames: not a sequence of (n, 3) arrays")
    if not frame_list and "frames: not a sequence of (n, 3) arrays" not in problems:
        problems.append("frames: empty (rule: at least one frame)")
    for k, Vk in enumerate(frame_list):
        Vc = _check_vertices(f"frames[{k}]", Vk, problems)
        if Vc is None:
            continue
        if n0 is None:
            n0 = len(Vc)
        elif len(Vc) != n0:
            problems.append(f"frames[{k}]: {len(Vc)} vertices (rule: same as frames[0], {n0})")
            continue
        frames_c.append(Vc)
    Fc = _check_faces("F", F, n0, problems)
    obs = _check_obstacles(obstacles, problems)
    _check_size(width, height, problems)
    _check_camera(camera, problems)
    _check_background(background, problems)
    colors = {
        k: _check_color(k, v, problems)
        for k, v in {"cloth_color": cloth_color, "cloth_back_color": cloth_back_color, "obstacle_color": obstacle_color}.items()
    }
    _raise_if(problems)
    Image = _import_pillow()

    frame_points = np.concatenate(frames_c + [V for V, _ in obs], axis=0)
    cam = camera if camera is not None else auto_camera(frame_points)
    scene = _Scene(
        (frames_c[0], Fc), obs, width=width, height=height, camera=cam,
        cloth_color=colors["cloth_color"], cloth_back_color=colors["cloth_back_color"],
        obstacle_color=colors["obstacle_color"], background=background, ground=ground,
        ground_y_m=ground_y_m, frame_points=frame_points, title=title, shadows=False,
        backend=backend,
    )
    images = []
    try:
        for Vk in frames_c:
            scene.set_cloth_vertices(Vk)
            images.append(Image.fromarray(scene.render_rgb()))
    finally:
        scene.close()
    duration_ms = int(round(1000.0 / fps))
    # One shared adaptive palette keeps colours stable between frames (no flicker).
    first = images[0].quantize(colors=255, method=Image.Quantize.MEDIANCUT)
    pal_frames = [first] + [im.quantize(palette=first, dither=Image.Dither.NONE) for im in images[1:]]
    save_kw = dict(save_all=True, append_images=pal_frames[1:], duration=duration_ms, optimize=False, disposal=1)
    if loop:
        save_kw["loop"] = 0
    pal_frames[0].save(path, format="GIF", **save_kw)
    return path
