// Orthotropic bending energy: value, gradient and exact Hessian (see bending.hpp).
//
// THE DEFECT THIS REPLACES. The previous operator took kappa_f straight from the six-node
//   quadratic patch of triangle f (Phaal & Calladine, "A simple class of finite elements for
//   plate and shell problems", IJNME 35, 1992): exact for quadratic surfaces on any mesh,
//   yet on make_rectangle's alternating-diagonal mesh a free strip in pure bending came out
//   2.7x too soft. Diagnosis (flat-state Hessian, 13 x 13 nodes, outer two rings held on
//   z = x^2/2): the quadratic field is NOT an equilibrium of the discrete energy (interior
//   nodal forces 25 % of the element force scale; 0 on the same-diagonal mesh), and letting
//   the interior relax lowers the energy by 33 % (y^2/2: 23 %; xy: 0 %). The relaxed
//   fluctuation is a 2-periodic (2 x 2 quad cell) pattern carrying an alternating-sign twist
//   in the triangles: a homogenisation mode. Its cause: the patch curvature is not
//   conservative, sum_f A_f kappa_f(w) != boundary terms for a periodic w, so a grid-scale
//   fluctuation couples linearly to the smooth curvature and relaxes it. A same-diagonal
//   mesh has one node per periodic cell, hence no fluctuation and no defect.
//
// THE OPERATOR. Divergence theorem over triangle f (the BST of Onate & Zarate,
//   "Rotation-free triangular plate and shell elements", IJNME 47, 2000, curvature as a line
//   integral of mid-side gradients):
//     kappa_f = 1/A_f sum_{i=0..2} l_i sigma_i nu_i nu_i^T      (Voigt [11, 22, 2*12]),
//   nu_i the outward unit normal of edge i in f's material frame, l_i its rest length and
//   sigma_i the outward normal slope of the surface at the edge midpoint, measured from f's
//   plane (the tangential slope at the midpoint is 0 for anything that vanishes at both edge
//   ends). The midpoint slope is single-valued per edge: with Q_f, Q_g the six-node quadratic
//   patches of f and of its neighbour g across edge i (each relative to its own plane),
//     sigma_i^f = 1/2 [ a_f,i + 2 psi_i - a_g,j ],   sigma_j^g = 1/2 [ a_g,j + 2 psi_i - a_f,i ],
//   a_f,i = nu_i . grad Q_f(m_i) the patch's outward slope at the midpoint, 2 psi_i the tilt
//   of g's plane (= theta_i for the default hinge function). Taking the mid-side gradient
//   from the quadratic patch follows the EBST (Flores & Onate, "Improvements in the membrane
//   behaviour of the three node rotation-free BST shell triangle using an assumed strain
//   approach", CMAME 194, 2005); averaging the two patches' values is this file's choice,
//   and gives both properties the old operator lacked or had:
//   (1) exact for every quadratic surface w on any mesh: Q_f = Q_g = w, so
//       sigma^f = d/dnu (w - I_f w)(m_i) and kappa_f = 1/A_f oint grad(w - I_f w) nu^T =
//       Hess w (midpoint rule exact for the linear integrand; I_f the linear interpolant);
//   (2) conservative: sigma^f + sigma^g = 2 psi_i, so sum_f A_f kappa_f = sum_e l_e theta_e
//       nu_e nu_e^T (+ free edges) = the distributional Hessian, which vanishes for every
//       compactly supported or periodic fluctuation: the quadratic field is an exact discrete
//       equilibrium and no fluctuation can relax it (tested: BendingEnergy.Quadratic...).
//   The averaged mid-edge operator (a = 0, sigma = theta/2) is (2) without (1): on the
//   alternating mesh it was measured 74 % too stiff at 45 deg; the patch alone is (1)
//   without (2). The price is the stencil: kappa_f involves the 3 hinges of f and the 2 other
//   hinges of each neighbour (9 hinges, 12 nodes), kappa_f = L_f psi, L_f constant 3 x 9.
//
// Patch Q_f (unchanged from the previous version): r(U) = sum_k l_k x_k + sum_i c_i b_i(U),
//   b_i = l_{i+1} l_{i+2}, through f's corners and the three nodes d_j opposite its edges (at
//   their rest positions unfolded into f's frame). With s_i the normal bubble coefficients,
//   the interpolation conditions read z_j = sum_i b_i(d_j) s_i, z_j the height of d_j above
//   f's plane, so s = Bmat^-1 z. Only scalars (midpoint slopes, hinge tilts) pass between
//   neighbours, so panels with different material frames meet without any rotation.
//
// Heights from hinge angles: for the neighbour turned by the dihedral angle theta_j about
//   the shared edge, z_j = h_j sin(theta_j) exactly (h_j the distance of d_j from the edge
//   line). We use z_j = hbar_j * 2 g(theta_j / 2) with the REST distance hbar_j and a hinge
//   function g (below); all agree with h sin(theta) to O(theta^3 + strain * theta). The
//   membrane strain of cloth is ~1e-3, and the rest distance makes kappa = L psi, psi_e =
//   g(theta_e / 2), with constant L, so the element energy A/2 kappa^T C_B kappa =
//   1/2 psi^T K psi (K = A L^T C_B L) and its Hessian is a sum of hinge-angle terms, as in
//   Discrete Shells (Grinspun et al. 2003). In the material frame directly: U is (warp,
//   weft), so kappa = [k11, k22, 2 k12] needs no rotation; flat rest shape, B0 = 0.
//
// Hinge function g (HingeFunction). A draped fabric forms creases that a mesh resolves as
//   hinges near theta = pi. The pure height z = h sin(theta) (Phaal & Calladine) falls back
//   to 0 at a complete fold: a closed crease would cost nothing. tan (Grinspun 2006) gives
//   2 tan(85 deg) = 22.9 instead of the true turning angle 2.97 at theta = 170 deg (energy
//   x59) and diverges at pi. sin(theta/2) stays finite but its restoring moment cos(theta/2)
//   vanishes at pi. The default g(a) = a makes 2 g = theta, the exact turning angle of a
//   crease; the energy is theta^2-like as in Discrete Shells, the moment linear in the angle.
//
// Free edges (no neighbour). (i) In a patch Q_f the bubble coefficient of a free edge is
//   fixed by no node; it is chosen to minimise 1/2 s^T G^T C_B G s (G: bubble Hessians), with
//   Nn the null space of the remaining rows: s = (I - Nn (Nn^T Q Nn)^+ Nn^T Q) Bmat^+ z,
//   Q = G^T C_B G. (ii) In kappa_f the slope sigma across a free edge is free; it is chosen
//   to minimise the element energy, kappa_f = (I - V (V^T C_B V)^+ V^T C_B) kappa_0 with V
//   the columns l_i/A_f nu_i nu_i^T of the free edges: this is exactly the natural boundary
//   condition of a free edge, zero normal moment M_nn = (C_B kappa) . nu nu^T = 0. Both leave
//   an O(h) boundary layer in a prescribed-shape test (the cylinder totals below), none in
//   the free strip under end moments, whose free edges carry M_nn = 0.
//
// Dihedral angle and its derivatives: theta = atan2(y, x) with x = n1 . n2,
//   y = (n1 x n2) . e / |e|, n1 = (b - a) x (c - a), n2 = (a - b) x (d - b), e = a - b, for the
//   hinge a-b with opposite corners c and d; the Hessian is the chain rule through
//   (n1, n2, e), the same route as libshell's angle() and edgeTheta(), derived here from
//   scratch. Equivalent to the closed forms of Tamstorf & Grinspun 2013. The angle is
//   symmetric in the two triangles (swapping (a, c) with (b, d) leaves x and y unchanged), so
//   each hinge is evaluated once per call.
//
// Hessian. E = sum_f 1/2 psi_f^T K_f psi_f gives
//   d2E/dx2 = sum_f J_f K_f J_f^T + sum_e m_e d2 psi_e/dx2,  m_e = sum_f (K_f psi_f)_e,
//   J_f the 36 x 9 Jacobian of the element's hinges. The second sum is added to the block of
//   the hinge's first triangle (its four nodes lie in that stencil). The element blocks are
//   summed into a fixed 3x3-block pattern and emitted once per node pair. project_psd keeps
//   the first sum only (Gauss-Newton, PSD since every K_f >= 0): no eigen-decomposition.
//
// Memory layout. The element data are split by the passes that read them (bending.hpp):
// the curvature map L and A C_B with the hinge indices (336 bytes per element) apart from
// the stencil and the Hessian's block positions. In one 1,120-byte struct, every value or
// gradient pass touched scattered lines of all 4,802 elements of a 50 x 50 cloth (5.4 MB).
// Measured on that cloth, crumpled, one process: value 0.59 -> 0.44 ms, gradient 0.69 ->
// 0.53 ms; in Example 1 the Newton node blocks got slower (3,129 -> 5,179 perf samples)
// until the block positions (576 bytes per element, read only by add_hessian) left the
// stencil struct too (2,883 samples).
#include "fabricdrape/common/small_matrix.hpp"
#include "fabricdrape/energy/bending.hpp"

