#include "fabricdrape/contact/mesh_shape.hpp"

#include <cmath>
#include <limits>
#include <utility>

#include "fabricdrape/collision/pseudo_normals.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/io/triangle_mesh.hpp"

namespace fabricdrape {

struct MeshShape::Impl {
  MeshShapeOptions options;
  MeshCheck check;
  bool solid = false;
  bool flipped = false;
  std::vector<std::string> warnings;
  double surface_tolerance_m = 0.0;  // the tree's "on the surface" distance (see header)
  TriangleMeshTree tree;
  std::shared_ptr<const PointGrid> vertex_grid;
  std::shared_ptr<const SegmentGrid> edge_grid;

  Impl(TriangleMeshTree t, MeshShapeOptions o, MeshCheck c, bool s, bool f,
       std::vector<std::string> w)
      : options(o), check(c), solid(s), flipped(f), warnings(std::move(w)), tree(std::move(t)) {
    const Eigen::MatrixX3d& V = tree.V();
    surface_tolerance_m = 1e-14 * (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
    vertex_grid = std::make_shared<const PointGrid>(V, 0.0);
    edge_grid = std::make_shared<const SegmentGrid>(V, tree.edges(), 0.0);
  }

  // P = d(p - c)/dp for the closest feature (header comment): the directions in which the
  // closest point c does not follow p. Only called off the surface and not on a face.
  Eigen::Matrix3d feature_projector(const ClosestPoint& c) const {
    if (c.feature == MeshFeature::kEdge) {
      const Eigen::MatrixX3d& V = tree.V();
      const Eigen::MatrixX2i& E = tree.edges();
      const Eigen::Vector3d t =
          V.row(E(c.feature_index, 1)).transpose() - V.row(E(c.feature_index, 0)).transpose();
      const double len = t.norm();
      // A zero-length edge (a degenerate face) is a point: c does not move at all.
      if (len > 0.0) return Eigen::Matrix3d::Identity() - (t / len) * (t / len).transpose();
    }
    return Eigen::Matrix3d::Identity();  // vertex
  }

  Eigen::Vector3d feature_normal(const ClosestPoint& c) const {
    const PseudoNormals& pn = tree.pseudo_normals();
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    switch (c.feature) {
      case MeshFeature::kFace: n = pn.face.row(c.feature_index).transpose(); break;
      case MeshFeature::kEdge: n = pn.edge.row(c.feature_index).transpose(); break;
      case MeshFeature::kVertex: n = pn.vertex.row(c.feature_index).transpose(); break;
    }
    // Degenerate faces have no normal; any fixed unit vector keeps the sample finite.
    return n.squaredNorm() > 0.0 ? n : Eigen::Vector3d::UnitY();
  }

  SdfSample evaluate(const Eigen::Vector3d& p) const {
    SdfSample s;
    ClosestPoint c;
    double sign = 1.0;
    if (solid) {
      const SignedDistance sd = tree.signed_distance(p);
      c = sd.closest;
      s.phi_m = sd.distance;
      s.normal = sd.normal;
      if (sd.distance == 0.0) {  // on the surface: pseudo-normal, Hessian 0
        s.hessian_1_m.setZero();
        return s;
      }
      sign = sd.distance < 0.0 ? -1.0 : 1.0;
    } else {
      c = tree.closest_point(p);
      s.phi_m = c.distance - options.band_m;
      if (c.distance <= surface_tolerance_m) {
        s.normal = feature_normal(c);
        s.hessian_1_m.setZero();
        return s;
      }
      s.normal = (p - c.point) / c.distance;
    }
    if (c.feature == MeshFeature::kFace) {
      // c slides with p in the face's plane: phi is affine there (P - u u^T = 0 exactly).
      s.hessian_1_m.setZero();
    } else {
      // Hess phi = s (P - u u^T)/|d| with n = s u (header comment).
      s.hessian_1_m =
          sign * (feature_projector(c) - s.normal * s.normal.transpose()) / c.distance;
    }
    return s;
  }
};

MeshShape::MeshShape(Eigen::MatrixX3d V, Eigen::MatrixX3i F, MeshShapeOptions options) {
  const std::string context = "MeshShape";
  validate_triangle_mesh(V, F, context);
  ViolationList vl(context);
  vl.require_positive("options.band_m", options.band_m, "m");
  MeshCheck check = check_mesh(V, F);
  const bool solid = check.closed_and_oriented;
  const bool inside_out = solid && check.signed_volume < 0.0;
  if (inside_out && !options.flip_inside_out)
    vl.add("F", "signed volume " + format_number(check.signed_volume) + " m^3",
           "a closed mesh must be oriented outward (signed volume > 0); flip its faces or set "
           "flip_inside_out");
  vl.throw_if_any();

  std::vector<std::string> warnings;
  if (inside_out) {
    F.col(1).swap(F.col(2));  // re-wind every face: the normals now point outward
    check.signed_volume = -check.signed_volume;
    warnings.push_back("closed mesh was inside-out (signed volume " +
                       format_number(-check.signed_volume) + " m^3 < 0): every face flipped");
  }
  if (!solid) {
    std::string why;
    const auto add = [&](int n, const char* what) {
      if (n > 0) why += (why.empty() ? "" : ", ") + std::to_string(n) + " " + what;
    };
    add(check.boundary_edges, "boundary edges");
    add(check.non_manifold_edges, "non-manifold edges");
    add(check.inconsistent_edges, "inconsistently oriented edges");
    warnings.push_back("mesh is not closed and oriented (" + why +
                       "): treated as a thin shell, phi = unsigned distance - band_m = " +
                       format_number(options.band_m) + " m");
  }
  if (check.degenerate_faces > 0)
    warnings.push_back(std::to_string(check.degenerate_faces) +
                       " degenerate (zero-area) faces: they carry no normal");
  impl_ = std::make_shared<const Impl>(TriangleMeshTree(std::move(V), std::move(F)), options,
                                       check, solid, inside_out, std::move(warnings));
}

const TriangleMeshTree& MeshShape::tree() const { return impl_->tree; }
const MeshCheck& MeshShape::check() const { return impl_->check; }
const MeshShapeOptions& MeshShape::options() const { return impl_->options; }
bool MeshShape::solid() const { return impl_->solid; }
double MeshShape::band_m() const { return impl_->solid ? 0.0 : impl_->options.band_m; }
bool MeshShape::flipped() const { return impl_->flipped; }
const std::vector<std::string>& MeshShape::warnings() const { return impl_->warnings; }
const std::shared_ptr<const PointGrid>& MeshShape::vertex_grid() const { return impl_->vertex_grid; }
const std::shared_ptr<const SegmentGrid>& MeshShape::edge_grid() const { return impl_->edge_grid; }

double MeshShape::distance_m(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  if (impl_->solid) return impl_->tree.signed_distance(p).distance;
  return impl_->tree.closest_point(p).distance - impl_->options.band_m;
}

SdfSample MeshShape::evaluate(const Eigen::Vector3d& p) const { return impl_->evaluate(p); }

}  // namespace fabricdrape
