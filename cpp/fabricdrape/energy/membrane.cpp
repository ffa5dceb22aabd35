// Orthotropic St. Venant-Kirchhoff membrane energy: value, gradient and Hessian.
//
// Derivation (one linear triangle; seed eq. 1, docs/fabric-model.md "Energy density").
//
//   Rest corners X_a, X_b, X_c in the panel's material frame (warp, weft), current corners
//   x_a, x_b, x_c in 3D. Dm = [X_b - X_a, X_c - X_a] (2x2), Ds = [x_b - x_a, x_c - x_a]
//   (3x2), F = Ds Dm^-1 (3x2). Writing F = sum_k x_k g_k^T with the shape gradients
//   g_b = row 0 of Dm^-1, g_c = row 1, g_a = -(g_b + g_c) (the 3x2 matrix G has rows g_k),
//   the columns of F are f_1 = sum_k G(k,0) x_k and f_2 = sum_k G(k,1) x_k.
//
//   Green strain E = (F^T F - I)/2, Voigt e = [E11, E22, 2 E12]
//     = [ (f1.f1 - 1)/2, (f2.f2 - 1)/2, f1.f2 ].
//   Energy W = A0 * 1/2 e^T C e, stress s = C e = [S11, S22, S12] (second Piola-Kirchhoff,
//   S12 conjugate to the engineering shear), S = [[S11, S12], [S12, S22]].
//
//   Gradient: de1/df1 = f1, de2/df2 = f2, de3/df1 = f2, de3/df2 = f1, so
//     dW/dF = A0 F S  (the first Piola-Kirchhoff stress times area), and with
//     dF/dx_k = I3 (x) g_k^T:  dW/dx_k = A0 F S g_k, i.e. [dW/dx_b, dW/dx_c] = A0 F S Dm^-T
//     and dW/dx_a = -(dW/dx_b + dW/dx_c).
//
//   Hessian: W'' = A0 (de/dx)^T C (de/dx) + A0 sum_i s_i d2e_i/dx2. The rows of de/dx
//     (3x9) at corner k are  [G(k,0) f1^T], [G(k,1) f2^T], [G(k,0) f2^T + G(k,1) f1^T].
//     The second derivatives are constant: d2e1/dx_k dx_l = G(k,0) G(l,0) I3, d2e2 = G(k,1)
//     G(l,1) I3, d2e3 = (G(k,0) G(l,1) + G(k,1) G(l,0)) I3, so the geometric (stress) part
//     is A0 (G S G^T) (x) I3: block (k,l) = A0 (g_k^T S g_l) I3.
//
//   PSD: C is positive definite (checked), so the material part is PSD; the geometric part
//   is PSD whenever S is (stretched triangles). Only triangles with a compressive principal
//   stress can be indefinite, and only those need an eigendecomposition (of the 9x9 reduced
//   to its 6x6 translation-free part, see project_to_psd).
#include "fabricdrape/energy/membrane.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

using Mat32 = Eigen::Matrix<double, 3, 2>;
using Mat39 = Eigen::Matrix<double, 3, 9>;

// The strain state of one triangle.
struct Kinematics {
  Mat32 F;            // deformation gradient, material frame -> world
  Eigen::Vector3d e;  // [E11, E22, gamma12]
};

inline Kinematics kinematics(const double* x, int a, int b, int c, const Eigen::Matrix2d& dm_inv) {
  const Eigen::Map<const Eigen::Vector3d> xa(x + 3 * a), xb(x + 3 * b), xc(x + 3 * c);
  Mat32 Ds;
  Ds.col(0) = xb - xa;
  Ds.col(1) = xc - xa;
  Kinematics k;
  k.F.noalias() = Ds * dm_inv;
  const auto f1 = k.F.col(0);
  const auto f2 = k.F.col(1);
  k.e << 0.5 * (f1.squaredNorm() - 1.0), 0.5 * (f2.squaredNorm() - 1.0), f1.dot(f2);
  return k;
}

