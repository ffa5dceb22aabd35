// Orthotropic bending energy: value, gradient and exact Hessian (see bending.hpp).
//
// Discrete second fundamental form (Grinspun, Gingold, Reisman & Zorin 2006, sec. 4 "mid-edge
// normals"; barycentric form of Chen et al. 2018 eq. 4 and libshell's
// MidedgeAngle*Formulation):
//   Let triangle f have corners x0, x1, x2, edge i opposite corner i, and n_i the normal at
//   the midpoint of edge i. Interpolating n linearly so that it equals n_i at the midpoints
//   gives n(x_j) = (n_0 + n_1 + n_2) - 2 n_j, hence along e_a = x_a - x0 (a = 1, 2)
//     II(e_a, e_b) = -dn(e_a) . e_b = 2 (n_a - n_0) . e_b.
//   The mid-edge normal is the face normal nhat turned about edge i towards the neighbour,
//   by half the dihedral angle theta_i: n_i = nhat - g(theta_i / 2) t_i (t_i the in-plane
//   outward unit normal of edge i; g = sin for a unit normal, tan for Grinspun's normal with
//   unit nhat-component). Since t_i . (x_j - x_k) = h_i (altitude of corner i) or 0, the form
//   in the barycentric basis is
//     II = [[phi0 + phi1, phi0], [phi0, phi0 + phi2]],   phi_i = 2 h_i g(theta_i / 2).
//   theta_i > 0 when the neighbour folds towards +nhat, so II > 0 for a surface bending
//   towards its normal.
//   In the material frame (warp u1, weft u2): with Dm = [U1 - U0, U2 - U0] the rest corner
//   edges, d(bary)/dU = Dm^-1 and B = Dm^-T II Dm^-1; kappa = [B11, B22, 2 B12] (flat rest:
//   B0 = 0). kappa is linear in psi_i = g(theta_i / 2): kappa = L psi, so the element energy
//   A/2 kappa^T C_B kappa = 1/2 psi^T K psi with K = A L^T C_B L a constant 3x3 matrix.
//
// Altitudes: h_i is the REST altitude (2 A / |rest edge i|), not the current one as in
//   libshell. The difference is O(membrane strain), about 1e-3 for cloth whose tensile
//   moduli exceed its bending moduli by ~1e8 (1/m^2), and it makes phi depend on the hinge
//   angles only, as in Discrete Shells (Grinspun et al. 2003), which keeps the Hessian a sum
//   of hinge terms.
//
// Hinge function g (HingeFunction). A draped fabric forms creases that a mesh resolves as
//   hinges near theta = pi. tan (Grinspun 2006) gives 2 tan(85 deg) = 22.9 instead of the true
//   turning angle 2.97 at theta = 170 deg (energy x59) and diverges at pi: stiff, badly
//   conditioned Newton steps in exactly the states that draping produces. sin (unit normals)
//   stays finite but the restoring moment cos(theta/2) vanishes at pi, so a crease offers no
//   resistance to closing and the energy is concave there. The default g(a) = a makes phi_i /
//   (2 h_i) = theta_i / 2, the exact integrated curvature (turning angle) of a crease; energy
//   is theta^2-like as in Discrete Shells, the moment is linear in the angle, and the Hessian of
//   psi is just that of theta. All three agree to O(theta^3) for smooth drapes. libshell has
//   this variant as MidedgeAngleThetaFormulation.
//
// Boundary edges: no neighbour, so the mid-edge normal equals the face normal
//   (theta_i = 0, psi_i = 0), as libshell does for boundary edges with its extra edge DOFs
//   at zero. The edge then contributes no curvature; a boundary triangle sees only the
//   curvature across its interior edges (slightly softer along a free edge).
//
// Dihedral angle and its derivatives: theta = atan2(y, x) with x = n1 . n2,
//   y = (n1 x n2) . e / |e|, n1 = (b - a) x (c - a), n2 = (a - b) x (d - b), e = a - b, for the
//   hinge a-b with own opposite corner c and neighbour's opposite node d; the Hessian is the
//   chain rule through (n1, n2, e), the same route as libshell's angle() and edgeTheta(),
//   derived here from scratch (the second derivatives of n1, n2 are the constant bilinear
//   cross-product terms). Equivalent to the closed forms of Tamstorf & Grinspun 2013.
#include "fabricdrape/energy/bending.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <sstream>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat9x12 = Eigen::Matrix<double, 9, 12>;

