#!/usr/bin/env python3
"""Reference: Blender's cloth on the seed's Example 1 scene, timed on this machine.

Issue 4's speed target (1b in at most 15 s) was set against "Blender 3.4's cloth with
self-collision, about 58 s for a comparable scene". This script makes that comparison
reproducible on the machine at hand. It has two halves:

1. Inside Blender (3.4; Debian 12's `blender` package, not installed by setup.sh):

       blender -b -noaudio --python bench/blender_sphere.py -- --out /tmp/blender_sphere

   builds the scene (a 1 x 1 m grid of 50 x 50 vertices 2 cm above a UV sphere of radius
   0.125 m, 64 x 32 segments, with a collision modifier; Blender's cloth with quality 5
   steps per frame, self-collision on unless --no-self-collision, collision distances
   2 mm, vertex mass 5e-5 kg, i.e. 125 g/m^2 as Table I's cotton, air damping 0), plays
   48 frames at 24 fps (2 s simulated), prints the wall time of the frames and writes each
   frame's cloth as OBJ (Y up, as fabricdrape's) into --out.

2. Outside Blender, with fabricdrape:

       python bench/blender_sphere.py --check /tmp/blender_sphere

   counts the exact self-intersections (CGAL, as metrics.json's `self_intersections`) of
   every frame, and the nodes inside the sphere. `python bench/blender_sphere.py` alone
   runs both halves (Blender in a temporary directory), or says it skipped when there is no
   `blender` on PATH (so `./setup.sh bench` passes without it).

Neither Blender default drapes here: with its default vertex mass (0.3 kg, 750 kg for this
cloth), with or without air damping, the cloth ended 2.5-3.4 m below the sphere after 2 s;
with 125 g/m^2 and its default air damping (1) it had hardly fallen. So the script sets the
mass of a fabric like fabricdrape's and no air damping (fabricdrape's air drag is a
physical pressure drag, not Blender's per-vertex damping). The
models differ (Blender: mass-spring with fixed sub-steps; fabricdrape: the measured
continuum shell with error control), so the comparison is of wall time for a like drape,
not of the same physics.
"""

import argparse
import sys
import time
from pathlib import Path

RADIUS_M = 0.125
FRAMES = 48


def blender_main(argv: list[str]) -> int:
    import bpy  # only inside Blender

    p = argparse.ArgumentParser(prog="blender_sphere.py (in Blender)")
    p.add_argument("--out", type=Path, required=True, help="directory for the frames' OBJ files")
    p.add_argument("--no-self-collision", action="store_true")
    p.add_argument("--quality", type=int, default=5, help="Blender's cloth steps per frame")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = 24
    scene.frame_start, scene.frame_end = 1, FRAMES
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=RADIUS_M)
    bpy.ops.object.modifier_add(type="COLLISION")
    bpy.context.active_object.collision.thickness_outer = 0.002
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=49, y_subdivisions=49, size=1.0,
                                    location=(0, 0, RADIUS_M + 0.02))
    cloth = bpy.context.active_object
    n = len(cloth.data.vertices)
    if n != 2500:
        raise SystemExit(f"the grid has {n} vertices, expected 2500 (50 x 50)")
    bpy.ops.object.modifier_add(type="CLOTH")
    mod = cloth.modifiers["Cloth"]
    mod.settings.quality = args.quality
    mod.settings.mass = 0.125 / n  # kg per vertex: 125 g/m^2 over 1 m^2
    mod.settings.air_damping = 0.0
    mod.collision_settings.use_collision = True
    mod.collision_settings.distance_min = 0.002
    mod.collision_settings.use_self_collision = not args.no_self_collision
    mod.collision_settings.self_distance_min = 0.002
    mod.point_cache.frame_start, mod.point_cache.frame_end = 1, FRAMES
    frames = []
    t0 = time.perf_counter()
    for f in range(1, FRAMES + 1):
        scene.frame_set(f)
        ev = cloth.evaluated_get(bpy.context.evaluated_depsgraph_get())
        frames.append([tuple(ev.matrix_world @ v.co) for v in ev.data.vertices])
    wall_s = time.perf_counter() - t0
    quads = [tuple(p.vertices) for p in cloth.data.polygons]
    for f, verts in enumerate(frames, start=1):
        with open(args.out / f"frame_{f:03d}.obj", "w") as fh:
            for x, y, z in verts:  # Blender is Z up; fabricdrape's outputs are Y up
                fh.write(f"v {x!r} {z!r} {-y!r}\n")
            for a, b, c, d in quads:  # OBJ indices from 1; each quad as two triangles
                fh.write(f"f {a + 1} {b + 1} {c + 1}\nf {a + 1} {c + 1} {d + 1}\n")
    print(f"blender {bpy.app.version_string}: {FRAMES} frames (2 s), quality {args.quality}, "
          f"self-collision {'off' if args.no_self_collision else 'on'}: {wall_s:.2f} s wall "
          f"(the frames' OBJ files in {args.out})")
    return 0


def check_frames(out: Path) -> int:
    """Prints each frame's exact self-intersections (CGAL) and nodes inside the sphere."""
    import numpy as np

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "py"))
    from fabricdrape import _core

    files = sorted(out.glob("frame_*.obj"))
    if not files:
        raise SystemExit(f"{out}: no frame_*.obj files (run the Blender half first)")
    worst = 0
    for path in files:
        lines = path.read_text().splitlines()
        V = np.array([[float(t) for t in s.split()[1:4]] for s in lines if s.startswith("v ")])
        F = np.array([[int(t) - 1 for t in s.split()[1:4]] for s in lines if s.startswith("f ")])
        crossings = _core.count_self_intersections(V, F)
        inside = int(np.sum(np.linalg.norm(V, axis=1) < RADIUS_M))
        worst = max(worst, crossings)
        print(f"{path.name}: self_intersections {crossings}, nodes inside the sphere {inside}, "
              f"lowest node {V[:, 1].min():.3f} m")
    print(f"{len(files)} frames, most self-intersections in one frame: {worst}")
    return 0


def outside_main(argv: list[str]) -> int:
    import shutil
    import subprocess
    import tempfile

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--check", type=Path, help="only check the frames in this directory")
    p.add_argument("--blender", default="blender", help="the Blender executable")
    p.add_argument("--no-self-collision", action="store_true")
    args = p.parse_args(argv)
    if args.check:
        return check_frames(args.check)
    exe = shutil.which(args.blender)
    if exe is None:  # ./setup.sh bench runs every benchmark; Blender is optional
        print(f"skipped: no {args.blender!r} on PATH (Debian: apt install blender)")
        return 0
    with tempfile.TemporaryDirectory() as out:
        cmd = [exe, "-b", "-noaudio", "--python", str(Path(__file__).resolve()), "--",
               "--out", out] + (["--no-self-collision"] if args.no_self_collision else [])
        run = subprocess.run(cmd, capture_output=True, text=True)
        lines = [s for s in run.stdout.splitlines() if s.startswith("blender ")]
        if run.returncode != 0 or not lines:
            raise SystemExit(f"{' '.join(cmd)} failed ({run.returncode}):\n{run.stdout[-2000:]}"
                             f"{run.stderr[-2000:]}")
        print(lines[-1])
        return check_frames(Path(out))


def in_blender() -> bool:
    try:
        import bpy  # noqa: F401
    except ImportError:
        return False
    return True


if __name__ == "__main__":
    if in_blender():
        sys.exit(blender_main(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []))
    sys.exit(outside_main(sys.argv[1:]))
