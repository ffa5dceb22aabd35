"""Running a drape scene and writing its results.

``DrapeScene`` describes a scene (fabric, cloth mesh and start, obstacles, engine options);
``run`` integrates it (to a time limit, or to rest) and writes into an output folder:

- ``final.obj``, ``final.ply``: the cloth at the end (metres, +Y up);
- ``final.png``: a lit, smooth-shaded headless render (fabricdrape.render);
- ``anim.gif`` with ``frames > 0``: the fall;
- ``config.json``: the resolved configuration (every default made explicit);
- ``metrics.json``: timings, integrator counters and measures of the drape.

A run that fails (the integrator gives up, a NaN) writes ``last_good.obj`` / ``.ply`` and a
``metrics.json`` whose ``status`` is ``"failed"`` with the error, no ``final.*``, and raises
``SimulationError``.
"""

from __future__ import annotations

import json
import math
import resource
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from . import _core
from .errors import InvalidInputError, SimulationError
from .fabric import Fabric
from .metrics import drape_area_ratio, folds
from .obstacles import Obstacle
from .progress import SimTimeBar


@dataclass
class EngineOptions:
    """Integrator and model options (SI). Defaults are documented in docs/engine.md."""
    integrator: str = "cvode"          #: "cvode" or "implicit_euler"
    rtol: float = 1e-3                 #: CVODE relative tolerance
    atol_position_m: float = 1e-4      #: CVODE absolute tolerance on positions, m
    atol_velocity_m_s: float = 0.1     #: CVODE absolute tolerance on velocities, m/s (docs/engine.md)
    error_norm: str = "rms"            #: CVODE's error/Newton norm: "rms", "per_node" or "blended" (docs/engine.md)
    max_step_s: float = 0.02           #: CVODE largest step, s
    max_order: int = 1                 #: CVODE's largest BDF order, 1..5 (1: measured fastest for drapes, docs/engine.md "Friction's Newton matrix")
    # The C++ core's default (sim/cloth_model.hpp: 3 cm/s), read from it so that there is one source.
    friction_secant_speed_m_s: float = _core.ClothModelOptions().friction_secant_speed_m_s  #: Newton matrix: friction's secant for contacts slower than this, m/s (0: exact dF/dv; docs/engine.md)
    restart_newton: bool = True        #: CVODE: an inadmissible BDF predictor or a refused converged state restarts Newton halfway along the path's safe part instead of failing the attempt (docs/engine.md, Integration)
    compiled_vector_ops: bool = True   #: CVODE's vector operations compiled by fabricdrape (False: Debian's unoptimised SUNDIALS ones; bit for bit the same run)
    check_body_start: bool = True     #: refuse a start with a mesh body through the cloth's triangles (off for a continued drape)
    threads: int = 0                   #: threads of the cloth's evaluations, 1 or 2; 0 = 2 if the machine has two (same trajectory either way)
    energy_growth_limit: float = 1e-2  #: CVODE: refuse a step adding more than this fraction of the energy scale (obstacles at rest; docs/engine.md, "Energy guard")
    euler_step_s: float = 1e-3         #: implicit Euler fixed step, s
    friction: float | None = None      #: Coulomb coefficient (default: fabric's, else 0.3)
    thickness_m: float | None = None   #: cloth thickness, m (default: the fabric's); half is the contact offset (else 0.5 mm)
    alpha_1_s: float = 0.5             #: mass-proportional damping (weak, every direction), 1/s
    membrane_beta_s: float = 1e-4      #: membrane strain-rate damping, s
    # The air drag's defaults are the C++ core's (energy/air_drag.hpp: 1.204 kg/m^3 and a flat
    # plate's 1.17), read from it so that there is one source.
    air_density_kg_m3: float = _core.AirDragParameters().air_density_kg_m3  #: still air's density, kg/m^3 (0: no air drag; docs/engine.md)
    air_drag_coefficient: float = _core.AirDragParameters().drag_coefficient  #: normal pressure drag coefficient C_d of the cloth (0: no air drag)
    self_collision: bool = True        #: cloth-cloth barrier + continuous collision detection
    body_vertex_contact: bool = True   #: mesh-body vertices vs cloth triangles (docs/engine.md)
    body_edge_contact: bool = True     #: with body_vertex_contact: body edges vs cloth edges
    rest_speed_m_s: float = 2e-3       #: at rest: RMS node speed below this, m/s
    rest_force: float = 2e-2           #: at rest: max |F_i| / (m_i g + |contact_i|) below this
    # The settling phase of to-rest runs (docs/engine.md, "At rest"):
    settle_alpha_1_s: float = 5.0             #: mass-proportional damping, 1/s
    settle_rtol: float = 1e-6                 #: CVODE relative tolerance
    settle_atol_position_m: float = 1e-7      #: CVODE absolute tolerance on positions, m
    settle_atol_velocity_m_s: float = 1e-3    #: CVODE absolute tolerance on velocities, m/s
    settle_error_norm: str = "per_node"       #: error test per node (no single node may jump)
    settle_max_order: int = _core.CvodeOptions().max_order  #: CVODE's largest BDF order while settling (CVODE's default, 5)
    settle_friction_secant_speed_m_s: float = 0.0  #: friction_secant_speed_m_s while settling (0: the exact dF/dv)