Matrix3d cross_matrix(const Vector3d& v) {  // [v]x w = v x w
  Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// Signed dihedral angle of hinge (a, b; c, d), in (-pi, pi], positive when d lies on the
// side of the normal (b - a) x (c - a). Optional gradient and Hessian with respect to
// (a, b, c, d). Returns false (and leaves outputs untouched) if a triangle is collapsed.
bool hinge_angle(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d,
                 double* theta, Vec12* grad, Mat12* hess) {
  const Vector3d n1 = (b - a).cross(c - a);
  const Vector3d n2 = (a - b).cross(d - b);
  const Vector3d e = a - b;
  const double le = e.norm();
  const double x = n1.dot(n2);
  const Vector3d n12 = n1.cross(n2);
  if (!(le > 0.0)) return false;
  const Vector3d eh = e / le;
  const double y = n12.dot(eh);
  const double r2 = x * x + y * y;  // = |n1|^2 |n2|^2 on the constraint manifold
  const double scale = n1.squaredNorm() * n2.squaredNorm();
  // Collapsed triangle (zero area) or non-finite input: the angle is undefined.
  if (!(r2 > 1e-30 * (le * le * le * le * le * le * le * le)) || !(scale > 0.0) ||
      !std::isfinite(r2))
    return false;
  *theta = std::atan2(y, x);
  if (!grad) return true;

  // First derivatives of x and y with respect to w = (n1, n2, e).
  Vec9 gx, gy;
  gx << n2, n1, Vector3d::Zero();
  const Matrix3d P = Matrix3d::Identity() - eh * eh.transpose();
  gy << n2.cross(eh), eh.cross(n1), P * n12 / le;
  const Vec9 gw = (x * gy - y * gx) / r2;  // d theta / dw

  // Jacobian of w with respect to q = (a, b, c, d).
  Mat9x12 J = Mat9x12::Zero();
  J.block<3, 3>(0, 0) = cross_matrix(c - b);
  J.block<3, 3>(0, 3) = -cross_matrix(c - a);
  J.block<3, 3>(0, 6) = cross_matrix(b - a);
  J.block<3, 3>(3, 0) = -cross_matrix(d - b);
  J.block<3, 3>(3, 3) = cross_matrix(d - a);
  J.block<3, 3>(3, 9) = cross_matrix(a - b);
  J.block<3, 3>(6, 0) = Matrix3d::Identity();
  J.block<3, 3>(6, 3) = -Matrix3d::Identity();
  *grad = J.transpose() * gw;
  if (!hess) return true;

  // Second derivatives of x and y with respect to w.
  Mat9 Hx = Mat9::Zero();
  Hx.block<3, 3>(0, 3) = Matrix3d::Identity();
  Hx.block<3, 3>(3, 0) = Matrix3d::Identity();
  Mat9 Hy = Mat9::Zero();
  const Matrix3d Ce = cross_matrix(eh);
  Hy.block<3, 3>(0, 3) = -Ce;  // d(n2 x eh)/dn2
  Hy.block<3, 3>(3, 0) = Ce;
  const Matrix3d B13 = cross_matrix(n2) * P / le;  // d(n2 x eh)/de
  const Matrix3d B23 = -cross_matrix(n1) * P / le;  // d(eh x n1)/de
  Hy.block<3, 3>(0, 6) = B13;
  Hy.block<3, 3>(6, 0) = B13.transpose();
  Hy.block<3, 3>(3, 6) = B23;
  Hy.block<3, 3>(6, 3) = B23.transpose();
  const double ce = n12.dot(eh);  // Hessian of (c . e/|e|) in e
  Hy.block<3, 3>(6, 6) = (-n12 * eh.transpose() - eh * n12.transpose() -
                          ce * Matrix3d::Identity() + 3.0 * ce * eh * eh.transpose()) /
                         (le * le);
  // Hessian of atan2(y, x), written symmetric:
  //   (x Hy - y Hx)/r2 - [2xy (gy gy^T - gx gx^T) + (x^2 - y^2)(gy gx^T + gx gy^T)] / r2^2.
  const Mat9 gyx = gy * gx.transpose();
  const Mat9 Hw = (x * Hy - y * Hx) / r2 -
                  (2.0 * x * y * (gy * gy.transpose() - gx * gx.transpose()) +
                   (x * x - y * y) * (gyx + gyx.transpose())) /
                      (r2 * r2);
  *hess = J.transpose() * Hw * J;
  // Plus d theta/dn . d2n/dq2: n1 = (b - a) x (c - a) and n2 = (a - b) x (d - b) are bilinear;
  // lambda . (du x dv) = -du^T [lambda]x dv gives these constant blocks (a=0, b=1, c=2, d=3).
  const Matrix3d L1 = cross_matrix(gw.segment<3>(0));
  const Matrix3d L2 = cross_matrix(gw.segment<3>(3));
  auto blk = [&](int i, int j) { return hess->block<3, 3>(3 * i, 3 * j); };
  blk(1, 2) -= L1;
  blk(2, 1) += L1;
  blk(1, 0) += L1;
  blk(0, 1) -= L1;
  blk(0, 2) += L1;
  blk(2, 0) -= L1;
  blk(0, 3) -= L2;
  blk(3, 0) += L2;
  blk(0, 1) += L2;
  blk(1, 0) -= L2;
  blk(1, 3) += L2;
  blk(3, 1) -= L2;
  return true;
}

// g(a), g'(a), g''(a) of the hinge function.
void hinge_g(HingeFunction h, double a, double* g, double* g1, double* g2) {
  switch (h) {
    case HingeFunction::kAngle:
      *g = a, *g1 = 1.0, *g2 = 0.0;
      return;
    case HingeFunction::kSin:
      *g = std::sin(a), *g1 = std::cos(a), *g2 = -std::sin(a);
      return;
    case HingeFunction::kTan: {
      const double t = std::tan(a), s = 1.0 + t * t;
      *g = t, *g1 = s, *g2 = 2.0 * t * s;
      return;
    }
  }
}

}  // namespace

