// Counting the intersecting triangle pairs of a cloth (a diagnostic: a drape must never pass
// cloth through cloth; IPC's barrier plus CCD keep it so, and this checks it independently).
//
// Exact: the narrow phase is CGAL's do_intersect(Triangle_3, Triangle_3) and
// do_intersect(Segment_3, Triangle_3) with Exact_predicates_inexact_constructions_kernel
// (exact orientation predicates on the double coordinates), after a box_intersection_d broad
// phase on the triangles' boxes. Pairs of triangles
//  - sharing no node count when they intersect at all (touching counts);
//  - sharing an edge (two nodes) are excluded: they always meet along it, and a fold of a
//    triangle onto its neighbour is a zero-angle fold, not a pass-through;
//  - sharing one node s, T1 = (s, a, b), T2 = (s, c, d), count when the intersection goes
//    beyond s, detected as: segment [a, b] meets T2, or segment [c, d] meets T1. This is
//    exact whenever the intersection segment from s ends on an opposite edge (the generic
//    case). It misses the non-generic case where the intersection runs from s along an edge
//    of one triangle lying exactly in the other's plane, and ends on an edge through s.
// Zero-area triangles (exactly collinear corners) are skipped (CGAL's triangle predicates
// require non-degenerate triangles).
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "fabricdrape/cloth/cloth_mesh.hpp"

namespace fabricdrape {

/// Every intersecting triangle pair (f, g), f < g, of triangles F (#F x 3) over nodes V
/// (#V x 3, m), under the rules of the header comment. Throws InvalidInput for indices out
/// of range or non-finite coordinates.
std::vector<std::pair<int, int>> self_intersecting_triangle_pairs(const Eigen::MatrixX3d& V,
                                                                  const Eigen::MatrixX3i& F);

/// Number of intersecting triangle pairs of F over V (see self_intersecting_triangle_pairs).
int count_self_intersections(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F);

/// The same for a cloth at packed positions x (3 #V, m).
int count_self_intersections(const ClothMesh& mesh, const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace fabricdrape
