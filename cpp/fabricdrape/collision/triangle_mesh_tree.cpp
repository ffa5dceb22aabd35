// The only translation unit of fabricdrape that includes CGAL (compile cost: see header).
#include "fabricdrape/collision/triangle_mesh_tree.hpp"

// fabricdrape_core is compiled with -UNDEBUG for Simbody's sake (stack notes, trap 1), which
// would switch on CGAL's internal assertions in the tree traversal; this file includes no
// Simbody header, so CGAL's checks are turned off here.
#ifndef CGAL_NDEBUG
#define CGAL_NDEBUG
#endif

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>
#include <cmath>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "fabricdrape/collision/pseudo_normals.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/io/triangle_mesh.hpp"

namespace fabricdrape {

namespace {

// Plain double arithmetic is enough: the tree only has to find the nearest triangle; the
// closest point and its feature are recomputed on that triangle by closest_point_on_triangle.
using Kernel = CGAL::Simple_cartesian<double>;
using CPoint = Kernel::Point_3;
using CTriangle = Kernel::Triangle_3;
using CSegment = Kernel::Segment_3;
using TriangleIterator = std::vector<CTriangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

CPoint to_cgal(const Eigen::Vector3d& p) { return CPoint(p.x(), p.y(), p.z()); }
Eigen::Vector3d to_eigen(const CPoint& p) { return Eigen::Vector3d(p.x(), p.y(), p.z()); }

void require_finite_point(const Eigen::Vector3d& p, const char* what) {
  if (!p.allFinite()) {
    ViolationList v("TriangleMeshTree query");
    v.add(what,
          "(" + format_number(p.x()) + ", " + format_number(p.y()) + ", " + format_number(p.z()) +
              ") m",
          "must be a finite point");
    v.throw_if_any();
  }
}

void require_finite_rows(const Eigen::MatrixX3d& P) {
  ViolationList v("TriangleMeshTree batch query");
  int bad = 0;
  for (Eigen::Index i = 0; i < P.rows(); ++i)
    if (!P.row(i).allFinite() && bad++ < 10)
      v.add("P.row(" + std::to_string(i) + ")",
            format_number(P(i, 0)) + " " + format_number(P(i, 1)) + " " + format_number(P(i, 2)),
            "query points must be finite");
  if (bad > 10) v.add("P", std::to_string(bad) + " non-finite rows", "(first 10 listed)");
  v.throw_if_any();
}

}  // namespace

struct TriangleMeshTree::Impl {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
  PseudoNormals normals;
  double surface_tolerance = 0.0;   // m: below this distance a point is "on" the surface
  std::vector<CTriangle> triangles;  // must outlive and never move under `tree`
  Tree tree;

