"""The committed mannequin library: EN 13402 sizes 34-46, body and dress form.

Files live in the package (``fabricdrape/data/mannequins/``), so a fresh clone or an
installed wheel finds them: ``<kind>-<size>.obj`` (positions in m with 5 decimals, Y up,
feet at y = 0, facing +Z, one object, vertices sorted by part) and ``<kind>-<size>.json``
beside it: the measurements the mesh was generated from, the part names and how many
vertices each part has (in file order), the joint centres and the mesh counts. They are
rebuilt, deterministically, by ``python -m fabricdrape.mannequins build``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Iterable, Optional

import numpy as np

from ..body import Body
from ..errors import InvalidInputError
from .generator import generate, make_body
from .measurements import SIZE_CHART, size_measurements

#: Folder of the committed files.
LIBRARY_DIR = Path(__file__).resolve().parent.parent / "data" / "mannequins"
KINDS = ("body", "dress-form")


def _stem(size: int, kind: str) -> str:
    return f"{kind}-{size}"


def _check(size, kind):
    problems = []
    if isinstance(size, bool) or size not in SIZE_CHART:
        problems.append(f"size = {size!r}: must be one of {sorted(SIZE_CHART)}")
    if kind not in KINDS:
        problems.append(f"kind = {kind!r}: must be one of {', '.join(KINDS)}")
    if problems:
        raise InvalidInputError("mannequins.get: " + "; ".join(problems))


def read_obj(path: Path):
    """Vertices (#V, 3) float64 and triangles (#F, 3) int32 (0-based) of a simple OBJ
    ("v x y z" and "f a b c" lines, 1-based indices without slashes)."""
    v, f = [], []
    for line in Path(path).read_text().splitlines():
        if line.startswith("v "):
            v.append(line[2:])
        elif line.startswith("f "):
            f.append(line[2:])
    V = np.array(" ".join(v).split(), float).reshape(-1, 3)
    F = np.array(" ".join(f).split(), np.int64).reshape(-1, 3) - 1
    return V, F.astype(np.int32)


def write_obj(path: Path, V: np.ndarray, F: np.ndarray, header: str) -> None:
    """Write V (m, 5 decimals) and F (1-based) as OBJ with '#' header lines."""
    lines = [f"# {h}" for h in header.splitlines()]
    lines += [f"v {x:.5f} {y:.5f} {z:.5f}" for x, y, z in V]
    lines += [f"f {a} {b} {c}" for a, b, c in (np.asarray(F) + 1)]
    Path(path).write_text("\n".join(lines) + "\n")


def get(size: int = 38, kind: str = "body", *, directory: Optional[Path] = None) -> Body:
    """The committed mannequin of EN 13402 ``size`` (34, 36, ..., 46; see
    measurements.SIZE_CHART) and ``kind`` ("body" or "dress-form"), as a Body with parts,
    joints and the measurements it was generated from. Raises InvalidInputError for an
    unknown size or kind, or a missing/inconsistent file."""
    _check(size, kind)
    d = Path(directory) if directory is not None else LIBRARY_DIR
    obj, meta_path = d / f"{_stem(size, kind)}.obj", d / f"{_stem(size, kind)}.json"
    if not obj.is_file() or not meta_path.is_file():
        raise InvalidInputError(f"mannequins.get: {obj} or its .json is missing "
                                "(rule: rebuild with `python -m fabricdrape.mannequins build`)")
    V, F = read_obj(obj)
    meta = json.loads(meta_path.read_text())
    counts = meta["part_vertex_counts"]
    if sum(counts) != len(V):
        raise InvalidInputError(f"mannequins.get: {obj}: {len(V)} vertices but the .json parts "
                                f"count {sum(counts)} (rule: rebuild the library)")
    parts = np.repeat(np.arange(len(counts), dtype=np.int32), counts)
    joints = {k: np.array(v, float) for k, v in meta["joints_m"].items()}
    return make_body(V, F, parts, meta["part_names"], joints, meta["measurements_cm"], meta["name"])


def build(directory: Optional[Path] = None, sizes: Iterable[int] = tuple(SIZE_CHART),
          kinds: Iterable[str] = KINDS, log=print) -> list:
    """Regenerate the library files (deterministic: same code, same files). Returns the
    written paths."""
    d = Path(directory) if directory is not None else LIBRARY_DIR
    d.mkdir(parents=True, exist_ok=True)
    written = []
    for kind in kinds:
        for size in sizes:
            _check(size, kind)
            body = generate(kind, name=_stem(size, kind), **size_measurements(size))
            stem = d / _stem(size, kind)
            header = (f"fabricdrape mannequin {kind}, EN 13402 size {size}; metres, +Y up, "
                      f"feet at y = 0, facing +Z\nmeasurements and parts: {stem.name}.json; "
                      "regenerate: python -m fabricdrape.mannequins build")
            write_obj(stem.with_suffix(".obj"), body.vertices, body.faces, header)
            meta = {
                "name": body.name, "kind": kind, "size": size,
                "size_chart": "EN 13402-3 / German DOB steps, see fabricdrape/mannequins/measurements.py",
                "measurements_cm": {k: round(v, 4) for k, v in body.measurements_cm.items()},
                "part_names": list(body.part_names),
                "part_vertex_counts": np.bincount(body.parts, minlength=len(body.part_names)).tolist(),
                "joints_m": {k: [round(float(x), 5) for x in v] for k, v in body.joints_m.items()},
                "num_vertices": int(len(body.vertices)), "num_faces": int(len(body.faces)),
            }
            stem.with_suffix(".json").write_text(json.dumps(meta, indent=1) + "\n")
            written += [stem.with_suffix(".obj"), stem.with_suffix(".json")]
            log(f"{stem.name}: {len(body.faces)} triangles, "
                f"{stem.with_suffix('.obj').stat().st_size / 1e6:.2f} MB")
    return written
