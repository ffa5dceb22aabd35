"""Parametric mannequin generator: measurements (cm) -> a watertight, smooth Body.

The body is an implicit surface, the smooth union (sdf.smooth_min) of
  * a lofted torso (sdf.LoftedTorso: superelliptic sections at landmark stations, monotone
    cubic in between, superellipsoidal caps over the shoulders and below the pelvis),
  * two breast ellipsoids, a neck (round cone), head and jaw ellipsoids,
  * arms in an A-pose (round cones shoulder - upper arm - elbow - forearm - wrist, a
    flattened hand) and legs (round cones hip - thigh - knee - calf - ankle, a foot ellipsoid
    cut flat at y = 0).
The cross-section scales at the girth landmarks (bust, underbust, waist, high hip, hip) and
the neck radius are calibrated by fixed-point iteration so that the tape girth (convex hull
perimeter of the horizontal section, arms excluded) of the implicit surface equals the asked
girth. The surface is then meshed (meshing.mesh_field: marching cubes, relaxation onto the
exact surface), so the mesh's vertices lie on the calibrated surface.

Frame: metres, +Y up, floor at y = 0, facing +Z, the body's left on +x; centred on the
bounding box in x and z.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from .. import _core
from ..body import Body, BodyReport
from ..errors import InvalidInputError
from . import meshing, sdf
from .measurements import GIRTH_LANDMARKS, resolve

#: Part names of a generated body (index = label in Body.parts).
BODY_PARTS = ("torso", "head", "upper_arm_l", "upper_arm_r", "forearm_l", "forearm_r", "leg_l", "leg_r")
#: Part names of a dress form.
DRESS_FORM_PARTS = ("torso", "neck", "stand")

#: Arm abduction of the A-pose, degrees from vertical.
ARM_ABDUCTION_DEG = 37.0
#: Horizontal gap (m) the generator keeps between the arms and the torso at the armpit
#: and bust levels.
ARM_CLEARANCE_M = 0.035
#: Marching-cubes grid step (m): about 1.3 cm triangles, 20-30k triangles for a body.
GRID_STEP_M = 0.0125

_TORSO_GIRTHS = ("hip_girth", "high_hip_girth", "waist_girth", "underbust_girth", "bust_girth")


@dataclass(frozen=True)
class _Component:
    """One primitive of the implicit body: field, part, blend width with the rest, bbox."""

    name: str
    part: str
    field: Callable[[np.ndarray], np.ndarray]
    blend_m: float
    lo: np.ndarray
    hi: np.ndarray


class _Model:
    """The implicit body for one set of calibration scales (immutable)."""

    def __init__(self, torso: sdf.LoftedTorso, components: List[_Component]):
        self.torso = torso
        self.components = components

    def field(self, P: np.ndarray, exclude_parts: Tuple[str, ...] = ()) -> np.ndarray:
        """Signed field (m, negative inside) at P (N, 3); parts in exclude_parts left out."""
        f = self.torso(P)
        for c in self.components:
            if c.part in exclude_parts:
                continue
            g = np.full(len(P), 1.0)
            pad = c.blend_m + 0.05
            near = np.all((P >= c.lo - pad) & (P <= c.hi + pad), axis=1)
            if near.any():
                g[near] = c.field(P[near])
            f = sdf.smooth_min(f, g, c.blend_m)
        return f

    def labels(self, P: np.ndarray, part_names: Tuple[str, ...]) -> np.ndarray:
        """Part label per point: the part of the primitive with the smallest raw field."""
        best = self.torso(P)
        lab = np.zeros(len(P), np.int32)
        for c in self.components:
            g = c.field(P)
            better = g < best
            best = np.where(better, g, best)
            lab[better] = part_names.index(c.part)
        return lab

    def bounds(self) -> Tuple[np.ndarray, np.ndarray]:
        st = self.torso.stations
        half = st[:, 1].max()
        lo = np.array([-half, st[0, 0] - self.torso.cap_bottom_m, (st[:, 5] - st[:, 3]).min()])
        hi = np.array([half, st[-1, 0] + self.torso.cap_top_m, (st[:, 5] + st[:, 2]).max()])
        for c in self.components:
            lo, hi = np.minimum(lo, c.lo), np.maximum(hi, c.hi)
        return lo - 0.01, hi + 0.01


def _superellipse_perimeter(a: float, bf: float, bb: float, n: float, samples: int = 720) -> float:
    """Perimeter of the section |x/a|^n + |z/b|^n = 1 (b = bf for z > 0, bb below)."""
    t = np.linspace(0.0, 2.0 * math.pi, samples, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    x = a * np.sign(c) * np.abs(c) ** (2.0 / n)
    z = np.where(s > 0, bf, bb) * np.sign(s) * np.abs(s) ** (2.0 / n)
    P = np.stack([x, z], axis=1)
    return float(np.linalg.norm(np.roll(P, -1, axis=0) - P, axis=1).sum())


# Section shapes per station: (a, bf, bb) relative to the half width a = 1, exponent n,
# centre z as a fraction of the height. Chosen by eye after adult female body-scan outlines
# (front/back depth ratios), not fitted to data.
_SHAPES = {
    "pelvis_bottom": (1.0, 0.58, 0.66, 2.2, -0.004),
    "hip_girth": (1.0, 0.60, 0.72, 2.3, -0.004),
    "high_hip_girth": (1.0, 0.62, 0.66, 2.2, 0.0),
    "waist_girth": (1.0, 0.66, 0.60, 2.1, 0.006),
    "underbust_girth": (1.0, 0.66, 0.70, 2.2, 0.004),
    "bust_girth": (1.0, 0.60, 0.70, 2.3, 0.002),
    "armpit": (1.0, 0.60, 0.68, 2.4, 0.0),
    "shoulder": (1.0, 0.42, 0.48, 2.6, -0.004),
}


class _Builder:
    """Primitives from resolved measurements (cm) and calibration scales."""

    def __init__(self, m: Dict[str, float], kind: str):
        self.m = m
        self.kind = kind
        cm = 0.01
        self.H = m["height"] * cm
        self.y = {k: m[k] * cm for k in ("neck_height", "shoulder_height", "bust_height", "underbust_height",
                                          "waist_height", "high_hip_height", "hip_height", "knee_height")}
        self.y["crotch"] = m["inside_leg_length"] * cm
        self.unit_perimeter = {k: _superellipse_perimeter(*v[:4]) for k, v in _SHAPES.items()}

    def initial_scales(self) -> Dict[str, float]:
        s = {g: self.m[g] * 0.01 / self.unit_perimeter[g] for g in _TORSO_GIRTHS}
        # The breasts add to the bust girth; start the chest wall near the underbust.
        s["bust_girth"] = 0.5 * (s["bust_girth"] + s["underbust_girth"] * 1.05)
        s["neck"] = self.m["neck_girth"] * 0.01 / (2.0 * math.pi)
        return s

    def build(self, s: Dict[str, float]) -> _Model:
        m, H, y = self.m, self.H, self.y
        body = self.kind == "body"
        sw = m["shoulder_width"] * 0.01
        st = []

        def station(yy, shape, scale):
            a, bf, bb, n, zc = _SHAPES[shape]
            st.append([yy, scale * a, scale * bf, scale * bb, n, zc * H])

        if body:
            station(y["crotch"] + 0.035 * H / 1.68, "pelvis_bottom", 0.93 * s["hip_girth"])
        else:
            station(y["hip_height"] - 0.10 * H / 1.68, "pelvis_bottom", 0.97 * s["hip_girth"])
        for g in _TORSO_GIRTHS:
            station(y[GIRTH_LANDMARKS[g]], g, s[g])
        y_sh_station = y["shoulder_height"] - 0.035 * H / 1.68
        y_armpit = y["bust_height"] + 0.45 * (y_sh_station - y["bust_height"])
        station(y_armpit, "armpit", 1.0 * s["bust_girth"])
        self.armpit_height_m = y_armpit
        a_sh = 0.5 * sw - (0.035 if body else 0.012)
        if body:
            # Shoulder joint at the acromion, moved out if needed so that the arm's inner
            # surface clears the torso by ARM_CLEARANCE_M at the armpit and bust levels (a
            # wide chest with narrow shoulders would otherwise touch the arms); the shoulder
            # section then widens with it so the arm stays attached.
            th = math.radians(ARM_ABDUCTION_DEG)
            r_in = 1.05 * m["upper_arm_girth"] * 0.01 / (2 * math.pi) / math.cos(th)
            s_y = y_sh_station + 0.005
            cup = max(m["bust_girth"] - m["underbust_girth"], 2.0) * 0.01
            a_bust = st[_TORSO_GIRTHS.index("bust_girth") + 1][1]
            widths = [(y_armpit, st[-1][1]), (y["bust_height"], max(a_bust, 0.5 * a_bust + 0.055 + 0.12 * cup))]
            need = max(w + ARM_CLEARANCE_M + r_in - (s_y - yy) * math.tan(th) for yy, w in widths)
            self.shoulder_x = max(0.5 * sw - 0.012, need)
            a_sh = max(a_sh, self.shoulder_x - 0.023)
        depth = 0.55 * s["bust_girth"]
        st.append([y_sh_station, a_sh, 0.50 / 0.55 * depth, 0.56 / 0.55 * depth, 2.6, -0.004 * H])
        cap_top = 0.75 * (y["neck_height"] - y_sh_station)
        torso = sdf.LoftedTorso(np.array(st), cap_top_m=cap_top,
                                cap_bottom_m=(0.045 if body else 0.012) * H / 1.68, cap_exponent=2.5)
        comps: List[_Component] = []

        def add(name, part, fn, k, lo, hi):
            comps.append(_Component(name, part, fn, k, np.asarray(lo, float), np.asarray(hi, float)))

        # Breasts: protrusion from the bust - underbust difference.
        cup = max(m["bust_girth"] - m["underbust_girth"], 2.0) * 0.01
        bust_p = torso.params(np.array([y["bust_height"]]))[0]
        a_b, bf_b, zc_b = bust_p[0], bust_p[1], bust_p[4]
        bx = 0.5 * a_b
        rz = 0.035 + 0.25 * cup
        rx = ry = 0.055 + 0.12 * cup
        bz = zc_b + 0.8 * bf_b + 0.15 * cup - rz + 0.02
        for side in (1.0, -1.0):
            c = np.array([side * bx, y["bust_height"] + 0.005, bz])
            r = np.array([rx, ry, rz])
            add("breast", "torso", lambda P, c=c, r=r: sdf.ellipsoid(P, c, r), 0.03, c - r, c + r)

        # Neck and head.
        zc_sh = -0.004 * H
        r_neck = s["neck"]
        z_neck = zc_sh - 0.01 * H / 1.68
        n0 = np.array([0.0, y_sh_station - 0.02, z_neck])
        if body:
            head_ry = 0.065 * H
            hg = m["head_girth"] * 0.01
            # head ellipse x:z = 0.8:1, Ramanujan perimeter approximation for the girth.
            q = 0.8
            hz = hg / (math.pi * (3 * (1 + q) - math.sqrt((3 + q) * (1 + 3 * q))))
            hx = q * hz
            hc = np.array([0.0, H - head_ry, z_neck + 0.02 * H / 1.68])
            n1 = np.array([0.0, hc[1] - 0.5 * head_ry, z_neck + 0.012])
            add("neck", "head", lambda P: sdf.round_cone(P, n0, n1, r_neck, r_neck), 0.03,
                np.minimum(n0, n1) - r_neck, np.maximum(n0, n1) + r_neck)
            hr = np.array([hx, head_ry, hz])
            add("head", "head", lambda P: sdf.ellipsoid(P, hc, hr), 0.03, hc - hr, hc + hr)
            jc = hc + np.array([0.0, -0.45 * head_ry, 0.35 * hz])
            jr = np.array([0.62 * hx, 0.5 * head_ry, 0.62 * hz])
            add("jaw", "head", lambda P: sdf.ellipsoid(P, jc, jr), 0.03, jc - jr, jc + jr)
        else:
            top = y["neck_height"] + 0.04 * H / 1.68
            c = np.array([0.0, 0.5 * (n0[1] + top), z_neck])
            hh = 0.5 * (top - n0[1])
            add("neck", "neck", lambda P: sdf.vertical_cylinder(P, c, r_neck, hh, 0.008), 0.025,
                c - [r_neck, hh, r_neck], c + [r_neck, hh, r_neck])

        self.joints = {"neck": np.array([0.0, y_sh_station + 0.02, z_neck])}
        if body:
            self._arms(add, sw, y_sh_station, zc_sh)
            self._legs(add, torso)
        else:
            self._stand(add, torso)
        return _Model(torso, comps)

    def _arms(self, add, sw, y_sh_station, zc_sh):
        m, H = self.m, self.H
        th = math.radians(ARM_ABDUCTION_DEG)
        L = m["arm_length"] * 0.01
        r_ua = m["upper_arm_girth"] * 0.01 / (2 * math.pi)
        r_wr = m["wrist_girth"] * 0.01 / (2 * math.pi)
        for side, sfx in ((1.0, "l"), (-1.0, "r")):
            d = np.array([side * math.sin(th), -math.cos(th), 0.0])
            fwd = math.radians(8.0)  # forearm bent slightly forward
            d2 = np.array([side * math.sin(th) * math.cos(fwd), -math.cos(th) * math.cos(fwd), math.sin(fwd)])
            S = np.array([side * self.shoulder_x, y_sh_station + 0.005, zc_sh])
            E = S + 0.54 * L * d
            W = E + 0.46 * L * d2
            chain = [(S, 1.05 * r_ua), (S + 0.45 * 0.54 * L * d, r_ua), (E, 0.8 * r_ua),
                     (E + 0.25 * 0.46 * L * d2, 0.85 * r_ua), (W, r_wr)]
            for i, ((p, rp), (q, rq)) in enumerate(zip(chain, chain[1:])):
                part = f"upper_arm_{sfx}" if i < 2 else f"forearm_{sfx}"
                add(f"arm{i}", part, lambda P, p=p, q=q, rp=rp, rq=rq: sdf.round_cone(P, p, q, rp, rq),
                    0.006, np.minimum(p, q) - rp, np.maximum(p, q) + rp)
            # Hand: a round cone flattened across the palm (thickness along the arm plane's
            # normal to the axis), palm facing the thigh.
            hand_len = 0.108 * H
            T = W + hand_len * d2
            thin = np.array([-side * math.cos(th), -math.sin(th), 0.0])
            flat = 0.6

            def hand(P, W=W, T=T, thin=thin):
                Q = P - W
                Q = Q + ((1.0 / flat - 1.0) * (Q @ thin))[:, None] * thin
                return flat * sdf.round_cone(Q, np.zeros(3), T - W, 1.35 * r_wr, 0.9 * r_wr)

            add("hand", f"forearm_{sfx}", hand, 0.02, np.minimum(W, T) - 0.05, np.maximum(W, T) + 0.05)
            self.joints[f"shoulder_{sfx}"] = S
            self.joints[f"elbow_{sfx}"] = E
            self.joints[f"wrist_{sfx}"] = W

    def _legs(self, add, torso):
        m, H, y = self.m, self.H, self.y
        hip_p = torso.params(np.array([y["hip_height"]]))[0]
        x_hip = 0.55 * hip_p[0]
        r_th = m["thigh_girth"] * 0.01 / (2 * math.pi)
        r_kn = m["knee_girth"] * 0.01 / (2 * math.pi)
        r_ca = m["calf_girth"] * 0.01 / (2 * math.pi)
        r_an = m["ankle_girth"] * 0.01 / (2 * math.pi)
        y_ankle = 0.045 * H
        for side, sfx in ((1.0, "l"), (-1.0, "r")):
            def at(yy, dz=0.0):
                frac = (y["hip_height"] - yy) / (y["hip_height"] - y_ankle)
                return np.array([side * (x_hip + 0.025 * frac), yy, hip_p[4] + dz])

            Hj = at(y["hip_height"] + 0.01)
            chain = [(Hj, 0.8 * r_th), (at(y["crotch"] - 0.04), r_th), (at(y["knee_height"], 0.01), r_kn),
                     (at(y["knee_height"] - 0.35 * (y["knee_height"] - y_ankle), 0.0), r_ca),
                     (at(y_ankle + r_an, -0.005), r_an)]
            for i, ((p, rp), (q, rq)) in enumerate(zip(chain, chain[1:])):
                add(f"leg{i}", f"leg_{sfx}", lambda P, p=p, q=q, rp=rp, rq=rq: sdf.round_cone(P, p, q, rp, rq),
                    0.04 if i == 0 else 0.006, np.minimum(p, q) - rp, np.maximum(p, q) + rp)
            A = chain[-1][0]
            s = H / 1.68
            fc = np.array([A[0] + side * 0.005, 0.03 * s, A[2] + 0.055 * s])
            fr = np.array([0.045, 0.045, 0.125]) * s

            def foot(P, fc=fc, fr=fr):
                return sdf.smooth_max(sdf.ellipsoid(P, fc, fr), -P[:, 1], 0.01)

            add("foot", f"leg_{sfx}", foot, 0.03, fc - fr, fc + fr)
            self.joints[f"hip_{sfx}"] = Hj
            self.joints[f"knee_{sfx}"] = chain[2][0]
            self.joints[f"ankle_{sfx}"] = A

    def _stand(self, add, torso):
        y0 = torso.stations[0, 0] - torso.cap_bottom_m
        zc = torso.stations[0, 5]
        r_pole, base_top = 0.015, 0.03
        # The pole starts at the base's top so the blend cannot push the base below y = 0.
        c = np.array([0.0, 0.5 * (y0 + base_top), zc])
        hh = 0.5 * (y0 - base_top) + 0.01
        add("pole", "stand", lambda P: sdf.vertical_cylinder(P, c, r_pole, hh), 0.02,
            c - [r_pole, hh, r_pole], c + [r_pole, hh, r_pole])
        cb = np.array([0.0, 0.015, zc])
        add("base", "stand", lambda P: sdf.vertical_cylinder(P, cb, 0.2, 0.015, 0.008), 0.02,
            cb - [0.2, 0.015, 0.2], cb + [0.2, 0.015, 0.2])


def _field_girths(model: _Model, heights_m: np.ndarray, exclude: Tuple[str, ...],
                  rays: int = 200) -> np.ndarray:
    """Tape girths (m) of the implicit surface at each height: the outermost crossing along
    rays from the torso axis (4 mm samples, then bisection to 0.01 mm), convex hull perimeter
    of the crossings. All heights in one batched field evaluation."""
    from .measure import hull_perimeter

    heights_m = np.asarray(heights_m, float)
    nh = len(heights_m)
    zc = model.torso.params(heights_m)[:, 4]
    ang = np.linspace(0.0, 2 * math.pi, rays, endpoint=False)
    dirs = np.stack([np.cos(ang), np.sin(ang)], axis=1)
    r = np.arange(0.0, 0.45, 0.004)

    def points(rad):  # rad (nh, rays, k) -> (nh * rays * k, 3)
        X = rad * dirs[None, :, None, 0]
        Z = zc[:, None, None] + rad * dirs[None, :, None, 1]
        Y = np.broadcast_to(heights_m[:, None, None], rad.shape)
        return np.stack([X, Y, Z], axis=-1).reshape(-1, 3)

    R = np.broadcast_to(r, (nh, rays, len(r)))
    inside = (model.field(points(R), exclude) < 0).reshape(nh, rays, len(r))
    last = len(r) - 1 - np.argmax(inside[..., ::-1], axis=2)  # last inside sample per ray
    lo = r[last]
    hi = r[np.minimum(last + 1, len(r) - 1)]
    for _ in range(9):  # bisection on the outermost crossing
        mid = 0.5 * (lo + hi)
        ins = (model.field(points(mid[..., None]), exclude) < 0).reshape(nh, rays)
        lo = np.where(ins, mid, lo)
        hi = np.where(ins, hi, mid)
    rr = 0.5 * (lo + hi)
    return np.array([hull_perimeter(np.stack([rr[i] * dirs[:, 0], zc[i] + rr[i] * dirs[:, 1]], axis=1))
                     for i in range(nh)])


def _calibrate(builder: _Builder, exclude: Tuple[str, ...], iterations: int = 8, tol_m: float = 2e-4):
    s = builder.initial_scales()
    targets = {g: builder.m[g] * 0.01 for g in GIRTH_LANDMARKS}
    names = list(GIRTH_LANDMARKS)
    heights = np.array([builder.m[GIRTH_LANDMARKS[g]] * 0.01 for g in names])
    for it in range(iterations):
        model = builder.build(s)
        got = _field_girths(model, heights, exclude)
        err = np.array([got[i] - targets[g] for i, g in enumerate(names)])
        if np.abs(err).max() < tol_m:
            return model, s, it
        for i, g in enumerate(names):
            key = "neck" if g == "neck_girth" else g
            s[key] *= targets[g] / got[i]
    bad = ", ".join(f"{g} off by {100 * e:+.2f} cm" for g, e in zip(names, err) if abs(e) >= tol_m)
    raise InvalidInputError(f"mannequin: these measurements cannot be met together ({bad}) "
                            f"(rule: the calibration must converge within {iterations} iterations)")


def generate(kind: str = "body", *, grid_step_m: float = GRID_STEP_M, name: Optional[str] = None,
             **measurements_cm) -> Body:
    """Generate a mannequin from ISO 8559-1 measurements (keywords, cm).

    kind: "body" (whole body, arms in an A-pose ``ARM_ABDUCTION_DEG`` from vertical) or
    "dress-form" (torso on a stand: neck stub, no head, arms or legs).
    Any of ``measurements.FIELDS`` may be given (e.g. height=180, bust_girth=100); the rest
    default from height (and bust / hip girths). Raises InvalidInputError for unknown names,
    non-positive or implausible values (all at once, each with field, value and rule).

    Returns a Body: vertices (#V, 3) m sorted by part label, faces (#F, 3) int32 outward,
    parts (#V,) int32 into part_names (BODY_PARTS or DRESS_FORM_PARTS), joints_m (name ->
    (3,) m: neck, shoulder/elbow/wrist/hip/knee/ankle _l/_r; left = +x), measurements_cm
    (the full resolved set including landmark heights, plus ``armpit_height``: the generated
    armpit level, below which the arms are clear of the torso).
    """
    if kind not in ("body", "dress-form"):
        raise InvalidInputError(f"kind = {kind!r}: must be 'body' or 'dress-form'")
    if not (isinstance(grid_step_m, (int, float)) and 0.004 <= grid_step_m <= 0.03):
        raise InvalidInputError(f"grid_step_m = {grid_step_m!r}: must be a number within 0.004..0.03 (m)")
    m = resolve(measurements_cm)
    builder = _Builder(m, kind)
    arms = tuple(p for p in BODY_PARTS if p.startswith(("upper_arm", "forearm")))
    model, _, _ = _calibrate(builder, arms)
    lo, hi = model.bounds()
    lo[1] = -0.005
    V, F = meshing.mesh_field(model.field, lo, hi, grid_step_m)
    part_names = BODY_PARTS if kind == "body" else DRESS_FORM_PARTS
    parts = model.labels(V, part_names)
    # Vertices sorted by part (stable) so a library file stores parts as vertex ranges.
    order = np.argsort(parts, kind="stable")
    inv = np.empty_like(order)
    inv[order] = np.arange(len(order))
    V, parts, F = V[order], parts[order], inv[F].astype(np.int32)
    # Centre on the bounding box in x and z; the floor stays at y = 0.
    shift = -0.5 * (V.min(axis=0) + V.max(axis=0))
    shift[1] = 0.0
    V = V + shift
    joints = {k: v + shift for k, v in builder.joints.items()}
    m = dict(m, armpit_height=100.0 * builder.armpit_height_m)
    return make_body(V, F, parts, part_names, joints, m,
                     name or (f"{kind}-{m['height']:.0f}-{m['bust_girth']:.0f}-"
                              f"{m['waist_girth']:.0f}-{m['hip_girth']:.0f}"))


def make_body(V, F, parts, part_names, joints, measurements_cm, name) -> Body:
    """A Body with a BodyReport from fabricdrape._core.check_mesh (units m, generated, Y up)."""
    V = np.ascontiguousarray(V, np.float64)
    F = np.ascontiguousarray(F, np.int32)
    c = _core.check_mesh(V, F)
    warnings = []
    if not c.closed_and_oriented:
        warnings.append("mesh is not closed and consistently oriented")
    if c.signed_volume <= 0:
        warnings.append("signed volume <= 0 (inside-out)")
    report = BodyReport(
        num_vertices=c.num_vertices, num_faces=c.num_faces, watertight=c.watertight,
        manifold=c.non_manifold_edges == 0, oriented=c.closed_and_oriented and c.signed_volume > 0,
        boundary_edges=c.boundary_edges, non_manifold_edges=c.non_manifold_edges,
        inconsistent_edges=c.inconsistent_edges, degenerate_faces=c.degenerate_faces,
        connected_components=c.connected_components, units="m", units_reason="generated",
        up="Y", up_reason="generated", warnings=tuple(warnings))
    for a in (V, F):
        a.setflags(write=False)
    parts = np.ascontiguousarray(parts, np.int32)
    parts.setflags(write=False)
    return Body(vertices=V, faces=F, report=report, name=name, parts=parts,
                part_names=tuple(part_names),
                joints_m={k: np.asarray(v, float) for k, v in joints.items()},
                measurements_cm=dict(measurements_cm))