// Rows g_k of G (3x2): F = sum_k x_k g_k^T.
inline Mat32 shape_gradients(const Eigen::Matrix2d& dm_inv) {
  Mat32 G;
  G.row(1) = dm_inv.row(0);
  G.row(2) = dm_inv.row(1);
  G.row(0) = -(G.row(1) + G.row(2));
  return G;
}

// de/dx (3x9, 1/m) of one triangle: rows at corner k are [G(k,0) f1^T], [G(k,1) f2^T],
// [G(k,0) f2^T + G(k,1) f1^T] (derivation at the top of this file).
inline Mat39 strain_jacobian(const Kinematics& k, const Mat32& G) {
  const auto f1 = k.F.col(0).transpose();
  const auto f2 = k.F.col(1).transpose();
  Mat39 B;
  for (int n = 0; n < 3; ++n) {
    B.block<1, 3>(0, 3 * n) = G(n, 0) * f1;
    B.block<1, 3>(1, 3 * n) = G(n, 1) * f2;
    B.block<1, 3>(2, 3 * n) = G(n, 0) * f2 + G(n, 1) * f1;
  }
  return B;
}

inline Eigen::Matrix2d stress_tensor(const Eigen::Vector3d& s) {
  Eigen::Matrix2d S;
  S << s(0), s(2), s(2), s(1);
  return S;
}

// Orthonormal basis U = Q (x) I3 (9x6) of the dofs orthogonal to rigid translations:
// Q (3x2) has orthonormal columns orthogonal to (1, 1, 1).
inline Eigen::Matrix<double, 9, 6> translation_free_basis() {
  Eigen::Matrix<double, 3, 2> Q;
  const double r2 = 1.0 / std::sqrt(2.0), r6 = 1.0 / std::sqrt(6.0);
  Q << r2, r6, -r2, r6, 0.0, -2.0 * r6;
  Eigen::Matrix<double, 9, 6> U = Eigen::Matrix<double, 9, 6>::Zero();
  for (int k = 0; k < 3; ++k)
    for (int a = 0; a < 2; ++a) U.block<3, 3>(3 * k, 3 * a).diagonal().setConstant(Q(k, a));
  return U;
}

// Nearest PSD matrix in the Frobenius norm: eigenvalues < 0 set to 0.
// The element energy is translation invariant, so H = U K U^T with K = U^T H U (6x6) and the
// three translation eigenvalues are exactly 0: the 9x9 eigenproblem is the 6x6 one of K plus
// those zeros. Projecting K gives the same matrix as projecting H (tested), and was measured
// about 25 % faster than the 9x9 SelfAdjointEigenSolver on a 100x100 sheet.
void project_to_psd(MembraneEnergy::ElementHessian& H) {
  const Eigen::Matrix<double, 9, 6> U = translation_free_basis();  // 54 stores, no state
  // Coefficient-based products (lazyProduct) throughout: for these small fixed sizes Eigen's
  // default path is its packed GEMM kernel, measured at 5 % of an Example 1 run.
  const Eigen::Matrix<double, 6, 6> K = U.transpose().lazyProduct(H).lazyProduct(U);
  // Most compressed triangles are still positive definite (the material term outweighs the
  // negative geometric stiffness): a 6 x 6 Cholesky (~100 flops) proves it and skips the
  // eigendecomposition (~40x the cost). A singular PSD K fails it and is projected, which
  // leaves it unchanged.
  if (Eigen::LLT<Eigen::Matrix<double, 6, 6>>(K).info() == Eigen::Success) return;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(K);
  Eigen::Matrix<double, 6, 1> lambda = es.eigenvalues();
  if (lambda.minCoeff() >= 0.0) return;
  lambda = lambda.cwiseMax(0.0);
  const Eigen::Matrix<double, 9, 6> V = U * es.eigenvectors();
  H.noalias() = (V * lambda.asDiagonal()).lazyProduct(V.transpose());
}