@dataclass
class DrapeScene:
    name: str
    fabric: Fabric
    mesh: "_core.ClothMesh"
    x0_m: np.ndarray                   #: #V x 3 start positions, m
    obstacles: list[Obstacle]
    axis_xz: tuple[float, float] = (0.0, 0.0)  #: vertical axis for the fold count
    extra_config: dict = field(default_factory=dict)


@dataclass
class DrapeResult:
    V: np.ndarray
    F: np.ndarray
    metrics: dict
    out_dir: Path | None
    final: "Run | None" = None   #: the run at its end (model, drape, state), for post-processing


def _model(scene: DrapeScene, opt: EngineOptions) -> "_core.ClothModel":
    o = _core.ClothModelOptions()
    d = _core.DampingParameters()
    d.alpha_1_s = opt.alpha_1_s
    d.membrane_beta_s = opt.membrane_beta_s
    a = _core.AirDragParameters()
    a.air_density_kg_m3 = float(opt.air_density_kg_m3)
    a.drag_coefficient = float(opt.air_drag_coefficient)
    d.air_drag = a
    o.damping = d
    o.self_collision = bool(opt.self_collision)
    o.body_vertex_contact = bool(opt.body_vertex_contact)
    o.body_edge_contact = bool(opt.body_edge_contact)
    if not (np.isfinite(opt.friction_secant_speed_m_s) and opt.friction_secant_speed_m_s >= 0):
        raise InvalidInputError(f"friction_secant_speed_m_s = {opt.friction_secant_speed_m_s!r}: "
                                "must be finite and >= 0 m/s (0 = the exact dF/dv)")
    o.friction_secant_speed_m_s = float(opt.friction_secant_speed_m_s)
    fabric = scene.fabric
    if opt.friction is not None or opt.thickness_m is not None:
        fabric = fabric.replace(**({"friction": opt.friction} if opt.friction is not None else {}),
                                **({"thickness_m": opt.thickness_m}
                                   if opt.thickness_m is not None else {}))
    return _core.ClothModel(scene.mesh, [fabric.native], o)


def _drape_options(opt: EngineOptions) -> "_core.DrapeOptions":
    d = _core.DrapeOptions()
    if opt.integrator == "cvode":
        d.integrator = _core.IntegratorKind.cvode
    elif opt.integrator == "implicit_euler":
        d.integrator = _core.IntegratorKind.implicit_euler
    else:
        raise InvalidInputError(f"integrator = {opt.integrator!r}: must be 'cvode' or 'implicit_euler'")
    c = d.cvode
    c.rtol, c.atol_position_m, c.atol_velocity_m_s = opt.rtol, opt.atol_position_m, opt.atol_velocity_m_s
    c.max_step_s = opt.max_step_s
    for field_name in ("max_order", "settle_max_order"):
        order = getattr(opt, field_name)
        if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 1 <= order <= 5:
            raise InvalidInputError(f"{field_name} = {order!r}: must be an integer in 1..5 (BDF)")
    c.max_order = int(opt.max_order)
    c.compiled_vector_ops = bool(opt.compiled_vector_ops)
    c.restart_inadmissible_predictors = c.restart_refused_iterates = bool(opt.restart_newton)
    norms = {"rms": _core.ErrorNorm.rms, "per_node": _core.ErrorNorm.per_node,
             "blended": _core.ErrorNorm.blended}
    for field_name in ("error_norm", "settle_error_norm"):
        if getattr(opt, field_name) not in norms:
            raise InvalidInputError(f"{field_name} = {getattr(opt, field_name)!r}: must be one of "
                                    f"{', '.join(repr(k) for k in norms)}")
    c.error_norm = norms[opt.error_norm]
    d.cvode = c
    if not (np.isfinite(opt.energy_growth_limit) and opt.energy_growth_limit >= 0):
        raise InvalidInputError(f"energy_growth_limit = {opt.energy_growth_limit!r}: must be "
                                "finite and >= 0 (0 = off)")
    d.energy_growth_limit = float(opt.energy_growth_limit)
    d.check_body_start = bool(opt.check_body_start)
    if opt.threads not in (0, 1, 2):
        raise InvalidInputError(f"threads = {opt.threads!r}: must be 0 (automatic), 1 or 2")
    d.threads = int(opt.threads)
    e = d.implicit_euler
    e.step_s = opt.euler_step_s
    d.implicit_euler = e
    return d