  Impl(Eigen::MatrixX3d V_in, Eigen::MatrixX3i F_in) : V(std::move(V_in)), F(std::move(F_in)) {
    validate_triangle_mesh(V, F, "TriangleMeshTree");
    normals = compute_pseudo_normals(V, F);
    surface_tolerance = 1e-14 * (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
    triangles.reserve(F.rows());
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      triangles.emplace_back(to_cgal(V.row(F(f, 0))), to_cgal(V.row(F(f, 1))),
                             to_cgal(V.row(F(f, 2))));
    tree.insert(triangles.cbegin(), triangles.cend());
    // Build both the hierarchy and the KD-tree of hints now, so that no const query ever
    // triggers CGAL's lazy construction (that is what makes queries thread-safe).
    tree.build();
    if (!tree.accelerate_distance_queries())
      throw SimulationError("TriangleMeshTree: CGAL accelerate_distance_queries() failed "
                            "to allocate its search tree");
  }

  ClosestPoint closest(const Eigen::Vector3d& p) const {
    const auto pp = tree.closest_point_and_primitive(to_cgal(p));
    const int f = static_cast<int>(std::distance(triangles.cbegin(), pp.second));
    const PointTriangleClosest r = closest_point_on_triangle(
        p, V.row(F(f, 0)).transpose(), V.row(F(f, 1)).transpose(), V.row(F(f, 2)).transpose());
    ClosestPoint c;
    c.point = r.point;
    c.triangle = f;
    c.barycentric = r.barycentric;
    c.distance = (p - r.point).norm();
    c.feature = r.feature;
    switch (r.feature) {
      case MeshFeature::kFace: c.feature_index = f; break;
      case MeshFeature::kEdge: c.feature_index = normals.triangle_edges(f, r.local_index); break;
      case MeshFeature::kVertex: c.feature_index = F(f, r.local_index); break;
    }
    return c;
  }

  Eigen::Vector3d feature_normal(const ClosestPoint& c) const {
    switch (c.feature) {
      case MeshFeature::kFace: return normals.face.row(c.feature_index).transpose();
      case MeshFeature::kEdge: return normals.edge.row(c.feature_index).transpose();
      case MeshFeature::kVertex: return normals.vertex.row(c.feature_index).transpose();
    }
    return Eigen::Vector3d::Zero();
  }

  SignedDistance signed_distance(const Eigen::Vector3d& p) const {
    SignedDistance s;
    s.closest = closest(p);
    const Eigen::Vector3d n = feature_normal(s.closest);
    const Eigen::Vector3d d = p - s.closest.point;
    if (s.closest.distance <= surface_tolerance) {
      s.distance = 0.0;
      s.normal = n;
      return s;
    }
    // Baerentzen & Aanaes 2005, Theorem 1: sign((p - c) . n_pseudo) is the inside/outside
    // sign for a closed, consistently oriented mesh.
    const double sign = d.dot(n) < 0.0 ? -1.0 : 1.0;
    s.distance = sign * s.closest.distance;
    s.normal = sign * d / s.closest.distance;
    return s;
  }

  std::optional<SegmentHit> first_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const Eigen::Vector3d ab = b - a;
    const double l2 = ab.squaredNorm();
    if (!(l2 > 0.0)) {  // a point: CGAL's segment predicates assume a proper segment
      const ClosestPoint c = closest(a);
      if (c.distance > 0.0) return std::nullopt;
      return SegmentHit{0.0, c.triangle, a};
    }
    using Hit = Tree::Intersection_and_primitive_id<CSegment>::Type;
    std::vector<Hit> hits;
    tree.all_intersections(CSegment(to_cgal(a), to_cgal(b)), std::back_inserter(hits));
    std::optional<SegmentHit> best;
    const auto consider = [&](const CPoint& q, int f) {
      double t = (to_eigen(q) - a).dot(ab) / l2;
      t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
      if (!best || t < best->t) best = SegmentHit{t, f, a + t * ab};
    };
    for (const Hit& h : hits) {
      const int f = static_cast<int>(std::distance(triangles.cbegin(), h.second));
      if (const CPoint* q = boost::get<CPoint>(&h.first)) {
        consider(*q, f);
      } else if (const CSegment* s = boost::get<CSegment>(&h.first)) {
        consider(s->source(), f);
        consider(s->target(), f);
      }
    }
    return best;
  }
};

TriangleMeshTree::TriangleMeshTree(Eigen::MatrixX3d V, Eigen::MatrixX3i F)
    : impl_(std::make_shared<const Impl>(std::move(V), std::move(F))) {}
TriangleMeshTree::~TriangleMeshTree() = default;
TriangleMeshTree::TriangleMeshTree(const TriangleMeshTree&) = default;
TriangleMeshTree& TriangleMeshTree::operator=(const TriangleMeshTree&) = default;
TriangleMeshTree::TriangleMeshTree(TriangleMeshTree&&) noexcept = default;
TriangleMeshTree& TriangleMeshTree::operator=(TriangleMeshTree&&) noexcept = default;

const Eigen::MatrixX3d& TriangleMeshTree::V() const { return impl_->V; }
const Eigen::MatrixX3i& TriangleMeshTree::F() const { return impl_->F; }
const PseudoNormals& TriangleMeshTree::pseudo_normals() const { return impl_->normals; }
const Eigen::MatrixX2i& TriangleMeshTree::edges() const { return impl_->normals.edges; }

ClosestPoint TriangleMeshTree::closest_point(const Eigen::Vector3d& p) const {
  require_finite_point(p, "p");
  return impl_->closest(p);
}

SignedDistance TriangleMeshTree::signed_distance(const Eigen::Vector3d& p) const {
  require_finite_point(p, "p");
  return impl_->signed_distance(p);
}

bool TriangleMeshTree::segment_intersects(const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b) const {
  require_finite_point(a, "a");
  require_finite_point(b, "b");
  if (!((b - a).squaredNorm() > 0.0)) return impl_->closest(a).distance == 0.0;
  return impl_->tree.do_intersect(CSegment(to_cgal(a), to_cgal(b)));
}

std::optional<SegmentHit> TriangleMeshTree::first_hit(const Eigen::Vector3d& a,
                                                      const Eigen::Vector3d& b) const {
  require_finite_point(a, "a");
  require_finite_point(b, "b");
  return impl_->first_hit(a, b);
}

ClosestPointBatch TriangleMeshTree::closest_points(const Eigen::MatrixX3d& P) const {
  require_finite_rows(P);
  ClosestPointBatch out;
  const Eigen::Index n = P.rows();
  out.point.resize(n, 3);
  out.triangle.resize(n);
  out.barycentric.resize(n, 3);
  out.distance.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const ClosestPoint c = impl_->closest(P.row(i).transpose());
    out.point.row(i) = c.point.transpose();
    out.triangle[i] = c.triangle;
    out.barycentric.row(i) = c.barycentric.transpose();
    out.distance[i] = c.distance;
  }
  return out;
}

SignedDistanceBatch TriangleMeshTree::signed_distances(const Eigen::MatrixX3d& P) const {
  require_finite_rows(P);
  SignedDistanceBatch out;
  const Eigen::Index n = P.rows();
  out.distance.resize(n);
  out.normal.resize(n, 3);
  out.point.resize(n, 3);
  out.triangle.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const SignedDistance s = impl_->signed_distance(P.row(i).transpose());
    out.distance[i] = s.distance;
    out.normal.row(i) = s.normal.transpose();
    out.point.row(i) = s.closest.point.transpose();
    out.triangle[i] = s.closest.triangle;
  }
  return out;
}

}  // namespace fabricdrape
