// An immutable bounding-volume tree over a triangle mesh (a mannequin, a table, an
// obstacle) answering closest-point, signed-distance and segment queries.
//
// CGAL's AABB tree does the search; it lives in triangle_mesh_tree.cpp only (that file alone
// costs ~12 s and ~1 GB to compile), and this header speaks Eigen only. All queries are const
// and thread-safe: the tree and its distance-acceleration KD-tree are built eagerly in the
// constructor, so no query mutates anything.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include "fabricdrape/collision/point_triangle.hpp"

namespace fabricdrape {

struct PseudoNormals;

/// The closest point of the mesh to a query point.
struct ClosestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        ///< closest point on the mesh, m
  int triangle = -1;                                       ///< index of the triangle holding it
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();  ///< weights of F(triangle, 0..2)
  double distance = 0.0;                                   ///< |query - point|, m, >= 0
  MeshFeature feature = MeshFeature::kFace;                ///< face, edge or vertex of the mesh
  /// Mesh-level index of the feature: the triangle (kFace), the edge index into
  /// TriangleMeshTree::edges() (kEdge) or the vertex index (kVertex).
  int feature_index = -1;
};

/// Signed distance to a closed mesh, negative inside.
struct SignedDistance {
  double distance = 0.0;  ///< m; < 0 inside, > 0 outside, |.| = closest.distance
  /// Unit outward normal at the closest point: the gradient of the signed distance,
  /// sign * (query - point) / |query - point|; on the surface (distance < 1e-14 x the
  /// bounding-box diagonal) the feature's unit pseudo-normal.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  ClosestPoint closest;
};

/// First intersection of a segment with the mesh.
struct SegmentHit {
  double t = 0.0;  ///< parameter in [0, 1] along a -> b of the first contact
  int triangle = -1;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< a + t (b - a), m
};

/// Batch closest points of #P query points (row i answers query row i).
struct ClosestPointBatch {
  Eigen::MatrixX3d point;        ///< #P x 3, m
  Eigen::VectorXi triangle;      ///< #P
  Eigen::MatrixX3d barycentric;  ///< #P x 3
  Eigen::VectorXd distance;      ///< #P, m
};

/// Batch signed distances of #P query points.
struct SignedDistanceBatch {
  Eigen::VectorXd distance;  ///< #P, m, negative inside
  Eigen::MatrixX3d normal;   ///< #P x 3 unit outward normals (gradient of the distance)
  Eigen::MatrixX3d point;    ///< #P x 3 closest points, m
  Eigen::VectorXi triangle;  ///< #P
};

class TriangleMeshTree {
 public:
  /// Builds the tree over V (#V x 3, m) and F (#F x 3 vertex indices). Throws InvalidInput
  /// (every violation at once) for an empty mesh, non-finite coordinates or indices out of
  /// range. Degenerate triangles are accepted (they can still be touched). The signed
  /// distance is correct only for a watertight, consistently oriented mesh (check with
  /// check_mesh); on other meshes it is the pseudo-normal sign, with no guarantee.
  TriangleMeshTree(Eigen::MatrixX3d V, Eigen::MatrixX3i F);
  ~TriangleMeshTree();
  TriangleMeshTree(const TriangleMeshTree&);             ///< shares the immutable tree
  TriangleMeshTree& operator=(const TriangleMeshTree&);  ///< shares the immutable tree
  TriangleMeshTree(TriangleMeshTree&&) noexcept;
  TriangleMeshTree& operator=(TriangleMeshTree&&) noexcept;

  const Eigen::MatrixX3d& V() const;  ///< #V x 3, m
  const Eigen::MatrixX3i& F() const;  ///< #F x 3
  /// The face, edge and vertex pseudo-normals used for the sign, and the edge list.
  const PseudoNormals& pseudo_normals() const;
  const Eigen::MatrixX2i& edges() const;  ///< #E x 2 (feature_index of kEdge points here)

  /// Closest point of the mesh to p (m). Throws InvalidInput for a non-finite p.
  ClosestPoint closest_point(const Eigen::Vector3d& p) const;
  /// Signed distance of p (m) with the sign from the angle-weighted pseudo-normal of the
  /// closest feature (Baerentzen & Aanaes 2005). Throws InvalidInput for a non-finite p.
  SignedDistance signed_distance(const Eigen::Vector3d& p) const;
  /// True if the closed segment [a, b] (m) touches any triangle.
  bool segment_intersects(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;
  /// The contact of segment [a, b] (m) with the smallest parameter t, if any. A segment
  /// lying in a triangle's plane reports the overlap's end nearest to a.
  std::optional<SegmentHit> first_hit(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const;

  /// closest_point for each row of P (#P x 3, m). Throws InvalidInput naming the non-finite
  /// rows before doing any work.
  ClosestPointBatch closest_points(const Eigen::MatrixX3d& P) const;
  /// signed_distance for each row of P (#P x 3, m).
  SignedDistanceBatch signed_distances(const Eigen::MatrixX3d& P) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace fabricdrape
