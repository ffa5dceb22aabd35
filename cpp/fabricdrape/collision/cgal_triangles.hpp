// Internal to the exact intersection tests (self_intersection.cpp,
// body_cloth_intersection.cpp): a triangle mesh as CGAL triangles with their boxes, and the
// validation of its input. CGAL-typed; include it from .cpp files only, with no Simbody
// header in the same translation unit (CGAL's internal assertions are off, see
// triangle_mesh_tree.cpp).
#pragma once

#ifndef CGAL_NDEBUG
#define CGAL_NDEBUG
#endif

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fabricdrape/collision/box_broad_phase.hpp"
#include "fabricdrape/common/error.hpp"

namespace fabricdrape::detail {

using ExactKernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// Adds to `vl` the first 10 indices of F (#F x 3) outside [0, #V) (field `name`F(f, k),
/// "must be a `index_kind` index ...") and non-finite coordinates of V (#V x 3, m; field
/// `name`V).
inline void check_triangle_mesh(ViolationList& vl, const std::string& name,
                                const std::string& index_kind, const Eigen::MatrixX3d& V,
                                const Eigen::MatrixX3i& F) {
  int bad = 0;
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if ((F(f, k) < 0 || F(f, k) >= V.rows()) && bad++ < 10)
        vl.add(name + "F(" + std::to_string(f) + ", " + std::to_string(k) + ")",
               std::to_string(F(f, k)),
               "must be a " + index_kind + " index in [0, " + std::to_string(V.rows()) + ")");
  if (!V.allFinite()) vl.add(name + "V", "non-finite coordinates", "must be finite (m)");
}

/// The triangles of F over V (checked) as CGAL triangles (corners in F's order), their
/// axis-aligned boxes, and which are degenerate (collinear corners).
struct CgalTriangles {
  std::vector<ExactKernel::Triangle_3> tri;
  std::vector<Aabb> box;
  std::vector<char> degenerate;

  CgalTriangles(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
    const auto n = static_cast<size_t>(F.rows());
    tri.reserve(n);
    box.resize(n);
    degenerate.resize(n);
    for (size_t f = 0; f < n; ++f) {
      ExactKernel::Point_3 p[3];
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d q = V.row(F(static_cast<Eigen::Index>(f), k)).transpose();
        p[k] = ExactKernel::Point_3(q.x(), q.y(), q.z());
        box[f].extend(q);
      }
      tri.emplace_back(p[0], p[1], p[2]);
      degenerate[f] = CGAL::collinear(p[0], p[1], p[2]) ? 1 : 0;
    }
  }
};

}  // namespace fabricdrape::detail
