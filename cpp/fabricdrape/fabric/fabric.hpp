// The measured-fabric material model: an orthotropic shell described by what a textile
// lab measures.
//
// Source: Wu, Au & Yuen, "Mechanical properties of fabric materials for draping
// simulation", Int. J. Clothing Sci. Technol. 15(1), 2003 (the seed paper), eqs. 1-18, with
// the tensors written out in docs/fabric-model.md. Direction 1 is warp, 2 is weft.
// Units are SI throughout: rho kg/m^2, D N/m, H N*m (moment per unit width per unit
// curvature). Voigt order [11, 22, 12] with engineering shear gamma12 = 2 eps12 and twist
// 2 kappa12. Angles in the C++ API are radians (`_rad`); the Python API takes degrees.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

/// Standard gravity, m/s^2 (CGPM 1901). Also the gf -> N factor / 1e3.
inline constexpr double kStandardGravity_m_s2 = 9.80665;

/// Relative reciprocity mismatch above which a fabric carries a warning.
inline constexpr double kReciprocityWarnThreshold = 0.02;

/// Raw inputs of a fabric in SI, unchecked. Every modulus defaults to NaN, so a field that
/// was not set fails validation instead of silently meaning zero stiffness.
struct FabricModuli {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double rho = kUnset;  ///< areal density, kg/m^2
  double D1 = kUnset;   ///< tensile modulus along warp, N/m
  double D2 = kUnset;   ///< tensile modulus along weft, N/m
  double Ds = kUnset;   ///< in-plane shear modulus, N/m (N12 = Ds * gamma12)
  double nu1 = kUnset;  ///< Poisson ratio: eps2 = -nu1 eps1 under load along warp
  double nu2 = kUnset;  ///< Poisson ratio: eps1 = -nu2 eps2 under load along weft
  double H1 = kUnset;   ///< bending modulus about the weft axis (curving the warp), N*m
  double H2 = kUnset;   ///< bending modulus, weft direction, N*m
  double Hs = kUnset;   ///< twisting modulus, N*m (M12 = Hs * 2 kappa12)
  double mu1 = 0.0;     ///< bending "Poisson ratio" (seed eq. 6; the seed neglects it)
  double mu2 = 0.0;     ///< bending "Poisson ratio", weft
  std::optional<double> thickness_m;  ///< collision thickness, m
  std::optional<double> friction;     ///< Coulomb friction coefficient against bodies
};

/// Kawabata KES-F measurements in lab units (names as in KES). Tensile moduli come from
/// EMT (with LT, energy-equivalent D = LT*Fm/EMT; without, secant D = Fm/EMT) or are given in
/// N/m. KES measures no Poisson ratio and no twist: give nu1 (nu2 defaults to the reciprocal
/// nu1*D2/D1) or the 45-degree tensile modulus D45; give Hs or the 45-degree bending B45.
struct KesMeasurements {
  double W_mg_per_cm2 = FabricModuli::kUnset;   ///< mass per area, mg/cm^2
  double B1_gf_cm2_per_cm = FabricModuli::kUnset;  ///< bending rigidity, warp
  double B2_gf_cm2_per_cm = FabricModuli::kUnset;  ///< bending rigidity, weft
  double G_gf_per_cm_deg = FabricModuli::kUnset;   ///< shear stiffness, gf/(cm*deg)
  std::optional<double> EMT1_percent, EMT2_percent;  ///< extension at Fm, %
  std::optional<double> LT1, LT2;                    ///< tensile linearity, dimensionless
  std::optional<double> D1_N_per_m, D2_N_per_m;      ///< tensile moduli given directly
  double Fm_gf_per_cm = 500.0;                       ///< KES maximum load, gf/cm
  std::optional<double> nu1, nu2;                    ///< Poisson ratios, if measured
  std::optional<double> D45_N_per_m;                 ///< bias tensile modulus (seed eq. 17)
  std::optional<double> Hs_Nm;                       ///< twisting modulus, N*m
  std::optional<double> B45_gf_cm2_per_cm;           ///< bias bending rigidity (seed eq. 18)
  std::optional<double> T_mm;                        ///< thickness, mm
  std::optional<double> friction;                    ///< friction coefficient
};