BendingEnergy::BendingEnergy(const ClothMesh& mesh, std::vector<Eigen::Matrix3d> C_B_per_panel,
                             HingeFunction hinge)
    : num_nodes_(mesh.num_nodes()), hinge_(hinge) {
  ViolationList v("bending energy");
  const size_t np = mesh.panels().size();
  if (C_B_per_panel.size() != np)
    v.add("C_B_per_panel", std::to_string(C_B_per_panel.size()) + " tensors",
          "must have one bending tensor per panel (" + std::to_string(np) + ")");
  for (size_t p = 0; p < C_B_per_panel.size(); ++p) {
    const Matrix3d& C = C_B_per_panel[p];
    const std::string field = "C_B_per_panel[" + std::to_string(p) + "]";
    if (!C.allFinite()) {
      v.add(field, "non-finite entries", "must be finite, N*m");
      continue;
    }
    const double asym = (C - C.transpose()).norm(), size = C.norm();
    if (asym > 1e-12 * size) {
      v.add(field, "asymmetry " + format_number(asym) + " N*m", "must be symmetric");
      continue;
    }
    const double lmin = Eigen::SelfAdjointEigenSolver<Matrix3d>(C).eigenvalues()(0);
    if (lmin < -1e-12 * size)
      v.add(field, "smallest eigenvalue " + format_number(lmin) + " N*m",
            "must be positive semi-definite");
  }
  v.throw_if_any();

  const int nf = mesh.num_triangles();
  elements_.resize(nf);
  const auto& T = mesh.triangles();
  const auto& R = mesh.rest_material_m();
  const auto& N = mesh.triangle_neighbors();
  for (int f = 0; f < nf; ++f) {
    Element& el = elements_[f];
    for (int k = 0; k < 3; ++k) el.node[k] = T(f, k);
    for (int i = 0; i < 3; ++i) {
      el.node[3 + i] = -1;
      const int g = N(f, i);
      if (g < 0) continue;
      const int a = T(f, (i + 1) % 3), b = T(f, (i + 2) % 3);
      for (int k = 0; k < 3; ++k)
        if (T(g, k) != a && T(g, k) != b) el.node[3 + i] = T(g, k);
    }
    Eigen::Vector2d U[3];
    for (int k = 0; k < 3; ++k) U[k] << R(f, 2 * k), R(f, 2 * k + 1);
    Eigen::Matrix2d Dm;
    Dm.col(0) = U[1] - U[0];
    Dm.col(1) = U[2] - U[0];
    const Eigen::Matrix2d Mi = Dm.inverse();
    const double A = mesh.rest_area_m2()(f);
    for (int i = 0; i < 3; ++i) {
      // Unit phi_i in the barycentric form: phi0 -> [[1,1],[1,1]], phi1 -> [[1,0],[0,0]],
      // phi2 -> [[0,0],[0,1]].
      Eigen::Matrix2d Phi = Eigen::Matrix2d::Zero();
      if (i == 0) Phi.setOnes();
      if (i == 1) Phi(0, 0) = 1.0;
      if (i == 2) Phi(1, 1) = 1.0;
      const Eigen::Matrix2d Bm = Mi.transpose() * Phi * Mi;
      const double h = 2.0 * A / (U[(i + 2) % 3] - U[(i + 1) % 3]).norm();  // rest altitude
      el.L.col(i) << Bm(0, 0), Bm(1, 1), 2.0 * Bm(0, 1);
      el.L.col(i) *= 2.0 * h;  // phi_i = 2 h_i psi_i
      if (el.node[3 + i] < 0) el.L.col(i).setZero();  // boundary edge: no curvature term
    }
    el.K = A * el.L.transpose() * C_B_per_panel[mesh.triangle_panel()[f]] * el.L;
  }
}