// The stress of the Newton form's geometric stiffness: S itself, or with `tensile_only` its
// tensile part V max(Lambda, 0) V^T (2 x 2 eigendecomposition in closed form), which makes the
// element Hessian PSD (material part PSD, geometric part A0 (G S+ G^T) (x) I3 PSD) without
// the 6 x 6 eigendecomposition of project_to_psd. Dropping the compressive geometric
// stiffness of a buckling membrane in the Newton matrix is Choi & Ko 2002 ("Stable but
// responsive cloth", ACM TOG 21(3), sec. 4)'s remedy for the same indefiniteness.
Eigen::Matrix2d newton_stress(const Eigen::Vector3d& s, bool tensile_only) {
  const Eigen::Matrix2d S = stress_tensor(s);
  if (!tensile_only || (s(0) >= 0.0 && s(1) >= 0.0 && s(0) * s(1) >= s(2) * s(2))) return S;
  const double m = 0.5 * (s(0) + s(1)), r = std::hypot(0.5 * (s(0) - s(1)), s(2));
  const double l1 = m + r, l2 = m - r;  // eigenvalues; l2 < 0 here
  if (!(l1 > 0.0)) return Eigen::Matrix2d::Zero();
  // S - l2 I = (l1 - l2) u1 u1^T, so l1 u1 u1^T = l1 / (l1 - l2) (S - l2 I); l1 - l2 = 2 r > 0.
  return (l1 / (2.0 * r)) * (S - l2 * Eigen::Matrix2d::Identity());
}

}  // namespace

MembraneEnergy::MembraneEnergy(const ClothMesh& mesh, std::vector<Eigen::Matrix3d> C)
    : num_nodes_(mesh.num_nodes()),
      tris_(mesh.triangles()),
      area_(mesh.rest_area_m2()),
      panel_(mesh.triangle_panel()),
      C_(std::move(C)) {
  ViolationList v("membrane energy");
  const size_t np = mesh.panels().size();
  if (C_.size() != np)
    v.add("C_membrane_N_per_m", std::to_string(C_.size()) + " tensors",
          "must have one tensor per panel (" + std::to_string(np) + ")");
  for (size_t p = 0; p < C_.size(); ++p) {
    const Eigen::Matrix3d& Cp = C_[p];
    const std::string field = "C_membrane_N_per_m[" + std::to_string(p) + "]";
    if (!Cp.allFinite()) {
      v.add(field, "non-finite entries", "must be finite N/m");
      continue;
    }
    const double asym = (Cp - Cp.transpose()).cwiseAbs().maxCoeff();
    const double scale = Cp.cwiseAbs().maxCoeff();
    if (asym > 1e-12 * scale)
      v.add(field, "asymmetry " + format_number(asym) + " N/m",
            "must be symmetric (relative 1e-12): an energy needs C12 = C21");
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (Cp + Cp.transpose()),
                                                      Eigen::EigenvaluesOnly);
    const double lmin = es.eigenvalues().minCoeff();
    if (!(lmin > 0.0))
      v.add(field, "smallest eigenvalue " + format_number(lmin) + " N/m",
            "must be positive definite");
  }
  v.throw_if_any();

  // Dm^-1 once: the rest shape never changes (ClothMesh guarantees area > 1e-14 m^2).
  const int nf = num_triangles();
  dm_inv_.resize(nf);
  const ClothMesh::Corners& r = mesh.rest_material_m();
  for (int f = 0; f < nf; ++f) {
    Eigen::Matrix2d Dm;
    Dm << r(f, 2) - r(f, 0), r(f, 4) - r(f, 0),  //
        r(f, 3) - r(f, 1), r(f, 5) - r(f, 1);
    dm_inv_[f] = Dm.inverse();
  }
}

void MembraneEnergy::check_positions(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != 3 * static_cast<Eigen::Index>(num_nodes_))
    throw InvalidInput("membrane energy",
                       {{"x", std::to_string(x.size()) + " values",
                         "must have 3 * #V = " + std::to_string(3 * num_nodes_) + " values"}});
  if (!x.allFinite()) {
    Eigen::Index i = 0;
    while (std::isfinite(x(i))) ++i;
    throw InvalidInput("membrane energy", {{"x[" + std::to_string(i) + "]",
                                            format_number(x(i)) + " m",
                                            "positions must be finite"}});
  }
}