#include <Eigen/Dense>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/common/fast_atan2.hpp"
#include "fabricdrape/energy/hinge_batch.hpp"

namespace fabricdrape {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Vec9b = Eigen::Matrix<double, 9, 1>;
using Mat9x12 = Eigen::Matrix<double, 9, 12>;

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
  *theta = fast_atan2(y, x);  // within 2 ulp of std::atan2 (fast_atan2.hpp)
  if (!grad) return true;

  // Gradient in closed form (Bridson, Marino & Fedkiw 2003, "Simulation of clothing with
  // folds and wrinkles", sec. 4.1, the bending modes u1..u4): a wing vertex moves the angle
  // by its displacement along its triangle's normal over its distance |n|/|e| from the
  // hinge, and the hinge vertices take the opposite share split by where the wing vertices
  // project onto the edge:
  //   dtheta/dc = |e| n1/|n1|^2,  dtheta/dd = |e| n2/|n2|^2  (with this file's n1, n2),
  //   dtheta/da = -(1 - alpha_c) dtheta/dc - (1 - alpha_d) dtheta/dd,  dtheta/db = -dc - dd - da,
  // with alpha_p = (p - a).(b - a)/|b - a|^2. Measured on Example 1: the chain rule through
  // the 9 x 12 Jacobian below was 8-10 % of a whole run. Equal to it to rounding (the
  // finite-difference tests of BendingEnergy check both).
  const Vector3d gc = le / n1.squaredNorm() * n1;
  const Vector3d gd = le / n2.squaredNorm() * n2;
  const double alpha_c = (c - a).dot(-e) / (le * le), alpha_d = (d - a).dot(-e) / (le * le);
  const Vector3d ga = -(1.0 - alpha_c) * gc - (1.0 - alpha_d) * gd;
  grad->segment<3>(0) = ga;
  grad->segment<3>(3) = -gc - gd - ga;
  grad->segment<3>(6) = gc;
  grad->segment<3>(9) = gd;
  if (!hess) return true;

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
    : num_nodes_(mesh.num_nodes()), hinge_(hinge), batch_(detail::hinge_batch_available()) {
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
  const auto& T = mesh.triangles();
  const auto& R = mesh.rest_material_m();
  const auto& N = mesh.triangle_neighbors();
  const auto& TE = mesh.triangle_edges();

  // Hinges: one per interior edge, oriented from its first triangle (the "owner").
  hinges_.assign(mesh.num_edges(), Hinge{{-1, -1, -1, -1}, {-1, -1}});
  for (int f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) {
      const int g = N(f, i);
      Hinge& h = hinges_[TE(f, i)];
      if (g < 0 || h.node[0] >= 0) continue;
      h.node[0] = T(f, (i + 1) % 3);
      h.node[1] = T(f, (i + 2) % 3);
      h.node[2] = T(f, i);
      for (int k = 0; k < 3; ++k)
        if (T(g, k) != h.node[0] && T(g, k) != h.node[1]) h.node[3] = T(g, k);
      h.tri[0] = f;
      h.tri[1] = g;
      interior_.push_back(TE(f, i));
    }

  // Pass 1, per triangle: patch map S3 (psi of its own edges -> bubble coefficients s),
  // midpoint slopes a = M psi (M = Rslope S3), edge columns v_i = l_i / A nu_i nu_i^T.
  std::vector<Matrix3d> Mslope(nf), Vcol(nf);
  for (int f = 0; f < nf; ++f) {
    const Matrix3d& C = C_B_per_panel[mesh.triangle_panel()[f]];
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
      const int g = N(f, i);
      if (g < 0) continue;
      const int a = T(f, (i + 1) % 3), b = T(f, (i + 2) % 3);
      Eigen::Vector2d ga = Eigen::Vector2d::Zero(), gb = ga, gd = ga;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector2d Ug(R(g, 2 * k), R(g, 2 * k + 1));
        if (T(g, k) == a) ga = Ug;
        else if (T(g, k) == b) gb = Ug;
        else gd = Ug;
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
    Matrix3d S3 = Matrix3d::Zero();  // s = S3 * z (z indexed by edge)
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
        const Matrix3d Q = G.transpose() * C * G;
        const Eigen::MatrixXd NQN = Nn.transpose() * Q * Nn;
        const Eigen::MatrixXd NQNp = NQN.completeOrthogonalDecomposition().pseudoInverse();
        S = (Matrix3d::Identity() - Nn * NQNp * Nn.transpose() * Q) * P;
      }
      for (int r = 0; r < m; ++r) S3.col(rows[r]) = S.col(r);
    }
    for (int i = 0; i < 3; ++i) S3.col(i) *= 2.0 * hbar[i];  // z_i = 2 hbar_i psi_i
    // Outward slope of bubble k at the midpoint of edge i (l_i = 0, l_{i+1} = l_{i+2} = 1/2):
    // grad b_k = l_{k+1} grad l_{k+2} + l_{k+2} grad l_{k+1}; nu_i = -grad l_i / |grad l_i|.
    Matrix3d Rs;
    const double A = mesh.rest_area_m2()(f);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector2d nu = -gl[i].normalized();
      const double li = (U[(i + 2) % 3] - U[(i + 1) % 3]).norm();
      Vcol[f].col(i) << li / A * nu.x() * nu.x(), li / A * nu.y() * nu.y(),
          li / A * 2.0 * nu.x() * nu.y();
      Eigen::Vector3d lm = Eigen::Vector3d::Constant(0.5);
      lm(i) = 0.0;
      for (int k = 0; k < 3; ++k)
        Rs(i, k) = nu.dot(lm((k + 1) % 3) * gl[(k + 2) % 3] + lm((k + 2) % 3) * gl[(k + 1) % 3]);
    }
    Mslope[f] = Rs * S3;
  }

  // Pass 2, per triangle: stencil and L = P_free * L0.
  elements_.resize(nf);
  curv_.resize(nf);
  for (int f = 0; f < nf; ++f) {
    Element& el = elements_[f];
    ElementCurvature& ec = curv_[f];
    const Matrix3d& C = C_B_per_panel[mesh.triangle_panel()[f]];
    std::fill(el.node, el.node + kMaxNodes, -1);
    std::fill(ec.hinge, ec.hinge + kMaxHinges, -1);
    auto add_node = [&](int nd) {
      for (int k = 0; k < el.num_nodes; ++k)
        if (el.node[k] == nd) return k;
      el.node[el.num_nodes] = nd;
      return el.num_nodes++;
    };
    auto add_hinge = [&](int e) {
      for (int k = 0; k < ec.num_hinges; ++k)
        if (ec.hinge[k] == e) return k;
      ec.hinge[ec.num_hinges] = e;
      for (int q = 0; q < 4; ++q) el.slot[ec.num_hinges][q] = add_node(hinges_[e].node[q]);
      return ec.num_hinges++;
    };
    for (int k = 0; k < 3; ++k) add_node(T(f, k));
    int own[3];  // local column of each own edge's hinge, -1 on a free edge
    for (int i = 0; i < 3; ++i) own[i] = N(f, i) >= 0 ? add_hinge(TE(f, i)) : -1;
    Mat3x9 L0 = Mat3x9::Zero();
    Eigen::Matrix<double, 3, 3> V;  // free-edge columns
    int nfree = 0;
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d vi = Vcol[f].col(i);
      const int g = N(f, i);
      if (g < 0) {
        V.col(nfree++) = vi;
        continue;
      }
      // sigma_i = 1/2 M_f(i,:) psi_f + psi_i - 1/2 M_g(j,:) psi_g.
      for (int k = 0; k < 3; ++k)
        if (own[k] >= 0) L0.col(own[k]) += 0.5 * Mslope[f](i, k) * vi;
      L0.col(own[i]) += vi;
      int j = -1;
      for (int k = 0; k < 3; ++k)
        if (TE(g, k) == TE(f, i)) j = k;
      for (int k = 0; k < 3; ++k) {
        if (N(g, k) < 0) continue;
        const int col = add_hinge(TE(g, k));
        L0.col(col) -= 0.5 * Mslope[g](j, k) * vi;
      }
    }
    ec.L = L0;
    if (nfree > 0) {
      const Eigen::MatrixXd Vf = V.leftCols(nfree);
      const Eigen::MatrixXd VCV = Vf.transpose() * C * Vf;
      const Eigen::MatrixXd VCVp = VCV.completeOrthogonalDecomposition().pseudoInverse();
      const Matrix3d Pf = Matrix3d::Identity() - Vf * VCVp * Vf.transpose() * C;
      ec.L = Pf * L0;
    }
    ec.AC = mesh.rest_area_m2()(f) * C;
    for (int i = 0; i < 3; ++i)
      if (own[i] >= 0 && hinges_[TE(f, i)].tri[0] == f) el.owned[el.num_owned++] = own[i];
  }

  // Block pattern: the sorted, unique column nodes of every row node.
  std::vector<std::vector<int>> cols(num_nodes_);
  for (const Element& el : elements_)
    for (int a = 0; a < el.num_nodes; ++a)
      for (int b = 0; b < el.num_nodes; ++b) cols[el.node[a]].push_back(el.node[b]);
  std::vector<int> offset(num_nodes_ + 1, 0);
  for (int r = 0; r < num_nodes_; ++r) {
    std::sort(cols[r].begin(), cols[r].end());
    cols[r].erase(std::unique(cols[r].begin(), cols[r].end()), cols[r].end());
    offset[r + 1] = offset[r] + static_cast<int>(cols[r].size());
    for (int c : cols[r]) {
      block_row_.push_back(r);
      block_col_.push_back(c);
    }
  }
  block_.assign(elements_.size() * kMaxNodes * kMaxNodes, -1);
  for (size_t f = 0; f < elements_.size(); ++f) {
    const Element& el = elements_[f];
    int* block = block_.data() + f * kMaxNodes * kMaxNodes;
    for (int a = 0; a < el.num_nodes; ++a)
      for (int b = 0; b < el.num_nodes; ++b) {
        const std::vector<int>& row = cols[el.node[a]];
        block[kMaxNodes * a + b] =
            offset[el.node[a]] +
            static_cast<int>(std::lower_bound(row.begin(), row.end(), el.node[b]) - row.begin());
      }
  }
}

