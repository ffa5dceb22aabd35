#include "fabricdrape/sim/membrane_assembly.hpp"

#include <string>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

MembraneAssembly::MembraneAssembly(const MembraneEnergy& membrane, const BlockPattern& pattern)
    : membrane_(membrane) {
  const int nf = membrane.num_triangles();
  pos_.resize(nf);
  stride_.resize(3 * static_cast<size_t>(nf));
  for (int f = 0; f < nf; ++f) {
    const std::array<int, 3> n = membrane.triangle(f);
    for (int b = 0; b < 3; ++b) {
      stride_[3 * f + b] = pattern.column_stride(n[b]);
      for (int a = 0; a < 3; ++a) {
        const Eigen::Index p = pattern.block_position(n[a], n[b]);
        if (p < 0)
          throw SimulationError("MembraneAssembly: triangle " + std::to_string(f) +
                                " couples nodes " + std::to_string(n[a]) + " and " +
                                std::to_string(n[b]) + ", which are not in the block pattern");
        pos_[f][3 * b + a] = p;
      }
    }
  }
}

void MembraneAssembly::add(const Eigen::Ref<const Eigen::VectorXd>& x,
                           const Eigen::Ref<const Eigen::VectorXd>& v, double beta_s,
                           bool project_psd, bool damping_dx, Eigen::SparseMatrix<double>& K,
                           Eigen::SparseMatrix<double>& C, const AirDrag* drag) const {
  if (drag && drag->num_triangles() != membrane_.num_triangles())
    throw InvalidInput("MembraneAssembly::add",
                       {{"drag", std::to_string(drag->num_triangles()) + " triangles",
                         "must be of the membrane's mesh (" +
                             std::to_string(membrane_.num_triangles()) + " triangles)"}});
  const double* xp = x.data();
  const double* vp = v.data();
  double* kv = K.valuePtr();
  double* cv = C.valuePtr();
  MembraneEnergy::ElementHessian H, Dv, Dx;
  const int nf = membrane_.num_triangles();
  const bool damping = beta_s > 0;
  const bool with_dx = damping && damping_dx;
  if (!with_dx) Dx.setZero();
  for (int f = 0; f < nf; ++f) {
    membrane_.element_newton_jacobians(xp, vp, f, beta_s, project_psd, H, Dv,
                                       with_dx ? &Dx : nullptr);
    if (!damping) Dv.setZero();
    Eigen::Vector3d area;
    const double cd = drag ? drag->element_velocity_jacobian(xp, vp, f, area) : 0.0;
    for (int b = 0; b < 3; ++b) {
      const Eigen::Index stride = stride_[3 * f + b];
      for (int a = 0; a < 3; ++a) {
        const Eigen::Index p0 = pos_[f][3 * b + a];
        for (int c = 0; c < 3; ++c) {
          const Eigen::Index p = p0 + c * stride;
          for (int r = 0; r < 3; ++r) {
            const int i = 3 * a + r, j = 3 * b + c;
            kv[p + r] += Dx(i, j) - H(i, j);
            cv[p + r] += Dv(i, j) + cd * area(r) * area(c);
          }
        }
      }
    }
  }
}

}  // namespace fabricdrape