void MembraneEnergy::check_element(const Eigen::Ref<const Eigen::VectorXd>& x, int f) const {
  ViolationList v("membrane energy");
  if (x.size() != 3 * static_cast<Eigen::Index>(num_nodes_))
    v.add("x", std::to_string(x.size()) + " values",
          "must have 3 * #V = " + std::to_string(3 * num_nodes_) + " values");
  if (f < 0 || f >= num_triangles())
    v.add("f", std::to_string(f), "must be in [0, " + std::to_string(num_triangles()) + ")");
  v.throw_if_any();
}

double MembraneEnergy::element_value(const Eigen::Ref<const Eigen::VectorXd>& x, int f) const {
  check_element(x, f);
  return element_value_unchecked(x, f);
}

MembraneEnergy::ElementHessian MembraneEnergy::element_hessian(
    const Eigen::Ref<const Eigen::VectorXd>& x, int f, bool project_psd) const {
  check_element(x, f);
  return element_hessian_unchecked(x, f, project_psd);
}

MembraneEnergy::ElementHessian MembraneEnergy::element_newton_hessian(
    const Eigen::Ref<const Eigen::VectorXd>& x, int f) const {
  check_element(x, f);
  return element_hessian_unchecked(x, f, false, true);
}

double MembraneEnergy::element_value_unchecked(const Eigen::Ref<const Eigen::VectorXd>& x,
                                               int f) const {
  const Kinematics k = kinematics(x.data(), tris_(f, 0), tris_(f, 1), tris_(f, 2), dm_inv_[f]);
  return 0.5 * area_(f) * k.e.dot(C_[panel_[f]] * k.e);
}

double MembraneEnergy::value(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_positions(x);
  double E = 0.0;
  for (int f = 0; f < num_triangles(); ++f) E += element_value_unchecked(x, f);
  return E;
}

void MembraneEnergy::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                  Eigen::Ref<Eigen::VectorXd> grad) const {
  check_positions(x);
  if (grad.size() != x.size())
    throw InvalidInput("membrane energy",
                       {{"grad", std::to_string(grad.size()) + " values",
                         "must have 3 * #V = " + std::to_string(x.size()) + " values"}});
  const double* xp = x.data();
  double* gp = grad.data();
  for (int f = 0; f < num_triangles(); ++f) {
    const int a = tris_(f, 0), b = tris_(f, 1), c = tris_(f, 2);
    const Kinematics k = kinematics(xp, a, b, c, dm_inv_[f]);
    const Eigen::Vector3d s = C_[panel_[f]] * k.e;
    // [dW/dx_b, dW/dx_c] = A0 F S Dm^-T
    const Mat32 P = area_(f) * k.F * stress_tensor(s);
    const Mat32 gbc = P * dm_inv_[f].transpose();
    Eigen::Map<Eigen::Vector3d>(gp + 3 * a) -= gbc.col(0) + gbc.col(1);
    Eigen::Map<Eigen::Vector3d>(gp + 3 * b) += gbc.col(0);
    Eigen::Map<Eigen::Vector3d>(gp + 3 * c) += gbc.col(1);
  }
}

MembraneEnergy::ElementHessian MembraneEnergy::element_hessian_unchecked(
    const Eigen::Ref<const Eigen::VectorXd>& x, int f, bool project_psd, bool tensile_stress) const {
  const Kinematics k = kinematics(x.data(), tris_(f, 0), tris_(f, 1), tris_(f, 2), dm_inv_[f]);
  const Eigen::Matrix3d& C = C_[panel_[f]];
  const Eigen::Vector3d s = C * k.e;
  const Mat32 G = shape_gradients(dm_inv_[f]);
  const Mat39 B = strain_jacobian(k, G);
  const double A0 = area_(f);
  ElementHessian H;
  H.noalias() = B.transpose().lazyProduct((A0 * C) * B);
  const Eigen::Matrix3d Kg = A0 * G * newton_stress(s, tensile_stress) * G.transpose();
  for (int n = 0; n < 3; ++n)
    for (int m = 0; m < 3; ++m) H.block<3, 3>(3 * n, 3 * m).diagonal().array() += Kg(n, m);
  // S PSD => H PSD (see the derivation above): skip the eigendecomposition.
  if (project_psd && !(s(0) >= 0.0 && s(1) >= 0.0 && s(0) * s(1) >= s(2) * s(2)))
    project_to_psd(H);
  return H;
}