void BendingEnergy::check_x(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  if (x.size() != 3 * num_nodes_)
    throw InvalidInput("bending energy",
                       {Violation{"x", std::to_string(x.size()) + " entries",
                                  "must have 3 * #V = " + std::to_string(3 * num_nodes_)}});
}

void BendingEnergy::eval_hinges(const double* x, bool grad, HingeValues& hs) const {
  size_hinges(grad, hs);
  eval_hinge_range(x, grad, hs, 0, interior_.size());
}

void BendingEnergy::size_hinges(bool grad, HingeValues& hs) const {
  hs.psi.assign(hinges_.size(), 0.0);
  hs.dps.assign(hinges_.size(), 0.0);
  hs.d2ps.assign(hinges_.size(), 0.0);
  if (grad) hs.grad.resize(hinges_.size());
}

void BendingEnergy::eval_hinge_range(const double* x, bool grad, HingeValues& hs, size_t first,
                                     size_t last) const {
  size_t q = first;
  if (batch_) {  // four hinges at a time (hinge_batch.hpp), the rest one by one below
    int nodes[16];
    double theta[4];
    double* g[4];  // each hinge's gradient goes straight into hs.grad
    for (; q + 4 <= last; q += 4) {
      for (int h = 0; h < 4; ++h) {
        const int e = interior_[q + h];
        for (int k = 0; k < 4; ++k) nodes[4 * h + k] = hinges_[e].node[k];
        if (grad) g[h] = hs.grad[e].data();
      }
      // A degenerate hinge among the four: evaluated one by one from here, which names it.
      if (!detail::hinge_angles4(x, nodes, theta, grad ? g : nullptr)) break;
      for (int h = 0; h < 4; ++h) set_hinge(interior_[q + h], theta[h], hs);
    }
  }
  for (; q < last; ++q) {
    const int e = interior_[q];
    const Hinge& h = hinges_[e];
    Vector3d p[4];
    for (int k = 0; k < 4; ++k) p[k] = Eigen::Map<const Vector3d>(x + 3 * h.node[k]);
    double theta = 0.0;
    if (!hinge_angle(p[0], p[1], p[2], p[3], &theta, grad ? &hs.grad[e] : nullptr, nullptr)) {
      std::ostringstream os;
      os << "bending energy: triangle " << h.tri[0] << " or its neighbour " << h.tri[1]
         << " across edge " << h.node[0] << "-" << h.node[1]
         << " is collapsed (zero area) or not finite at the current positions; the hinge "
            "angle is undefined";
      throw SimulationError(os.str());
    }
    set_hinge(e, theta, hs);
  }
}