/// Moduli along warp, weft and 45 degrees, from which nu1, nu2 and Hs follow
/// (seed eqs. 17 and 18). SI units.
struct BiasMeasurements {
  double rho = FabricModuli::kUnset;  ///< kg/m^2
  double D1 = FabricModuli::kUnset, D2 = FabricModuli::kUnset, Ds = FabricModuli::kUnset;
  double D45 = FabricModuli::kUnset;  ///< tensile modulus of a 45-degree strip, N/m
  double H1 = FabricModuli::kUnset, H2 = FabricModuli::kUnset;
  double H45 = FabricModuli::kUnset;  ///< bending modulus of a 45-degree strip, N*m
  double mu1 = 0.0, mu2 = 0.0;
  std::optional<double> thickness_m;
  std::optional<double> friction;
};

/// Lab-unit conversion factors to SI (docs/fabric-model.md, "Kawabata to SI").
namespace kes {
inline constexpr double kGf_N = kStandardGravity_m_s2 * 1e-3;        ///< 1 gf in N
inline constexpr double kB_to_Nm = kGf_N * 1e-4 / 1e-2;              ///< gf*cm^2/cm -> N*m
inline constexpr double kHB_to_Nm_per_m = kGf_N * 1e-2 / 1e-2;       ///< gf*cm/cm -> N*m/m
inline constexpr double kG_to_N_per_m_rad = kGf_N / 1e-2 * 57.29577951308232;  ///< gf/(cm*deg)
inline constexpr double kForcePerWidth_to_N_per_m = kGf_N / 1e-2;    ///< gf/cm -> N/m
inline constexpr double kWT_to_N_per_m = kGf_N * 1e-2 / 1e-4;         ///< gf*cm/cm^2 -> N/m
inline constexpr double kW_to_kg_per_m2 = 1e-6 / 1e-4;                ///< mg/cm^2 -> kg/m^2
inline constexpr double kT_to_m = 1e-3;                               ///< mm -> m
}  // namespace kes

/// Every rule a FabricModuli must satisfy, checked at once. Empty when valid.
std::vector<Violation> check_moduli(const FabricModuli& m);

/// A validated orthotropic fabric. Immutable: every accessor is const.
class Fabric {
 public:
  /// Validates `m` and throws InvalidInput naming every broken rule.
  explicit Fabric(const FabricModuli& m);
  /// From Kawabata measurements in lab units; throws InvalidInput naming KES fields.
  static Fabric from_kes(const KesMeasurements& k);
  /// From warp, weft and 45-degree moduli (seed eqs. 17, 18); throws InvalidInput when the
  /// data give no valid material (nu1*nu2 >= 1, no positive Hs), with the numbers.
  static Fabric from_bias(const BiasMeasurements& b);

  const FabricModuli& moduli() const { return m_; }

  /// Membrane tensor C_G, Voigt [11,22,12], engineering shear, N/m (seed eq. 7).
  /// The off-diagonal is the symmetric sqrt(nu1 nu2 D1 D2)/(1 - nu1 nu2), exact for
  /// reciprocal data (docs/fabric-model.md, "Consistency of measured data").
  Eigen::Matrix3d C_membrane() const;
  /// Bending tensor C_B, Voigt [11,22,12] with twist 2 kappa12, N*m (seed eq. 8).
  Eigen::Matrix3d C_bending() const;

  /// Tensile modulus of a strip cut at `theta_rad` from warp, N/m (seed eqs. 9, 15).
  double D_theta(double theta_rad) const;
  /// Bending modulus of a strip at `theta_rad` from warp, N*m (seed eqs. 10, 16).
  double H_theta(double theta_rad) const;
  /// Poisson ratio of a strip at `theta_rad` from warp (contraction across the strip).
  double nu_theta(double theta_rad) const;
  double D45() const;  ///< D_theta at 45 degrees, N/m
  double H45() const;  ///< H_theta at 45 degrees, N*m
  /// Bending length c = (H_theta / (rho g))^(1/3), m (Peirce; ASTM D1388).
  double bending_length_m(double theta_rad, double g_m_s2 = kStandardGravity_m_s2) const;

  /// |nu1 D2 - nu2 D1| / max(|nu1 D2|, |nu2 D1|): 0 for reciprocal data (seed eq. 5).
  double reciprocity_mismatch() const;
  /// Same for the bending ratios: |mu1 H2 - mu2 H1| / max(...), 0 when both mu are 0.
  double bending_reciprocity_mismatch() const;
  /// Human-readable, non-fatal remarks (reciprocity mismatch above 2 %).
  std::vector<std::string> warnings() const;

 private:
  FabricModuli m_;
};

}  // namespace fabricdrape