void MembraneEnergy::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                                 bool project_psd) const {
  check_positions(x);
  hess.reserve(hess.size() + 81 * static_cast<size_t>(num_triangles()));
  for (int f = 0; f < num_triangles(); ++f)
    append_element(f, element_hessian_unchecked(x, f, project_psd), hess);
}

void MembraneEnergy::add_newton_hessian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                        Triplets& hess) const {
  check_positions(x);
  hess.reserve(hess.size() + 81 * static_cast<size_t>(num_triangles()));
  for (int f = 0; f < num_triangles(); ++f)
    append_element(f, element_hessian_unchecked(x, f, false, true), hess);
}

void MembraneEnergy::append_element(int f, const ElementHessian& H, Triplets& hess) const {
  int dof[9];
  for (int n = 0; n < 3; ++n)
    for (int i = 0; i < 3; ++i) dof[3 * n + i] = 3 * tris_(f, n) + i;
  // All 81 entries, zeros included, so the sparsity pattern does not depend on the state.
  for (int j = 0; j < 9; ++j)
    for (int i = 0; i < 9; ++i) hess.emplace_back(dof[i], dof[j], H(i, j));
}

// Strain-rate damping (Baraff & Witkin 1998, sec. 4.5: d = -k_d dC/dx dC/dt with the strain
// as condition): the strain rate of a triangle is de/dt = B v (B = de/dx), and the viscous
// force  F_d = -beta A0 B^T C (B v)  is the gradient in v of the dissipation potential
// beta/2 A0 (B v)^T C (B v), so it always dissipates. dF_d/dv = -beta A0 B^T C B.
// dF_d/dx: with Fdot = [fdot1, fdot2] the velocity gradient, the rate r = B v =
// [f1.fdot1, f2.fdot2, f1.fdot2 + f2.fdot1] has dr/dx = Bdot (B with f replaced by fdot),
// and B^T sigma (sigma = C r) has the derivative (G S_sigma G^T) (x) I3 like the geometric
// stiffness, so dF_d/dx = -beta A0 [B^T C Bdot + (G S_sigma G^T) (x) I3]. Without it the
// Newton iterations of the implicit integrator converge visibly worse on a moving cloth.
void MembraneEnergy::add_strain_rate_damping(const Eigen::Ref<const Eigen::VectorXd>& x,
                                             const Eigen::Ref<const Eigen::VectorXd>& v,
                                             double beta_s, Eigen::Ref<Eigen::VectorXd> F) const {
  check_positions(x);
  if (v.size() != x.size() || F.size() != x.size())
    throw InvalidInput("membrane damping",
                       {{"v, F", std::to_string(v.size()) + ", " + std::to_string(F.size()) +
                                     " values",
                         "must have 3 * #V = " + std::to_string(x.size()) + " values"}});
  const double* xp = x.data();
  const double* vp = v.data();
  double* Fp = F.data();
  // f = -beta A B^T C e_dot with e_dot = B v (B = d e / dx, strain_jacobian), written
  // through the deformation gradient as the elastic gradient is (add_gradient): with
  // F = Ds Dm^-1 and its rate Fd = Vs Dm^-1, e_dot = [f1.fd1, f2.fd2, f1.fd2 + f2.fd1] and
  // B^T s = F S(s) Dm^-T on nodes (b, c), minus their sum on a. The same force as the 3 x 9
  // products (tested), in a third of the time (0.18 ms of a 50 x 50 force evaluation was
  // this term, more than the membrane's own gradient).
  for (int f = 0; f < num_triangles(); ++f) {
    const int a = tris_(f, 0), b = tris_(f, 1), c = tris_(f, 2);
    const Kinematics k = kinematics(xp, a, b, c, dm_inv_[f]);
    const Eigen::Map<const Eigen::Vector3d> va(vp + 3 * a), vb(vp + 3 * b), vc(vp + 3 * c);
    Mat32 Vs;
    Vs.col(0) = vb - va;
    Vs.col(1) = vc - va;
    const Mat32 Fd = Vs * dm_inv_[f];
    const auto f1 = k.F.col(0), f2 = k.F.col(1);
    const Eigen::Vector3d rate(f1.dot(Fd.col(0)), f2.dot(Fd.col(1)),
                               f1.dot(Fd.col(1)) + f2.dot(Fd.col(0)));
    const Eigen::Vector3d s = C_[panel_[f]] * rate;
    const Mat32 gbc = (-(beta_s * area_(f)) * (k.F * stress_tensor(s))) * dm_inv_[f].transpose();
    Eigen::Map<Eigen::Vector3d>(Fp + 3 * a) -= gbc.col(0) + gbc.col(1);
    Eigen::Map<Eigen::Vector3d>(Fp + 3 * b) += gbc.col(0);
    Eigen::Map<Eigen::Vector3d>(Fp + 3 * c) += gbc.col(1);
  }
}