void BendingEnergy::check_x(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != 3 * num_nodes_)
    throw InvalidInput("bending energy",
                       {Violation{"x", std::to_string(x.size()) + " entries",
                                  "must have 3 * #V = " + std::to_string(3 * num_nodes_)}});
}

void BendingEnergy::element_psi(const Element& el, int f, const double* x, Eigen::Vector3d& psi,
                                Eigen::Matrix<double, 18, 3>* dpsi, Mat18* hess) const {
  double dps[3] = {0, 0, 0}, d2ps[3] = {0, 0, 0};
  Vec12 grads[3];
  Mat12 hesss[3];
  int slots[3][4];
  bool active[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    psi(i) = 0.0;
    if (el.node[3 + i] < 0) continue;
    active[i] = true;
    const int s[4] = {(i + 1) % 3, (i + 2) % 3, i, 3 + i};  // a, b, c, d local slots
    Vector3d p[4];
    for (int k = 0; k < 4; ++k) {
      slots[i][k] = s[k];
      p[k] = Eigen::Map<const Vector3d>(x + 3 * el.node[s[k]]);
    }
    double theta = 0.0;
    if (!hinge_angle(p[0], p[1], p[2], p[3], &theta, dpsi ? &grads[i] : nullptr,
                     hess ? &hesss[i] : nullptr)) {
      std::ostringstream os;
      os << "bending energy: triangle " << f << " or its neighbour across edge " << i
         << " is collapsed (zero area) or not finite at the current positions; the hinge "
            "angle is undefined";
      throw SimulationError(os.str());
    }
    double g = 0.0, g1 = 0.0, g2 = 0.0;
    hinge_g(hinge_, 0.5 * theta, &g, &g1, &g2);
    if (!std::isfinite(g)) {
      std::ostringstream os;
      os << "bending energy: hinge function of triangle " << f << ", edge " << i
         << " is infinite at dihedral angle " << theta << " rad (tan hinge at pi)";
      throw SimulationError(os.str());
    }
    psi(i) = g;
    dps[i] = 0.5 * g1;   // d psi / d theta
    d2ps[i] = 0.25 * g2;  // d2 psi / d theta2
  }
  if (!dpsi) return;
  dpsi->setZero();
  for (int i = 0; i < 3; ++i) {
    if (!active[i]) continue;
    for (int k = 0; k < 4; ++k)
      dpsi->block<3, 1>(3 * slots[i][k], i) = dps[i] * grads[i].segment<3>(3 * k);
  }
  if (!hess) return;
  // d2/dx2 (1/2 psi^T K psi) = dpsi K dpsi^T + sum_i (K psi)_i d2psi_i,
  // d2psi_i = d2ps_i grad theta_i grad theta_i^T + dps_i hess theta_i.
  *hess = (*dpsi) * el.K * dpsi->transpose();
  const Eigen::Vector3d m = el.K * psi;
  for (int i = 0; i < 3; ++i) {
    if (!active[i]) continue;
    const double w1 = m(i) * dps[i], w2 = m(i) * d2ps[i];
    for (int k = 0; k < 4; ++k)
      for (int l = 0; l < 4; ++l)
        hess->block<3, 3>(3 * slots[i][k], 3 * slots[i][l]) +=
            w1 * hesss[i].block<3, 3>(3 * k, 3 * l) +
            w2 * grads[i].segment<3>(3 * k) * grads[i].segment<3>(3 * l).transpose();
  }
}