void BendingEnergy::set_hinge(int e, double theta, HingeValues& hs) const {
  double g = 0.0, g1 = 0.0, g2 = 0.0;
  hinge_g(hinge_, 0.5 * theta, &g, &g1, &g2);
  if (!std::isfinite(g)) {
    const Hinge& h = hinges_[e];
    std::ostringstream os;
    os << "bending energy: hinge function at edge " << h.node[0] << "-" << h.node[1]
       << " is infinite at dihedral angle " << theta << " rad (tan hinge at pi)";
    throw SimulationError(os.str());
  }
  hs.psi[e] = g;
  hs.dps[e] = 0.5 * g1;    // d psi / d theta
  hs.d2ps[e] = 0.25 * g2;  // d2 psi / d theta2
}

Vector3d BendingEnergy::curvature(const ElementCurvature& ec, const HingeValues& hs) const {
  Vector3d kappa = Vector3d::Zero();
  for (int k = 0; k < ec.num_hinges; ++k) kappa += hs.psi[ec.hinge[k]] * ec.L.col(k);
  return kappa;
}

double BendingEnergy::moments(const HingeValues& hs, std::vector<double>& m) const {
  // dE_f/dpsi = L^T AC L psi: kappa = L psi (3), s = AC kappa (3), then L^T s.
  m.assign(hinges_.size(), 0.0);
  double E = 0.0;
  for (const ElementCurvature& ec : curv_) {
    const Vector3d kappa = curvature(ec, hs);
    const Vector3d s = ec.AC * kappa;
    E += 0.5 * kappa.dot(s);
    for (int k = 0; k < ec.num_hinges; ++k) m[ec.hinge[k]] += ec.L.col(k).dot(s);
  }
  return E;
}

