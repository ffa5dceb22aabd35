#include "fabricdrape/energy/air_drag.hpp"

#include <cmath>
#include <string>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/small_matrix.hpp"

namespace fabricdrape {

AirDrag::AirDrag(const ClothMesh& mesh, AirDragParameters params)
    : F_(mesh.triangles()), num_nodes_(mesh.num_nodes()), params_(params) {
  ViolationList vl("AirDrag");
  vl.require_non_negative("air_density_kg_m3", params_.air_density_kg_m3, "kg/m^3");
  vl.require_non_negative("drag_coefficient", params_.drag_coefficient, "");
  vl.throw_if_any();
  k_ = 0.5 * params_.air_density_kg_m3 * params_.drag_coefficient;
}

void AirDrag::check_sizes(const Eigen::Ref<const Eigen::VectorXd>& x,
                          const Eigen::Ref<const Eigen::VectorXd>& v) const {
  ViolationList vl("AirDrag");
  const std::string want = "must be 3 * #V = " + std::to_string(3 * num_nodes_);
  if (x.size() != 3 * num_nodes_) vl.add("x", "size " + std::to_string(x.size()), want);
  if (v.size() != 3 * num_nodes_) vl.add("v", "size " + std::to_string(v.size()), want);
  vl.throw_if_any();
}

void AirDrag::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x,
                       const Eigen::Ref<const Eigen::VectorXd>& v, double* f, Triplets* jv,
                       Triplets* jx) const {
  check_sizes(x, v);
  if (!active()) return;
  Eigen::Matrix<double, 9, 9> Bv, Bx;
  for (Eigen::Index t = 0; t < F_.rows(); ++t) {
    const int nodes[3] = {F_(t, 0), F_(t, 1), F_(t, 2)};
    const Eigen::Vector3d x0 = x.segment<3>(3 * nodes[0]), x1 = x.segment<3>(3 * nodes[1]),
                          x2 = x.segment<3>(3 * nodes[2]);
    const Eigen::Vector3d vb =
        (v.segment<3>(3 * nodes[0]) + v.segment<3>(3 * nodes[1]) + v.segment<3>(3 * nodes[2])) /
        3.0;
    const Eigen::Vector3d a = 0.5 * (x1 - x0).cross(x2 - x0);  // area vector
    const double aa = a.squaredNorm();
    if (!(aa > 0.0)) continue;  // zero area: no force (the limit of k A v_n^2)
    const double s = a.dot(vb), as = std::abs(s);
    if (s == 0.0) continue;  // force and both Jacobians vanish (|s| s is C1 with 0 slope)
    // F_t = -k |s| s a / |a|^2 (header comment); each node gets a third.
    const Eigen::Vector3d Ft = (-k_ * as * s / aa) * a;
    if (f)
      for (int i = 0; i < 3; ++i) Eigen::Map<Eigen::Vector3d>(f + 3 * nodes[i]) += Ft / 3.0;
    if (jv) {
      const Eigen::Matrix3d blk = velocity_coefficient(as, aa) * (a * a.transpose());
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) Bv.block<3, 3>(3 * i, 3 * j) = blk;
      append_node_blocks<3>(Bv, nodes, *jv);
    }
    if (jx) {
      // dF_t/da = -k [2 |s| a vb^T / |a|^2 + |s| s (I / |a|^2 - 2 a a^T / |a|^4)].
      const Eigen::Matrix3d dFda =
          -k_ * ((2.0 * as / aa) * (a * vb.transpose()) +
                 (as * s / aa) * (Eigen::Matrix3d::Identity() - (2.0 / aa) * (a * a.transpose())));
      // da/dx_j (header comment).
      const Eigen::Matrix3d D[3] = {0.5 * cross_matrix(x2 - x1), 0.5 * cross_matrix(x0 - x2),
                                    0.5 * cross_matrix(x1 - x0)};
      for (int j = 0; j < 3; ++j) {
        const Eigen::Matrix3d blk = (dFda * D[j]) / 3.0;
        for (int i = 0; i < 3; ++i) Bx.block<3, 3>(3 * i, 3 * j) = blk;
      }
      append_node_blocks<3>(Bx, nodes, *jx);
    }
  }
}

double AirDrag::element_velocity_jacobian(const double* x, const double* v, int f,
                                          Eigen::Vector3d& a) const {
  if (!active()) {
    a.setZero();
    return 0.0;
  }
  const int i0 = F_(f, 0), i1 = F_(f, 1), i2 = F_(f, 2);
  const Eigen::Map<const Eigen::Vector3d> x0(x + 3 * i0), x1(x + 3 * i1), x2(x + 3 * i2);
  a = 0.5 * (x1 - x0).cross(x2 - x0);
  const double aa = a.squaredNorm();
  if (!(aa > 0.0)) return 0.0;
  const Eigen::Vector3d vb = (Eigen::Map<const Eigen::Vector3d>(v + 3 * i0) +
                              Eigen::Map<const Eigen::Vector3d>(v + 3 * i1) +
                              Eigen::Map<const Eigen::Vector3d>(v + 3 * i2)) / 3.0;
  return velocity_coefficient(std::abs(a.dot(vb)), aa);
}

double AirDrag::velocity_coefficient(double abs_s, double aa) const {
  // dF_i/dv_j = (1/3) dF_t/dvb (1/3),  dF_t/dvb = -2 k |s| a a^T / |a|^2.
  return -2.0 * k_ * abs_s / (9.0 * aa);
}

Eigen::VectorXd AirDrag::force_N(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 const Eigen::Ref<const Eigen::VectorXd>& v) const {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(x.size());
  evaluate(x, v, f.data(), nullptr, nullptr);
  return f;
}

void AirDrag::add_force(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v,
                        Eigen::Ref<Eigen::VectorXd> f) const {
  if (f.size() != x.size())
    throw InvalidInput("AirDrag", {{"f", "size " + std::to_string(f.size()),
                                    "must have the size of x, " + std::to_string(x.size())}});
  evaluate(x, v, f.data(), nullptr, nullptr);  // a Ref<VectorXd> is contiguous
}

void AirDrag::add_jacobian_v(const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& v, Triplets& jac) const {
  evaluate(x, v, nullptr, &jac, nullptr);
}

void AirDrag::add_jacobian_x(const Eigen::Ref<const Eigen::VectorXd>& x,
                             const Eigen::Ref<const Eigen::VectorXd>& v, Triplets& jac) const {
  evaluate(x, v, nullptr, nullptr, &jac);
}

double AirDrag::power_W(const Eigen::Ref<const Eigen::VectorXd>& x,
                        const Eigen::Ref<const Eigen::VectorXd>& v) const {
  return force_N(x, v).dot(v);
}

}  // namespace fabricdrape
