// Intersections of a rigid body's triangle mesh with the cloth's triangles, for refusing a
// drape that starts with a body through the cloth.
//
// Why. The drape's start check keeps cloth NODES out of every obstacle, but a body feature
// narrower than a cloth triangle (a mannequin's shoulder or nose under 6 cm edges, the
// spike of test_drape.cpp) can already stand through a triangle's interior with every node
// outside. The body-vertex barrier (contact/body_vertex_contact.hpp) cannot see that either:
// a vertex farther than thickness + dhat beyond the triangle is out of its reach. Such a
// start would drape with the body through the cloth for good. Two triangle meshes
// intersect exactly where some pair of their triangles does, which this finds with a box
// broad phase (box_broad_phase.hpp) and CGAL's exact triangle-triangle predicate
// (Exact_predicates_inexact_constructions_kernel: exact decisions for floating-point
// input). Touching counts as intersecting. Degenerate (collinear) triangles are skipped,
// as in self_intersection.hpp.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace fabricdrape {

/// Every intersecting pair (body triangle, cloth triangle) of the body mesh (body_V #B x 3,
/// m, body_F #BF x 3) and the cloth (cloth_V #V x 3, m, in the same frame, cloth_F #F x 3),
/// sorted. Throws InvalidInput for indices out of range or non-finite coordinates.
std::vector<std::pair<int, int>> body_cloth_intersections(const Eigen::MatrixX3d& body_V,
                                                          const Eigen::MatrixX3i& body_F,
                                                          const Eigen::MatrixX3d& cloth_V,
                                                          const Eigen::MatrixX3i& cloth_F);

/// Every intersecting pair (segment, cloth triangle) of the segments P(E(q, 0)) - P(E(q, 1))
/// (P #P x 3, m, E #Q x 2 row indices; the sharp edges of an analytic obstacle as chords,
/// contact_points.hpp) and the cloth (cloth_V #V x 3, m, same frame, cloth_F #F x 3),
/// sorted; zero-length segments and degenerate triangles are skipped. Touching counts.
/// Throws InvalidInput for indices out of range or non-finite coordinates.
std::vector<std::pair<int, int>> segment_cloth_intersections(const Eigen::MatrixX3d& P,
                                                             const Eigen::MatrixX2i& E,
                                                             const Eigen::MatrixX3d& cloth_V,
                                                             const Eigen::MatrixX3i& cloth_F);

}  // namespace fabricdrape