void MembraneEnergy::add_strain_rate_damping_jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                                      double beta_s, Triplets& dFdv) const {
  check_positions(x);
  dFdv.reserve(dFdv.size() + 81 * static_cast<size_t>(num_triangles()));
  for (int f = 0; f < num_triangles(); ++f) {
    const Kinematics k = kinematics(x.data(), tris_(f, 0), tris_(f, 1), tris_(f, 2), dm_inv_[f]);
    const Mat39 B = strain_jacobian(k, shape_gradients(dm_inv_[f]));
    const ElementHessian D = -(beta_s * area_(f)) * B.transpose().lazyProduct(C_[panel_[f]] * B);
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i)
        dFdv.emplace_back(3 * tris_(f, i / 3) + i % 3, 3 * tris_(f, j / 3) + j % 3, D(i, j));
  }
}

void MembraneEnergy::add_strain_rate_damping_jacobian_x(
    const Eigen::Ref<const Eigen::VectorXd>& x, const Eigen::Ref<const Eigen::VectorXd>& v,
    double beta_s, Triplets& dFdx) const {
  check_positions(x);
  dFdx.reserve(dFdx.size() + 81 * static_cast<size_t>(num_triangles()));
  const double* vp = v.data();
  for (int f = 0; f < num_triangles(); ++f) {
    const int n3[3] = {tris_(f, 0), tris_(f, 1), tris_(f, 2)};
    const Kinematics k = kinematics(x.data(), n3[0], n3[1], n3[2], dm_inv_[f]);
    const Mat32 G = shape_gradients(dm_inv_[f]);
    const Mat39 B = strain_jacobian(k, G);
    Kinematics kd;  // velocity gradient in place of the deformation gradient
    kd.F.noalias() = Mat32::Zero();
    for (int n = 0; n < 3; ++n)
      kd.F += Eigen::Map<const Eigen::Vector3d>(vp + 3 * n3[n]) * G.row(n);
    const Mat39 Bdot = strain_jacobian(kd, G);
    Eigen::Matrix<double, 9, 1> ve;
    for (int n = 0; n < 3; ++n) ve.segment<3>(3 * n) = Eigen::Map<const Eigen::Vector3d>(vp + 3 * n3[n]);
    const Eigen::Matrix3d& C = C_[panel_[f]];
    const Eigen::Vector3d sigma = C * (B * ve);
    const double scale = -beta_s * area_(f);
    ElementHessian D;
    D.noalias() = scale * B.transpose().lazyProduct(C * Bdot);
    const Eigen::Matrix3d Kg = scale * G * stress_tensor(sigma) * G.transpose();
    for (int n = 0; n < 3; ++n)
      for (int m = 0; m < 3; ++m) D.block<3, 3>(3 * n, 3 * m).diagonal().array() += Kg(n, m);
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 9; ++i)
        dFdx.emplace_back(3 * n3[i / 3] + i % 3, 3 * n3[j / 3] + j % 3, D(i, j));
  }
}