double BendingEnergy::value(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_x(x);
  HingeValues hs;
  eval_hinges(x.data(), false, hs);
  return value_from_hinges(hs);
}

double BendingEnergy::value_from_hinges(const HingeValues& hs) const {
  double E = 0.0;
  for (const ElementCurvature& ec : curv_) {
    const Vector3d kappa = curvature(ec, hs);
    E += 0.5 * kappa.dot(ec.AC * kappa);
  }
  return E;
}

void BendingEnergy::add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                                 Eigen::Ref<Eigen::VectorXd> grad) const {
  check_x(x);
  check_grad(grad);
  HingeValues hs;
  eval_hinges(x.data(), true, hs);
  add_gradient_from_hinges(hs, grad);
}

void BendingEnergy::check_grad(const Eigen::Ref<const Eigen::VectorXd>& grad) const {
  if (grad.size() != 3 * static_cast<Eigen::Index>(num_nodes_))
    throw InvalidInput("bending energy", {Violation{"grad", std::to_string(grad.size()) + " entries",
                                                    "must match x (" + std::to_string(3 * num_nodes_) + ")"}});
}

void BendingEnergy::add_gradient_from_hinges(const HingeValues& hs,
                                             Eigen::Ref<Eigen::VectorXd> grad) const {
  std::vector<double> m;
  moments(hs, m);
  for (int e : interior_) {
    const double w = m[e] * hs.dps[e];
    for (int k = 0; k < 4; ++k)
      grad.segment<3>(3 * hinges_[e].node[k]) += w * hs.grad[e].segment<3>(3 * k);
  }
}

