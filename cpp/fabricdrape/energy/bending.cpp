// Orthotropic bending energy: value, gradient and exact Hessian (see bending.hpp).
//
// Discrete second fundamental form: quadratic six-node patch (Phaal & Calladine, "A simple
//   class of finite elements for plate and shell problems", IJNME 35, 1992; Onate & Zarate,
//   "Rotation-free triangular plate and shell elements", IJNME 47, 2000, the BST patch).
//   Triangle f (corners x0, x1, x2, rest material coordinates U0..U2, barycentric l_k) and
//   the node d_i opposite each edge i in the neighbour: interpolate
//     r(U) = sum_k l_k x_k + sum_i c_i b_i(U),   b_i = l_{i+1} l_{i+2} (edge bubbles),
//   through all six nodes (d_i at its rest position unfolded into f's material frame). With
//   nhat the face normal, s_i = nhat . c_i and B_ab = nhat . d2r/dU_a dU_b = sum_i s_i G_i,
//   G_i the (constant) Hessian of b_i in Voigt form [11, 22, 2*12]. The interpolation
//   conditions read z_j = sum_i b_i(d_j) s_i, where z_j = nhat . (x_dj - x_e) is the height of
//   d_j above f's plane (x_e a corner). So kappa = G Bmat^-1 z: exact for any quadratic
//   surface on ANY mesh (hence consistent and independent of the diagonal direction).
//   Why not the mid-edge operator of Grinspun et al. 2006 with averaged normals (libshell
//   with its extra edge DOFs at 0, Chen et al. 2018)? It was implemented first and measured:
//   on a 30x30 grid bent onto a cylinder at 45 deg to the edges it is 74 % too stiff with
//   alternating diagonals and 42 % too soft with same-direction diagonals, because the
//   dihedral angle of a non-parallelogram hinge is not twice the mid-edge normal rotation;
//   libshell removes this by solving for the extra edge DOFs, which an EnergyTerm on
//   positions alone cannot. The quadratic patch gives < 0.1 % on the same tests.
//
// Heights from hinge angles: for the neighbour turned by the dihedral angle theta_j about
//   the shared edge, z_j = h_j sin(theta_j) exactly (h_j the distance of d_j from the edge
//   line). We use z_j = hbar_j * 2 g(theta_j / 2) with the REST distance hbar_j and a hinge
//   function g (below); all agree with h sin(theta) to O(theta^3 + strain * theta). The
//   membrane strain of cloth is ~1e-3 (tensile moduli ~1e8 1/m^2 above bending moduli), and
//   the rest distance makes kappa = L psi, psi_i = g(theta_i / 2), with a constant 3x3 L, so
//   the element energy A/2 kappa^T C_B kappa = 1/2 psi^T K psi (K = A L^T C_B L) and its
//   Hessian is a sum of hinge-angle terms, as in Discrete Shells (Grinspun et al. 2003).
//   In the material frame directly: U is (warp, weft), so kappa = [k11, k22, 2 k12] needs no
//   rotation; flat rest shape, B0 = 0.
//
// Hinge function g (HingeFunction). A draped fabric forms creases that a mesh resolves as
//   hinges near theta = pi. The pure height z = h sin(theta) (Phaal & Calladine) falls back
//   to 0 at a complete fold: a closed crease would cost nothing. tan (Grinspun 2006) gives
//   2 tan(85 deg) = 22.9 instead of the true turning angle 2.97 at theta = 170 deg (energy
//   x59) and diverges at pi: stiff, badly conditioned Newton steps in exactly the states that
//   draping produces. sin(theta/2) stays finite but its restoring moment cos(theta/2)
//   vanishes at pi. The default g(a) = a makes 2 g = theta, the exact turning angle of a
//   crease; the energy is theta^2-like as in Discrete Shells, the moment linear in the angle,
//   and the Hessian of psi is that of theta. All agree to O(theta^3) for smooth drapes
//   (measured: < 0.1 % apart on the cylinder tests).
//
// Boundary edges (no neighbour): a free edge. Its bubble coefficient is not fixed by any
//   node, so it is chosen to minimise the element energy (the natural boundary condition:
//   no bending moment across a free edge): with Nn the null space of the remaining rows,
//   s = (I - Nn (Nn^T Q Nn)^+ Nn^T Q) Bmat^+ z, Q = G^T C_B G. This is the position-only
//   analogue of libshell's free extra DOF on a boundary edge. It leaves an O(h) boundary
//   layer: the total cylinder energy is 2.5-4.4 % low at 30x30 nodes on 0.2 m, 0.8-1.4 % at
//   90x90, while interior triangles are exact to < 0.1 %. Singular interpolation systems
//   (six nodes on a conic) take the same pseudo-inverse route instead of dividing by zero.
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
    const Matrix3d& C = C_B_per_panel[mesh.triangle_panel()[f]];
    for (int k = 0; k < 3; ++k) el.node[k] = T(f, k);
    Eigen::Vector2d U[3];
    for (int k = 0; k < 3; ++k) U[k] << R(f, 2 * k), R(f, 2 * k + 1);
    Eigen::Matrix2d Dm;
    Dm.col(0) = U[1] - U[0];
    Dm.col(1) = U[2] - U[0];
    const Eigen::Matrix2d Mi = Dm.inverse();
    // Gradients of the barycentric coordinates in the material frame, 1/m.
    Eigen::Vector2d gl[3];
    gl[1] = Mi.row(0).transpose();
    gl[2] = Mi.row(1).transpose();
    gl[0] = -gl[1] - gl[2];
    // G column i: Voigt [H11, H22, 2 H12] of the Hessian of bubble b_i = l_{i+1} l_{i+2}.
    Matrix3d G;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2d& p = gl[(i + 1) % 3];
      const Eigen::Vector2d& q = gl[(i + 2) % 3];
      const Eigen::Matrix2d H = p * q.transpose() + q * p.transpose();
      G.col(i) << H(0, 0), H(1, 1), 2.0 * H(0, 1);
    }
    // Rows of the interpolation system for the existing neighbours: the opposite node d_i,
    // unfolded isometrically into f's material frame from the neighbour's own rest corners
    // (so seams between panels work too), gives b_k(d_i) and the rest altitude of d_i.
    Eigen::Matrix<double, 3, 3> Brow;
    double hbar[3] = {0, 0, 0};
    int rows[3], m = 0;
    for (int i = 0; i < 3; ++i) {
      el.node[3 + i] = -1;
      const int g = N(f, i);
      if (g < 0) continue;
      const int a = T(f, (i + 1) % 3), b = T(f, (i + 2) % 3);
      Eigen::Vector2d ga = Eigen::Vector2d::Zero(), gb = ga, gd = ga;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2d Ug(R(g, 2 * k), R(g, 2 * k + 1));
        if (T(g, k) == a) ga = Ug;
        else if (T(g, k) == b) gb = Ug;
        else {
          gd = Ug;
          el.node[3 + i] = T(g, k);
        }
      }
      const Eigen::Vector2d eg = gb - ga, rel = gd - ga;
      const double le2 = eg.squaredNorm();
      const double along = rel.dot(eg) / le2;                          // fraction along a->b
      const double across = (eg.x() * rel.y() - eg.y() * rel.x()) / std::sqrt(le2);  // < 0
      const Eigen::Vector2d Ua = U[(i + 1) % 3], Ub = U[(i + 2) % 3];
      const Eigen::Vector2d ef = (Ub - Ua), left = Eigen::Vector2d(-ef.y(), ef.x()).normalized();
      const Eigen::Vector2d Ud = Ua + along * ef + across * left;
      Eigen::Vector3d lam;
      lam.tail<2>() = Mi * (Ud - U[0]);
      lam(0) = 1.0 - lam(1) - lam(2);
      for (int k = 0; k < 3; ++k) Brow(m, k) = lam((k + 1) % 3) * lam((k + 2) % 3);
      hbar[i] = std::abs(across);
      rows[m++] = i;
    }
    // s (normal components of the bubble coefficients) from the m existing heights z:
    // interior (m = 3): s = B^-1 z. Free edges (m < 3): the undetermined modes minimise the
    // element energy 1/2 s^T G^T C G s (natural boundary condition of a free edge, no
    // moment across it): s = (I - Nn (Nn^T Q Nn)^+ Nn^T Q) B^+ z, Nn the null space of B.
    Eigen::Matrix3d S3 = Eigen::Matrix3d::Zero();  // s = S3 * z (z indexed by edge)
    if (m > 0) {
      const Eigen::MatrixXd Bm = Brow.topRows(m);
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(Bm, Eigen::ComputeFullU | Eigen::ComputeFullV);
      const Eigen::VectorXd sv = svd.singularValues();
      int rank = 0;
      for (int k = 0; k < sv.size(); ++k) rank += sv(k) > 1e-10 * sv(0);
      Eigen::MatrixXd P = Eigen::MatrixXd::Zero(3, m);  // pseudo-inverse of Bm
      for (int k = 0; k < rank; ++k)
        P += svd.matrixV().col(k) * svd.matrixU().col(k).transpose() / sv(k);
      Eigen::MatrixXd S = P;
      if (rank < 3) {
        const Eigen::MatrixXd Nn = svd.matrixV().rightCols(3 - rank);
        const Eigen::Matrix3d Q = G.transpose() * C * G;
        const Eigen::MatrixXd NQN = Nn.transpose() * Q * Nn;
        const Eigen::MatrixXd NQNp = NQN.completeOrthogonalDecomposition().pseudoInverse();
        S = (Eigen::Matrix3d::Identity() - Nn * NQNp * Nn.transpose() * Q) * P;
      }
      for (int r = 0; r < m; ++r) S3.col(rows[r]) = S.col(r);
    }
    // z_i = hbar_i * 2 g(theta_i / 2) = 2 hbar_i psi_i.
    for (int i = 0; i < 3; ++i) S3.col(i) *= 2.0 * hbar[i];
    el.L = G * S3;
    el.K = mesh.rest_area_m2()(f) * el.L.transpose() * C * el.L;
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