void MembraneEnergy::element_newton_jacobians(const double* x, const double* v, int f,
                                              double beta_s, bool project_psd,
                                              ElementHessian& H, ElementHessian& Dv,
                                              ElementHessian* Dx) const {
  // The same formulas as element_hessian_unchecked, add_strain_rate_damping_jacobian and
  // add_strain_rate_damping_jacobian_x (derivations above), sharing k, G and B.
  const int n3[3] = {tris_(f, 0), tris_(f, 1), tris_(f, 2)};
  const Kinematics k = kinematics(x, n3[0], n3[1], n3[2], dm_inv_[f]);
  const Eigen::Matrix3d& C = C_[panel_[f]];
  const Mat32 G = shape_gradients(dm_inv_[f]);
  const Mat39 B = strain_jacobian(k, G);
  const double A0 = area_(f);
  const Eigen::Matrix<double, 3, 9> CB = C * B;  // C B, shared by H and Dv
  // Elastic Hessian.
  const Eigen::Vector3d s = C * k.e;
  const ElementHessian BtCB = B.transpose().lazyProduct(CB);  // coefficient-based: see project_to_psd
  H.noalias() = A0 * BtCB;
  const Eigen::Matrix3d Kg = A0 * G * newton_stress(s, project_psd) * G.transpose();
  for (int n = 0; n < 3; ++n)
    for (int m = 0; m < 3; ++m) H.block<3, 3>(3 * n, 3 * m).diagonal().array() += Kg(n, m);
  // Strain-rate damping: dF_d/dv, then dF_d/dx.
  const double scale = -beta_s * A0;
  Dv.noalias() = scale * BtCB;
  if (!Dx) return;
  Kinematics kd;  // velocity gradient in place of the deformation gradient
  kd.F.noalias() = Mat32::Zero();
  Eigen::Matrix<double, 9, 1> ve;
  for (int n = 0; n < 3; ++n) {
    const Eigen::Map<const Eigen::Vector3d> vn(v + 3 * n3[n]);
    kd.F += vn * G.row(n);
    ve.segment<3>(3 * n) = vn;
  }
  const Mat39 Bdot = strain_jacobian(kd, G);
  const Eigen::Vector3d sigma = CB * ve;
  Dx->noalias() = scale * CB.transpose().lazyProduct(Bdot);
  const Eigen::Matrix3d Kd = scale * G * stress_tensor(sigma) * G.transpose();
  for (int n = 0; n < 3; ++n)
    for (int m = 0; m < 3; ++m) Dx->block<3, 3>(3 * n, 3 * m).diagonal().array() += Kd(n, m);
}

MembraneStrains MembraneEnergy::strains(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_positions(x);
  const int nf = num_triangles();
  MembraneStrains out;
  out.green.resize(nf, 3);
  out.max_principal.resize(nf);
  double weighted = 0.0;
  out.max_strain = -std::numeric_limits<double>::infinity();
  for (int f = 0; f < nf; ++f) {
    const Kinematics k = kinematics(x.data(), tris_(f, 0), tris_(f, 1), tris_(f, 2), dm_inv_[f]);
    out.green.row(f) = k.e.transpose();
    // Larger eigenvalue of [[E11, E12], [E12, E22]], E12 = gamma12 / 2.
    const double mean = 0.5 * (k.e(0) + k.e(1));
    const double p = mean + std::hypot(0.5 * (k.e(0) - k.e(1)), 0.5 * k.e(2));
    out.max_principal(f) = p;
    out.max_strain = std::max(out.max_strain, p);
    weighted += area_(f) * p;
  }
  out.mean_strain = weighted / area_.sum();
  return out;
}

}  // namespace fabricdrape