def free_tick(reached_s: float, chunk_s: float, end_s: float) -> float:
    """The next free progress tick (s) after the time reached (s): the first multiple of
    ``chunk_s`` (s, > 0) past it, at most ``end_s`` (s), for ``Run.advance_to(tick, end_s)``."""
    return min((math.floor(reached_s / chunk_s + 1e-9) + 1) * chunk_s, end_s)


def _moves(o) -> bool:
    """A moving obstacle: a constant velocity, or a posable body with a motion."""
    return bool(o.moving) if hasattr(o, "moving") else any(o.velocity_m_s)


def write_mesh_pair(out: Path, stem: str, V: np.ndarray, F: np.ndarray) -> None:
    _core.write_mesh(str(out / f"{stem}.obj"), V, F)
    _core.write_mesh(str(out / f"{stem}.ply"), V, F)


class Run:
    """A drape in progress: build with a scene, then ``advance_to`` / ``to_rest``."""

    def __init__(self, scene: DrapeScene, options: EngineOptions | None = None):
        self.scene = scene
        self.options = options or EngineOptions()
        self.model = _model(scene, self.options)
        x0 = np.asarray(scene.x0_m, float)
        if x0.shape != (self.model.num_nodes, 3) or not np.all(np.isfinite(x0)):
            raise InvalidInputError(f"scene {scene.name}: x0_m must be finite, shape "
                                    f"({self.model.num_nodes}, 3), got {x0.shape}")
        self.sim = _core.Scene(self.model, x0.reshape(-1))
        self.handles = {}  # id(obstacle) -> _core.ArticulatedBody, for obstacles that add themselves
        for ob in scene.obstacles:
            if hasattr(ob, "add_to_scene"):  # an articulated body (mannequins.posable)
                self.handles[id(ob)] = ob.add_to_scene(self.sim)
            elif any(ob.velocity_m_s):
                self.sim.add_moving_obstacle(ob.shape, ob.pose, np.asarray(ob.velocity_m_s))
            else:
                self.sim.add_fixed_obstacle(ob.shape, ob.pose)
        self.drape = _core.Drape(self.sim, _drape_options(self.options))
        self.F = np.asarray(scene.mesh.triangles)
        self.wall_s = 0.0
        self.t0_s = 0.0  # simulated time at which this run's drape starts
        self.before = {"steps": 0, "rhs_evals": 0, "jacobian_evals": 0, "factorizations": 0,
                       "forced_jacobian_updates": 0, "nonlinear_convergence_failures": 0,
                       "error_test_failures": 0, "inadmissible_trial_states": 0,
                       "ccd_refusals": 0, "energy_refusals": 0,
                       "newton_restarts": 0, "newton_backtracks": 0,
                       "inadmissible_predictors": 0, "newton_divergences": 0,
                       "self_contact_rebuilds": 0, "self_contact_swaps": 0,
                       "self_contact_near_refreshes": 0,
                       "time_in_forces_s": 0.0, "time_in_jacobians_s": 0.0,
                       "time_in_factorization_s": 0.0, "time_in_solves_s": 0.0}

    def settling(self) -> "Run":
        """The settling phase of a to-rest run: a new Run from the positions reached, at rest
        (zero velocities: kinetic damping), with the settle_* damping and tolerances. Its
        time, wall time and counters continue this run's. Obstacles must be fixed."""
        if any(_moves(o) for o in self.scene.obstacles):
            raise InvalidInputError("settling: to-rest with moving obstacles is not supported")
        o = self.options
        opts = EngineOptions(**{**asdict(o), "alpha_1_s": o.settle_alpha_1_s, "rtol": o.settle_rtol,
                                "atol_position_m": o.settle_atol_position_m,
                                "atol_velocity_m_s": o.settle_atol_velocity_m_s,
                                "error_norm": o.settle_error_norm,
                                "max_order": o.settle_max_order,
                                "friction_secant_speed_m_s": o.settle_friction_secant_speed_m_s,
                                # a continuation of a state the engine produced, not a
                                # start (without body_edge_contact it may hold crossings)
                                "check_body_start": False})
        scene = DrapeScene(**{**self.scene.__dict__, "x0_m": self.V.copy()})
        nxt = Run(scene, opts)
        mine = self.metrics()
        nxt.before = {k: mine[k] for k in self.before}
        nxt.wall_s, nxt.t0_s = self.wall_s, self.time_s
        return nxt

    def body_cloth_crossings(self, V: np.ndarray) -> int:
        """Intersecting (body triangle, cloth triangle) pairs of the cloth at V (#V x 3, m)
        with every fixed mesh body (exact, CGAL; collision/body_cloth_intersection): 0 when
        the body-edge pairs are on (EngineOptions.body_edge_contact) and every step passed
        the CCD; the count shows what a run without them let through."""
        n = 0
        for o in self.scene.obstacles:
            if (id(o) in self.handles or _moves(o) or not isinstance(o.shape, _core.MeshShape)
                    or o.mesh is None):
                continue
            Vb, Fb = o.mesh
            n += len(_core.body_cloth_intersections(np.asarray(Vb, float), np.asarray(Fb, np.int32),
                                                    V, self.F))
        return n

    def obstacle_meshes(self) -> list:
        """The obstacles' drawn meshes (V, F) now: posable bodies at their current pose, read
        from the C++ state (Drape.obstacles()); the others as built."""
        posed = self.drape.obstacles()
        out = []
        for o in self.scene.obstacles:
            if id(o) in self.handles:
                out += o.posed_meshes(posed, self.handles[id(o)])
            elif o.mesh is not None:
                out.append(o.mesh)
        return out

    @property
    def time_s(self) -> float:
        """Simulated time reached, s."""
        return self.t0_s + self.drape.time_s

    @property
    def V(self) -> np.ndarray:
        return np.asarray(self.drape.x).reshape(-1, 3)

    def advance_to(self, t_s: float, stop_s: float | None = None) -> None:
        """Integrates to simulated time ``t_s`` (s). With ``stop_s`` (s, > ``t_s``) the
        integrator is not made to stop at ``t_s``: it ends at the first accepted step at or
        after ``t_s``, no step shortened, but never past ``stop_s``, where it stops exactly
        (``Drape.advance_past``; a progress tick then costs no steps)."""
        t0 = time.perf_counter()
        try:
            if stop_s is None or stop_s <= t_s:
                self.drape.advance_to(t_s - self.t0_s)
            else:
                self.drape.advance_past(t_s - self.t0_s, stop_s - self.t0_s)
        finally:
            self.wall_s += time.perf_counter() - t0

    def at_rest(self) -> bool:
        tol = _core.RestTolerances()
        tol.rms_speed_m_s = self.options.rest_speed_m_s
        tol.max_relative_force = self.options.rest_force
        return self.drape.at_rest(tol)

    def metrics(self) -> dict:
        V, x = self.V, np.asarray(self.drape.x)
        st = self.drape.stats()
        upkeep = self.drape.self_contact_upkeep()
        obst = self.drape.obstacles()
        strains = self.model.strains(x)
        flat = float(np.sum(self.scene.mesh.rest_area_m2))
        counters = {
            "steps": st.steps,
            "rhs_evals": st.rhs_evals,
            "jacobian_evals": st.jacobian_evals,
            "factorizations": st.factorizations,
            "forced_jacobian_updates": st.forced_jacobian_updates,
            "nonlinear_convergence_failures": st.nonlinear_convergence_failures,
            "error_test_failures": st.error_test_failures,
            "inadmissible_trial_states": self.drape.inadmissible_states,
            "ccd_refusals": self.drape.ccd_refusals,
            "energy_refusals": self.drape.energy_refusals,
            "newton_restarts": st.newton_restarts,
            "newton_backtracks": st.newton_backtracks,
            "inadmissible_predictors": st.inadmissible_predictors,
            "newton_divergences": st.newton_divergences,
            # self-contact Verlet list: broad phases, spare lists swapped back, near refreshes
            "self_contact_rebuilds": upkeep.rebuilds,
            "self_contact_swaps": upkeep.swaps,
            "self_contact_near_refreshes": upkeep.near_refreshes,
            "time_in_forces_s": st.forces_time_s,
            "time_in_jacobians_s": st.jacobians_time_s,
            "time_in_factorization_s": st.factorization_time_s,
            "time_in_solves_s": st.solve_time_s,
        }
        return {
            "status": "ok",
            "sim_time_s": self.time_s,
            "wall_time_s": self.wall_s,
            **{k: v + self.before[k] for k, v in counters.items()},
            "settling_from_s": self.t0_s if self.t0_s > 0 else None,
            "nodes": int(self.model.num_nodes),
            "triangles": int(len(self.F)),
            "max_penetration_m": float(self.model.max_penetration_m(x, obst)) if obst else 0.0,
            # intersecting triangle pairs of the cloth (exact, CGAL): 0 with self_collision
            "self_intersections": int(_core.count_self_intersections(V, self.F)),
            # intersecting (body triangle, cloth triangle) pairs with fixed mesh bodies (exact)
            "body_cloth_crossings": self.body_cloth_crossings(V),
            "max_strain": float(strains.max_strain),
            "mean_strain": float(strains.mean_strain),
            "kinetic_energy_J": self.drape.kinetic_energy_J(),
            "rms_speed_m_s": self.drape.rms_speed_m_s(),
            "max_relative_force": self.drape.max_relative_force(),
            "at_rest": bool(self.at_rest()),
            "folds": int(folds(V, self.F, self.scene.axis_xz)),
            "drape_area_ratio": float(drape_area_ratio(V, self.F, flat)),
            "peak_memory_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        }


def run(scene: DrapeScene, *, time_s: float, to_rest: bool = False, rest_limit_s: float = 20.0,
        frames: int = 0, out_dir: str | Path | None = None,
        options: EngineOptions | None = None, progress: bool = True,
        render: bool = True,
        finish: Callable[["Run", Path | None], dict] | None = None) -> DrapeResult:
    """Drapes ``scene`` for ``time_s`` (or, with ``to_rest``, until at rest after at least
    ``time_s``, at most ``rest_limit_s``) and writes the outputs into ``out_dir``.

    ``finish(run, out_dir)``, if given, is called on the final state after the meshes are
    written (a scene's own outputs, e.g. shawl.py's pressure.ply); the dict it returns is
    merged into the metrics (and so into metrics.json)."""
    for name, value in (("time_s", time_s), ("rest_limit_s", rest_limit_s)):
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
            raise InvalidInputError(f"{name} = {value!r}: must be a finite number > 0 (s)")
    if not (isinstance(frames, int) and frames >= 0):
        raise InvalidInputError(f"frames = {frames!r}: must be an integer >= 0")
    if to_rest and any(_moves(o) for o in scene.obstacles):
        raise InvalidInputError(f"scene {scene.name}: to_rest needs fixed obstacles (a moving "
                                "obstacle keeps the cloth moving; its settling phase restarts "
                                "from rest)")
    options = options or EngineOptions()
    r = Run(scene, options)
    out = Path(out_dir) if out_dir is not None else None
    if out:
        out.mkdir(parents=True, exist_ok=True)
        for stale in ("final.obj", "final.ply", "final.png", "anim.gif", "last_good.obj",
                      "last_good.ply", "metrics.json", "pressure.ply"):
            (out / stale).unlink(missing_ok=True)
        config = {"scene": scene.name, "fabric": scene.fabric.summary(),
                  "cloth": {"nodes": int(r.model.num_nodes), "triangles": int(len(r.F))},
                  "obstacles": [o.config() for o in scene.obstacles],
                  "time_s": time_s, "to_rest": to_rest, "rest_limit_s": rest_limit_s,
                  "frames": frames, "engine": asdict(options),
                  "contact": {"dhat_m": r.model.contact_parameters.dhat_m,
                              "thickness_m": r.model.contact_parameters.thickness_m,
                              "kappa_1_s2": r.model.contact_parameters.kappa_1_s2,
                              "friction_mu": r.model.friction_parameters.mu,
                              "friction_eps_v_m_s": r.model.friction_parameters.eps_v_m_s}}
        config |= scene.extra_config
        (out / "config.json").write_text(json.dumps(config, indent=2, default=float))
    limit = rest_limit_s if to_rest else time_s
    chunk = min(0.02, time_s / max(frames, 1)) if frames else 0.02
    frame_times = [time_s * (k + 1) / frames for k in range(frames)] if frames else []
    frame_V = [r.V.copy()] if frames else []
    bar = SimTimeBar(limit, scene.name) if progress else None
    # A progress tick stops the integrator exactly (CVODE shortens the step that would cross
    # it) only where that matters: with frames (each frame is the state at its time) and
    # with a moving obstacle (the patch riding a moving arm, tests/python/test_posable.py,
    # fell off with free ticks: the prescribed motion's breakpoints probably need exact
    # stops), and in a to-rest run's settling phase (the default shawl, test_shawl.py, with
    # free ticks there too, 2026-12-22: not at rest at its 20 s limit, 34,970 steps, RMS
    # speed 0.87 mm/s; with exact ticks at rest at 3.5 s on 2026-12-18; an exact tick also
    # bounds the step by 0.02 s).
    # Otherwise, up to time_s, a tick is free (Run.advance_to with stop_s: no step is
    # shortened, the phase still ends exactly at time_s). On Example 1 (50 x 50, 2 s, six
    # sphere radii from 0.1248 to 0.1252 m, 2026-12-22) free 0.02 s ticks took 9,535 steps,
    # 18,466 force evaluations and 7,230 factorisations in all against 9,960, 19,774 and
    # 7,993 with exact stops (every run fewer factorisations: 1,158-1,269 against
    # 1,297-1,388); with exact stops 31 of the 100 ticks were reached through a sliver of a
    # step (down to 1e-5 s), after which CVODE regrows the step at most 10-fold per step.
    free_ticks = frames == 0 and not any(_moves(o) for o in scene.obstacles)
    t = 0.0
    try:
        while True:
            if free_ticks and r.time_s < time_s:
                r.advance_to(free_tick(r.time_s, chunk, time_s), time_s)
                t = r.time_s
            else:
                t = min(t + chunk, limit)
                r.advance_to(t)
            while frame_times and frame_times[0] <= t + 1e-12:
                frame_times.pop(0)
                frame_V.append(r.V.copy())
            if bar:
                bar.update(t)
            if t >= limit - 1e-12:
                break
            if to_rest and t >= time_s:
                if r.at_rest():
                    break
                if r.t0_s == 0.0:  # not at rest after the dynamic phase: settle
                    r = r.settling()
    except SimulationError as e:
        if bar:
            bar.close()
        if out:
            write_mesh_pair(out, "last_good", r.V, r.F)
            m = {"status": "failed", "error": str(e), "sim_time_s": r.time_s,
                 "wall_time_s": r.wall_s}
            (out / "metrics.json").write_text(json.dumps(m, indent=2))
        raise SimulationError(f"{scene.name}: the drape failed at t = {r.time_s:.4g} s "
                              f"(last good state kept{' in ' + str(out) if out else ''}): {e}") from None
    if bar:
        bar.close()
    metrics = r.metrics()
    if out:
        write_mesh_pair(out, "final", r.V, r.F)
    if finish is not None:
        metrics |= finish(r, out)
    if out:
        if render:
            from .render import render_animation, render_scene
            meshes = r.obstacle_meshes()
            render_scene(out / "final.png", cloth=(r.V, r.F), obstacles=meshes,
                         title=f"{scene.name}: {scene.fabric.name}, t = {r.time_s:.2f} s")
            if frames:
                render_animation(out / "anim.gif", frame_V, r.F, obstacles=meshes)
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2))
    return DrapeResult(r.V, r.F, metrics, out, r)
