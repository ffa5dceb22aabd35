"""Shared command-line plumbing of the example scripts (py/sphere.py, py/tablecloth.py,
py/shawl.py).

The scripts only parse arguments and call the package; this module holds the options every
scene has (fabric, engine, outputs) and turns errors into one-line messages with a non-zero
exit status, so nothing is half-written that looks like a result.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path
from typing import Callable, NamedTuple

from . import fabrics
from .drape import EngineOptions
from .errors import InvalidInputError, SimulationError


def add_common_arguments(p: argparse.ArgumentParser, *, fabric: str, time_s: float) -> None:
    p.add_argument("--fabric", default=fabric,
                   help=f"library fabric or .toml/.json file (default {fabric}; "
                        "see `python -m fabricdrape fabric list`)")
    p.add_argument("--bending-scale", type=float, default=1.0,
                   help="multiply H1, H2, Hs by this (seed Example 2: 5, 1, 0.2; default 1)")
    p.add_argument("--grain", type=float, default=0.0,
                   help="warp direction from the pattern x axis, degrees (default 0)")
    p.add_argument("--time", type=float, default=time_s,
                   help=f"simulated time, s (default {time_s}); with --to-rest the minimum")
    p.add_argument("--to-rest", action="store_true",
                   help="go on until the cloth is at rest (RMS speed < 2 mm/s and every "
                        "node's net force < 2 %% of its load; after --time with settling "
                        "damping, docs/engine.md), at most --rest-limit s")
    p.add_argument("--rest-limit", type=float, default=20.0,
                   help="longest simulated time with --to-rest, s (default 20)")
    p.add_argument("--frames", type=int, default=0,
                   help="write anim.gif with this many frames (default 0: none)")
    p.add_argument("--out", default=None, help="output folder (default out/<scene>-<fabric>/)")
    p.add_argument("--integrator", choices=("cvode", "implicit_euler"), default="cvode",
                   help="CVODE BDF with error control (default) or fixed-step implicit Euler")
    p.add_argument("--euler-step", type=float, default=1e-3,
                   help="implicit Euler step, s (default 0.001)")
    p.add_argument("--rtol", type=float, default=EngineOptions.rtol,
                   help=f"CVODE relative tolerance (default {EngineOptions.rtol})")
    p.add_argument("--friction", type=float, default=None,
                   help="friction coefficient against obstacles (default: the fabric's, "
                        "else 0.3)")
    p.add_argument("--thickness", type=float, default=None,
                   help="cloth thickness, m; half of it is the contact offset (default: the "
                        "fabric's, else 1 mm, i.e. a 0.5 mm offset)")
    p.add_argument("--air-drag", type=float, default=EngineOptions.air_drag_coefficient,
                   help="normal pressure drag coefficient C_d of the cloth in still air "
                        f"(default {EngineOptions.air_drag_coefficient}, a flat plate's; "
                        "0 = a drape in vacuum; docs/engine.md, Damping)")
    p.add_argument("--no-self-collision", action="store_true",
                   help="let the cloth pass through itself (default: self-collision on, "
                        "with continuous collision detection of every step)")
    p.add_argument("--body-vertex-contact", action=argparse.BooleanOptionalAction, default=True,
                   help="keep mesh-body vertices out of the cloth's triangles, so a body cannot "
                        "poke through a coarse cloth between its nodes (default: on; a coarse "
                        "cloth then rests a few mm above a curved mesh body, where its flat "
                        "triangles clear the body's vertices, see docs/engine.md)")
    p.add_argument("--body-edge-contact", action=argparse.BooleanOptionalAction, default=True,
                   help="with --body-vertex-contact: keep the body's edges off the cloth's "
                        "edges, so a body edge cannot cross a cloth edge between nodes and "
                        "vertices (default: on)")
    p.add_argument("--threads", type=int, choices=(0, 1, 2), default=0,
                   help="threads of the cloth's evaluations: 1 or 2; 0 (default) = 2 on a "
                        "machine with two, else 1; the result is the same either way (use 1 "
                        "when running several drapes side by side)")
    p.add_argument("--no-render", action="store_true", help="skip final.png / anim.gif")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


#: ``--mannequin NAME``: "38", "size-38" or "body-38" (a generated body), "dress-form-38".
_MANNEQUIN_NAME = re.compile(r"^(?:(size|body|dress-form)-)?(\d+)$")


class MannequinChoice(NamedTuple):
    """What a ``--mannequin`` value names: a library mannequin or a mesh file."""
    size: int | None     #: EN 13402 size of a library mannequin, else None
    kind: str | None     #: "body" or "dress-form" for a library mannequin, else None
    path: Path | None    #: a mesh file for ``fabricdrape.load_body``, else None


def add_mannequin_argument(p: argparse.ArgumentParser, *, default: str = "38") -> None:
    """``--mannequin NAME|PATH`` for every script that uses a body."""
    from .mannequins import SIZE_CHART
    sizes = ", ".join(str(s) for s in sorted(SIZE_CHART))
    p.add_argument("--mannequin", default=default, metavar="NAME|PATH",
                   help=f"body to drape on: a library mannequin, NAME = SIZE, size-SIZE or "
                        f"body-SIZE (generated body), dress-form-SIZE (SIZE in {sizes}; "
                        f"fabricdrape.mannequins.get), or a mesh file read by "
                        f"fabricdrape.load_body (units and up axis detected)")


def parse_mannequin(value: str) -> MannequinChoice:
    """Resolves a ``--mannequin`` value without loading anything.

    A value of the form ``[size-|body-|dress-form-]N`` names the library (N must be a size of
    ``mannequins.SIZE_CHART``); anything else must be an existing file. Raises
    InvalidInputError naming the value and the rule otherwise.
    """
    from .mannequins import SIZE_CHART
    sizes = ", ".join(str(s) for s in sorted(SIZE_CHART))
    text = str(value).strip()
    m = _MANNEQUIN_NAME.match(text.lower())
    if m:
        size = int(m.group(2))
        kind = "dress-form" if m.group(1) == "dress-form" else "body"
        if size not in SIZE_CHART:
            raise InvalidInputError(f"--mannequin = {value!r}: size {size} is not in the "
                                    f"library (rule: one of {sizes})")
        return MannequinChoice(size, kind, None)
    path = Path(text).expanduser()
    if text and path.is_file():
        return MannequinChoice(None, None, path)
    raise InvalidInputError(
        f"--mannequin = {value!r}: neither a library mannequin nor an existing file (rule: "
        f"SIZE, size-SIZE, body-SIZE or dress-form-SIZE with SIZE in {sizes}, or the path of "
        f"a mesh file)")


def mannequin_from(value: str):
    """The ``fabricdrape.body.Body`` a ``--mannequin`` value names (parse_mannequin)."""
    choice = parse_mannequin(value)
    if choice.path is not None:
        from .body_io import load_body
        return load_body(choice.path)
    from .mannequins import get
    return get(choice.size, choice.kind)


def fabric_from(args: argparse.Namespace):
    f = fabrics.get(args.fabric)
    if args.bending_scale != 1.0:
        f = f.with_bending_scale(args.bending_scale)
    return f


def engine_from(args: argparse.Namespace) -> EngineOptions:
    return EngineOptions(integrator=args.integrator, euler_step_s=args.euler_step,
                         rtol=args.rtol, friction=args.friction, thickness_m=args.thickness,
                         air_drag_coefficient=args.air_drag,
                         self_collision=not args.no_self_collision,
                         body_vertex_contact=args.body_vertex_contact,
                         body_edge_contact=args.body_edge_contact, threads=args.threads)


def out_dir(args: argparse.Namespace, scene: str) -> Path:
    if args.out:
        return Path(args.out)
    label = Path(args.fabric).stem if args.fabric.endswith((".toml", ".json")) else args.fabric
    if args.bending_scale != 1.0:
        label += f"-bending{args.bending_scale:g}"
    return Path("out") / f"{scene}-{label}"


def main_guard(body: Callable[[], dict]) -> int:
    """Runs ``body`` (which returns the metrics); prints a summary, or one error line."""
    try:
        metrics = body()
    except (InvalidInputError, SimulationError) as e:
        first = str(e).splitlines()
        print(f"error: {first[0]}" + (f" (+{len(first) - 1} more lines)" if len(first) > 1 else ""),
              file=sys.stderr)
        for line in first[1:6]:
            print(f"  {line.strip()}", file=sys.stderr)
        return 2 if isinstance(e, InvalidInputError) else 1
    keys = ("sim_time_s", "wall_time_s", "steps", "nodes", "max_penetration_m", "max_strain",
            "at_rest", "folds", "drape_area_ratio")
    print(json.dumps({k: metrics[k] for k in keys if k in metrics}))
    return 0
