// The contact barrier between the cloth's nodes and rigid analytic obstacles.
//
// Each node i and obstacle k have the gap d_ik = phi_k(x_i) - thickness_m (m), where phi_k
// is the obstacle's signed distance and thickness_m the cloth's contact offset (its half
// thickness). The energy is the IPC log barrier (Li et al. 2020, "Incremental Potential
// Contact", ACM TOG 39(4), eq. 6), scaled per node by its lumped mass m_i:
//
//   E = sum_ik m_i kappa b(d_ik),   b(d) = -(d - dhat)^2 ln(d / dhat) for 0 < d < dhat,
//                                   b(d) = 0 for d >= dhat,
//
// b is C2 at d = dhat (b, b' and b'' all vanish there: b'(dhat) = 0, b''(dhat) = 0), goes
// to +inf as d -> 0+, and is convex and decreasing on (0, dhat). With b in m^2 and m_i in
// kg, kappa has units J/(kg m^2) = 1/s^2: an acceleration per metre. Because the energy is
// per unit mass, the gap at which a node rests under gravity does not depend on the mesh
// resolution (each node carries its own weight m_i g and is pushed by m_i kappa |b'|).
//
// Default stiffness (derivation). A node resting on a floor under its own weight is in
// equilibrium when the barrier force balances gravity:  -m kappa b'(d*) = m g. Writing
// s = d/dhat,
//   b'(d) = -dhat * G(s),   G(s) = 2 (1 - s)(-ln s) + (1 - s)^2 / s   (> 0 on (0, 1)),
// so kappa = g / (dhat G(s*)). We choose the rest gap s* = 1/2 of dhat = 1 mm:
// G(1/2) = ln 2 + 1/2 = 1.19315, kappa = 9.80665 / (1e-3 * 1.19315) = 8219.1 1/s^2.
// The contact stiffness there is m kappa b''(d*), b''(d) = -2 ln s + 4 (1 - s)/s + (1 - s)^2/s^2
// = 6.386 at s = 1/2, i.e. 52,490 1/s^2 per kg (natural frequency 229 rad/s): soft compared
// with the membrane, so the barrier does not dominate the conditioning. A node carrying n
// times its own weight (e.g. on a table rim under a hanging skirt) rests where
// G(s) = n G(1/2); as G(s) ~ 1/s for small s, 50 times the weight still leaves s ~ 0.02
// (20 um), always > 0.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fabricdrape/common/task_pair.hpp"
#include "fabricdrape/common/error.hpp"
#include "fabricdrape/contact/obstacle_shape.hpp"
#include "fabricdrape/energy/energy_term.hpp"
#include "fabricdrape/fabric/fabric.hpp"

namespace fabricdrape {

/// Default barrier support dhat, m: 1 mm, the IPC habit of about 1e-3 of the scene size for
/// a 1 m drape, and well below the bending length of fabrics (about 1-3 cm).
inline constexpr double kDefaultBarrierSupport_m = 1e-3;
/// Default contact offset (cloth half thickness), m, when the Fabric gives no thickness:
/// 0.5 mm. Woven fabrics are 0.2-1 mm thick (KES T); the offset also hides the sagitta
/// L^2/(8 R) by which a triangle's interior dips into a convex obstacle between its nodes
/// (1 cm edges on a 2.5 cm radius: 0.5 mm), since only nodes are in contact with an analytic
/// shape (a mesh body's vertices also meet the cloth's triangles: body_vertex_contact.hpp).
inline constexpr double kDefaultContactOffset_m = 0.5e-3;
/// Default rest gap under the node's own weight, as a fraction of dhat (see the derivation
/// at the top of this file).
inline constexpr double kDefaultRestGapFraction = 0.5;

/// Parameters of the barrier. All lengths in m.
struct ContactParameters {
  double dhat_m = kDefaultBarrierSupport_m;        ///< support of the barrier, m, > 0
  double thickness_m = kDefaultContactOffset_m;    ///< contact offset (half thickness), m, >= 0
  double rest_gap_fraction = kDefaultRestGapFraction;  ///< s* in (0, 1) used to derive kappa
  double gravity_m_s2 = kStandardGravity_m_s2;     ///< g used to derive kappa, m/s^2, > 0
  /// Explicit stiffness kappa, 1/s^2 (energy per kg per m^2); if unset it is derived as
  /// kappa = g / (dhat G(s*)) so a node rests at gap s* dhat under its own weight.
  std::optional<double> kappa_1_s2;
};

/// Parameters for a fabric: thickness_m = half the Fabric's thickness if given, else
/// kDefaultContactOffset_m; everything else default.
ContactParameters contact_parameters_for(const Fabric& fabric);

/// The scalar IPC barrier b(d; dhat) = -(d - dhat)^2 ln(d/dhat) (Li et al. 2020, eq. 6), m^2.
/// +inf for d <= 0, 0 for d >= dhat.
double ipc_barrier(double d_m, double dhat_m);
/// db/dd, m: -2 (d - dhat) ln(d/dhat) - (d - dhat)^2 / d on (0, dhat), 0 beyond.
double ipc_barrier_d1(double d_m, double dhat_m);
/// d^2b/dd^2, dimensionless: -2 ln(d/dhat) - 4 (d - dhat)/d + (d - dhat)^2/d^2 on (0, dhat).
double ipc_barrier_d2(double d_m, double dhat_m);
/// kappa (1/s^2) at which a lone node under gravity `g_m_s2` rests at gap
/// `fraction` * dhat: g / (dhat G(fraction)), G(s) = 2(1 - s)(-ln s) + (1 - s)^2/s.
double kappa_for_rest_gap(double dhat_m, double fraction, double g_m_s2);

/// Adds to `vl` every violation among a barrier's inputs: each node mass finite and > 0
/// (the first ten by index, then a count), dhat > 0, thickness >= 0, g > 0, rest gap fraction
/// in (0, 1), an explicit kappa > 0. Fields are named "node_mass_kg[i]", "params.dhat_m",
/// etc. Shared by ContactBarrier and SelfContactBarrier.
void check_barrier_inputs(ViolationList& vl, const Eigen::VectorXd& node_mass_kg, double dhat_m,
                          double thickness_m, double rest_gap_fraction, double gravity_m_s2,
                          const std::optional<double>& kappa_1_s2);

/// One node within the barrier's support of one obstacle (0 < gap < dhat), world frame.
struct NodeContact {
  int node = -1;                 ///< cloth node index
  int obstacle = -1;             ///< index into the barrier's obstacles
  double gap_m = 0.0;            ///< d = phi - thickness, m, in (0, dhat)
  double normal_force_N = 0.0;   ///< N = -m kappa b'(d) >= 0, N
  double dN_dgap_N_m = 0.0;      ///< dN/dd = -m kappa b''(d) <= 0, N/m
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();          ///< outward unit normal
  Eigen::Matrix3d sdf_hessian_1_m = Eigen::Matrix3d::Zero();  ///< d^2 phi/dx^2, 1/m
};

/// The barrier of all cloth nodes against a list of posed rigid obstacles. Immutable; for
/// moving obstacles build a new one per time (or use with_obstacles()).
///
/// value() is +inf for an inadmissible state (some gap <= 0, or non-finite x), as in IPC;
/// add_gradient()/add_hessian()/contacts() throw SimulationError naming the node, obstacle
/// and gap there. The integrator checks admissible() first and treats a refused state as a
/// recoverable failure (smaller step).
class ContactBarrier : public EnergyTerm {
 public:
  /// `node_mass_kg`: lumped mass of every node (#V, kg, each > 0; ClothMesh::
  /// lumped_masses_kg). Throws InvalidInput naming every bad mass, obstacle or parameter.
  ContactBarrier(Eigen::VectorXd node_mass_kg, std::vector<PosedObstacle> obstacles,
                 ContactParameters params = {});