void BendingEnergy::hinge_jacobian(const ElementCurvature& ec, const Element& el,
                                   const HingeValues& hs, Mat36x9& J) const {
  // Column k: d psi_k / dx over the element's node slots (psi = g(theta/2), chain rule).
  J.setZero();
  for (int k = 0; k < ec.num_hinges; ++k) {
    const int e = ec.hinge[k];
    for (int q = 0; q < 4; ++q) J.block<3, 1>(3 * el.slot[k][q], k) = hs.dps[e] * hs.grad[e].segment<3>(3 * q);
  }
}

void BendingEnergy::add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                                bool project_psd) const {
  check_x(x);
  HingeValues hs;
  eval_hinges(x.data(), true, hs);
  std::vector<double> m;
  if (!project_psd) moments(hs, m);
  Mat36x9 J;
  Eigen::Matrix<double, 36, 3> JL;
  Mat36 H;
  Vec12 gth;
  Mat12 hth;
  std::vector<double> acc(9 * block_row_.size(), 0.0);  // 3x3 blocks, column-major
  for (size_t f = 0; f < elements_.size(); ++f) {
    const Element& el = elements_[f];
    const ElementCurvature& ec = curv_[f];
    const int nn = el.num_nodes;
    hinge_jacobian(ec, el, hs, J);
    // J K J^T = (J L^T) AC (J L^T)^T
    JL.topRows(3 * nn).noalias() = J.topRows(3 * nn) * ec.L.transpose();
    H.topLeftCorner(3 * nn, 3 * nn).noalias() =
        JL.topRows(3 * nn) * ec.AC * JL.topRows(3 * nn).transpose();
    if (!project_psd) {
      // + m_e d2psi_e/dx2 = m_e (d2ps grad grad^T + dps hess theta) for the owned hinges.
      for (int o = 0; o < el.num_owned; ++o) {
        const int k = el.owned[o], e = ec.hinge[k];
        const Hinge& h = hinges_[e];
        Vector3d p[4];
        for (int q = 0; q < 4; ++q) p[q] = Eigen::Map<const Vector3d>(x.data() + 3 * h.node[q]);
        double theta;
        hinge_angle(p[0], p[1], p[2], p[3], &theta, &gth, &hth);  // succeeded in eval_hinges
        const double w1 = m[e] * hs.dps[e], w2 = m[e] * hs.d2ps[e];
        for (int q = 0; q < 4; ++q)
          for (int r = 0; r < 4; ++r)
            H.block<3, 3>(3 * el.slot[k][q], 3 * el.slot[k][r]) +=
                w1 * hth.block<3, 3>(3 * q, 3 * r) +
                w2 * gth.segment<3>(3 * q) * gth.segment<3>(3 * r).transpose();
      }
    }
    for (int a = 0; a < nn; ++a)
      for (int b = 0; b < nn; ++b)
        Eigen::Map<Matrix3d>(acc.data() + 9 * block_[(f * kMaxNodes + a) * kMaxNodes + b]) +=
            H.block<3, 3>(3 * a, 3 * b);
  }
  hess.reserve(hess.size() + acc.size());
  for (size_t k = 0; k < block_row_.size(); ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        hess.emplace_back(3 * block_row_[k] + i, 3 * block_col_[k] + j, acc[9 * k + 3 * j + i]);
}

void BendingEnergy::add_hessian_node_blocks(const Eigen::Ref<const Eigen::VectorXd>& x,
                                            Triplets& hess) const {
  check_x(x);
  HingeValues hs;
  eval_hinges(x.data(), true, hs);
  std::vector<double> acc(9 * static_cast<size_t>(num_nodes_), 0.0);  // per node, col-major
  // Diagonal 3x3 blocks of the Gauss-Newton Hessian J K J^T: J_a K J_a^T per node slot a,
  // J_a the 3 x 9 row block of node a in the element's hinge Jacobian (hinge_jacobian),
  // non-zero only in the columns of the hinges that move node a (a few of the 9). With
  // K = L^T AC L: J_a K J_a^T = G_a^T AC G_a, G_a = L J_a^T = sum_k L_k j_ak^T (3 x 3),
  // j_ak = dpsi_k/dx_a. Measured on a 50 x 50 cloth: 9-10 ms per call with the dense 3 x 9
  // products, 2.5 ms summing K_kl j_ak j_al^T over hinge pairs, 1.4 ms this way.
  Matrix3d G[kMaxNodes];
  for (size_t f = 0; f < elements_.size(); ++f) {
    const Element& el = elements_[f];
    const ElementCurvature& ec = curv_[f];
    const int nn = el.num_nodes;
    for (int a = 0; a < nn; ++a) G[a].setZero();
    for (int k = 0; k < ec.num_hinges; ++k) {
      const int e = ec.hinge[k];
      const Vector3d Lk = hs.dps[e] * ec.L.col(k);
      for (int q = 0; q < 4; ++q)
        G[el.slot[k][q]].noalias() += Lk * hs.grad[e].segment<3>(3 * q).transpose();
    }
    for (int a = 0; a < nn; ++a)
      Eigen::Map<Matrix3d>(acc.data() + 9 * el.node[a]).noalias() +=
          G[a].transpose() * (ec.AC * G[a]);
  }
  hess.reserve(hess.size() + acc.size());
  for (int v = 0; v < num_nodes_; ++v)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i) hess.emplace_back(3 * v + i, 3 * v + j, acc[9 * v + 3 * j + i]);
}

Eigen::MatrixX3d BendingEnergy::curvatures(const Eigen::Ref<const Eigen::VectorXd>& x) const {
  check_x(x);
  HingeValues hs;
  eval_hinges(x.data(), false, hs);
  Eigen::MatrixX3d k(curv_.size(), 3);
  for (size_t f = 0; f < curv_.size(); ++f) k.row(f) = curvature(curv_[f], hs).transpose();
  return k;
}

}  // namespace fabricdrape
