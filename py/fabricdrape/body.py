"""A rigid body surface for the cloth to drape on: a mannequin, a dress form, a loaded mesh.

The one type that ``fabricdrape.load_body`` (meshes read by assimp) and
``fabricdrape.mannequins`` (generated bodies) both return, so a scene takes either.

Frame: metres, +Y up (the engine's convention), the feet (lowest point) at y = 0 and the
body centred on the vertical axis (x = z = 0 at the centre of its horizontal bounding box),
facing +Z.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Dict, Optional

import numpy as np


@dataclass(frozen=True)
class BodyReport:
    """What was found and assumed when a body was built.

    Counts are those of ``fabricdrape._core.check_mesh`` (see cpp/fabricdrape/io/mesh_check.hpp).
    """

    num_vertices: int
    num_faces: int
    watertight: bool
    manifold: bool  #: no edge shared by three or more faces
    oriented: bool  #: closed, every edge traversed once in each direction, outward normals
    boundary_edges: int
    non_manifold_edges: int
    inconsistent_edges: int
    degenerate_faces: int
    connected_components: int
    #: "m", "cm", "mm" or "dm": the length unit of the source coordinates
    units: str = "m"
    #: how the unit was decided: "given", "detected from height ...", "generated"
    units_reason: str = "generated"
    #: "Y" or "Z": the source's up axis
    up: str = "Y"
    up_reason: str = "generated"
    #: human-readable warnings (open mesh, inside-out, unusual size, ...)
    warnings: tuple = ()

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        d["warnings"] = list(self.warnings)
        return d


@dataclass(frozen=True)
class Body:
    """An immutable body surface.

    Attributes:
        vertices: (#V, 3) float64, m, +Y up, feet at y = 0.
        faces: (#F, 3) int32, counter-clockwise seen from outside.
        report: BodyReport.
        name: a label for messages and file names.
        parts: optional (#V,) int32 part label per vertex (index into ``part_names``), used to
            pose a generated mannequin.
        part_names: names of the parts.
        joints_m: joint centres, name -> (3,) m, in the body frame.
        measurements_cm: the measurements a generated body was made from (empty if loaded).
    """

    vertices: np.ndarray
    faces: np.ndarray
    report: BodyReport
    name: str = "body"
    parts: Optional[np.ndarray] = None
    part_names: tuple = ()
    joints_m: Dict[str, np.ndarray] = field(default_factory=dict)
    measurements_cm: Dict[str, float] = field(default_factory=dict)

    @property
    def height_m(self) -> float:
        """Vertical extent (max y - min y), m."""
        return float(self.vertices[:, 1].max() - self.vertices[:, 1].min())

    @property
    def bounds_m(self) -> np.ndarray:
        """(2, 3) min and max corner, m."""
        return np.stack([self.vertices.min(axis=0), self.vertices.max(axis=0)])