  std::string name() const override { return "contact"; }
  double value(const Eigen::Ref<const Eigen::VectorXd>& x) const override { return value(x, nullptr); }
  /// value() with the two halves of the nodes side by side on `lanes` (the same sum, bit
  /// for bit, as without lanes: the halves are added in order either way).
  double value(const Eigen::Ref<const Eigen::VectorXd>& x, TaskPair* lanes) const;
  void add_gradient(const Eigen::Ref<const Eigen::VectorXd>& x,
                    Eigen::Ref<Eigen::VectorXd> grad) const override;
  /// Per (node, obstacle) 3x3 block m kappa (b'' n n^T + b' Hess phi). The curvature term is
  /// negative semi-definite outside a convex obstacle (b' < 0, Hess phi >= 0); with
  /// `project_psd` each block's eigenvalues are clamped at 0.
  void add_hessian(const Eigen::Ref<const Eigen::VectorXd>& x, Triplets& hess,
                   bool project_psd) const override;

  /// dE/dx from contacts computed at x by contacts(): -N n per contact (adds to `grad`).
  void add_gradient(const std::vector<NodeContact>& contacts, Eigen::Ref<Eigen::VectorXd> grad) const;
  /// The Hessian blocks (as add_hessian) from contacts computed by contacts().
  void add_hessian(const std::vector<NodeContact>& contacts, Triplets& hess, bool project_psd) const;

  /// Every (node, obstacle) pair with 0 < gap < dhat, appended to `out` (cleared first).
  /// With `lanes`, the two halves of the nodes side by side (the same list, in node order;
  /// the same error, the first inadmissible node's).
  void contacts(const Eigen::Ref<const Eigen::VectorXd>& x, std::vector<NodeContact>& out,
                TaskPair* lanes = nullptr) const;
  /// Normal force magnitude per node, summed over obstacles, N (#V): -m kappa b'(d).
  Eigen::VectorXd normal_force_N(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Smallest gap phi - thickness over all nodes and obstacles, m (+inf with no obstacle,
  /// NaN if x holds a NaN).
  double min_gap_m(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// Deepest penetration of a node below an obstacle surface, max(0, -phi), m (NaN if x
  /// holds a NaN).
  double max_penetration_m(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  /// True when x is finite and every gap is > 0.
  bool admissible(const Eigen::Ref<const Eigen::VectorXd>& x, TaskPair* lanes = nullptr) const;

  /// A barrier with the same masses and parameters against other obstacles (e.g. at a new
  /// time). Throws InvalidInput like the constructor.
  ContactBarrier with_obstacles(std::vector<PosedObstacle> obstacles) const;

  int num_nodes() const { return static_cast<int>(mass_.size()); }
  const Eigen::VectorXd& node_mass_kg() const { return mass_; }
  const std::vector<PosedObstacle>& obstacles() const { return obstacles_; }
  const ContactParameters& parameters() const { return params_; }
  double dhat_m() const { return params_.dhat_m; }
  double thickness_m() const { return params_.thickness_m; }
  double kappa_1_s2() const { return kappa_; }  ///< the stiffness in use, 1/s^2

 private:
  void check_size(const Eigen::Ref<const Eigen::VectorXd>& x) const;
  [[noreturn]] void throw_inadmissible(int node, int obstacle, double gap) const;

  Eigen::VectorXd mass_;
  std::vector<PosedObstacle> obstacles_;
  ContactParameters params_;
  double kappa_ = 0.0;
};

}  // namespace fabricdrape