double BendingEnergy::value(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_x(x);
  double E = 0.0;
  Eigen::Vector3d psi;
  for (size_t f = 0; f < elements_.size(); ++f) {
    const Element& el = elements_[f];
    element_psi(el, static_cast<int>(f), x.data(), psi, nullptr, nullptr);
    E += 0.5 * psi.dot(el.K * psi);
  }
  return E;
}

void BendingEnergy::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 Eigen::Ref<Eigen::VectorXd> grad) const {
  check_x(x);
  if (grad.size() != x.size())
    throw InvalidInput("bending energy", {Violation{"grad", std::to_string(grad.size()) + " entries",
                                                    "must match x (" + std::to_string(x.size()) + ")"}});
  Eigen::Vector3d psi;
  Eigen::Matrix<double, 18, 3> dpsi;
  for (size_t f = 0; f < elements_.size(); ++f) {
    const Element& el = elements_[f];
    element_psi(el, static_cast<int>(f), x.data(), psi, &dpsi, nullptr);
    const Vec18 g = dpsi * (el.K * psi);
    for (int s = 0; s < 6; ++s)
      if (el.node[s] >= 0) grad.segment<3>(3 * el.node[s]) += g.segment<3>(3 * s);
  }
}

void BendingEnergy::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                                bool project_psd) const {
  check_x(x);
  Eigen::Vector3d psi;
  Eigen::Matrix<double, 18, 3> dpsi;
  Mat18 H;
  Eigen::SelfAdjointEigenSolver<Mat18> eig;
  hess.reserve(hess.size() + elements_.size() * 18 * 18);
  for (size_t f = 0; f < elements_.size(); ++f) {
    const Element& el = elements_[f];
    element_psi(el, static_cast<int>(f), x.data(), psi, &dpsi, &H);
    if (project_psd) {
      eig.compute(H);
      const Eigen::Matrix<double, 18, 1> lam = eig.eigenvalues().cwiseMax(0.0);
      H = eig.eigenvectors() * lam.asDiagonal() * eig.eigenvectors().transpose();
    }
    for (int s = 0; s < 6; ++s) {
      if (el.node[s] < 0) continue;
      for (int t = 0; t < 6; ++t) {
        if (el.node[t] < 0) continue;
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j)
            hess.emplace_back(3 * el.node[s] + i, 3 * el.node[t] + j, H(3 * s + i, 3 * t + j));
      }
    }
  }
}

Eigen::MatrixX3d BendingEnergy::curvatures(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_x(x);
  Eigen::MatrixX3d k(elements_.size(), 3);
  Eigen::Vector3d psi;
  for (size_t f = 0; f < elements_.size(); ++f) {
    element_psi(elements_[f], static_cast<int>(f), x.data(), psi, nullptr, nullptr);
    k.row(f) = (elements_[f].L * psi).transpose();
  }
  return k;
}

}  // namespace fabricdrape
