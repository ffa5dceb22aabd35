#include "fabricdrape/fabric/fabric.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace fabricdrape {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string num(double x) { return format_number(x); }
std::string num4(double x) { return format_number(x, 4); }

// Voigt tensor of seed eqs. 7-8 with the symmetric off-diagonal
// sqrt(p1 p2 A1 A2) / (1 - p1 p2), signed like p1 (docs/fabric-model.md).
Eigen::Matrix3d orthotropic_tensor(double A1, double A2, double As, double p1, double p2) {
  const double q = 1.0 - p1 * p2;
  const double prod = p1 * p2 * A1 * A2;
  const double c12 = (prod > 0 ? std::copysign(std::sqrt(prod), p1) : 0.0) / q;
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  C(0, 0) = A1 / q;
  C(1, 1) = A2 / q;
  C(0, 1) = C(1, 0) = c12;
  C(2, 2) = As;
  return C;
}

// 1/A_theta = c^4/A1 + s^4/A2 + (1/As - 2 p1/A1) s^2 c^2   (seed eqs. 15-16)
double off_axis(double A1, double A2, double As, double p1, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  const double c2 = c * c, s2 = s * s;
  return 1.0 / (c2 * c2 / A1 + s2 * s2 / A2 + (1.0 / As - 2.0 * p1 / A1) * s2 * c2);
}

double mismatch(double a, double b) {
  const double m = std::max(std::fabs(a), std::fabs(b));
  return m > 0 ? std::fabs(a - b) / m : 0.0;
}

void check_ratio_pair(ViolationList& v, const char* n1, double p1, const char* n2, double p2) {
  v.require_finite(n1, p1, "");
  v.require_finite(n2, p2, "");
  if (std::isfinite(p1) && std::isfinite(p2)) {
    if (p1 * p2 >= 1.0)
      v.add(std::string(n1) + "*" + n2, num(p1 * p2),
            "must be < 1 (" + std::string(n1) + " = " + num(p1) + ", " + n2 + " = " + num(p2) +
                "): otherwise the elastic tensor is not positive definite");
    else if (p1 * p2 < 0.0)
      v.add(std::string(n1) + ", " + n2, num(p1) + ", " + num(p2),
            "must have the same sign (their product is the square of the coupling term)");
  }
}

void require_positive_definite(ViolationList& v, const char* name, const Eigen::Matrix3d& C,
                               const char* unit) {
  if (!C.allFinite()) return;  // the non-finite inputs were already reported
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C, Eigen::EigenvaluesOnly);
  const double lmin = es.eigenvalues().minCoeff();
  if (!(lmin > 0.0))
    v.add(name, "smallest eigenvalue " + num(lmin) + " " + unit, "must be positive definite");
}

}  // namespace

std::vector<Violation> check_moduli(const FabricModuli& m) {
  ViolationList v("fabric");
  v.require_positive("rho", m.rho, "kg/m^2");
  v.require_positive("D1", m.D1, "N/m");
  v.require_positive("D2", m.D2, "N/m");
  v.require_positive("Ds", m.Ds, "N/m");
  v.require_positive("H1", m.H1, "N*m");
  v.require_positive("H2", m.H2, "N*m");
  v.require_positive("Hs", m.Hs, "N*m");
  check_ratio_pair(v, "nu1", m.nu1, "nu2", m.nu2);
  check_ratio_pair(v, "mu1", m.mu1, "mu2", m.mu2);
  if (m.thickness_m) v.require_positive("thickness_m", *m.thickness_m, "m");
  if (m.friction) v.require_non_negative("friction", *m.friction, "");
  if (v.empty()) {
    require_positive_definite(v, "C_membrane",
                              orthotropic_tensor(m.D1, m.D2, m.Ds, m.nu1, m.nu2), "N/m");
    require_positive_definite(v, "C_bending",
                              orthotropic_tensor(m.H1, m.H2, m.Hs, m.mu1, m.mu2), "N*m");
  }
  return v.violations();
}

Fabric::Fabric(const FabricModuli& m) : m_(m) {
  auto violations = check_moduli(m);
  if (!violations.empty()) throw InvalidInput("fabric", std::move(violations));
}

Fabric Fabric::from_kes(const KesMeasurements& k) {
  ViolationList v("KES measurements");
  FabricModuli m;
  v.require_positive("W", k.W_mg_per_cm2, "mg/cm^2");
  v.require_positive("B1", k.B1_gf_cm2_per_cm, "gf*cm^2/cm");
  v.require_positive("B2", k.B2_gf_cm2_per_cm, "gf*cm^2/cm");
  v.require_positive("G", k.G_gf_per_cm_deg, "gf/(cm*deg)");
  v.require_positive("Fm", k.Fm_gf_per_cm, "gf/cm");
  m.rho = k.W_mg_per_cm2 * kes::kW_to_kg_per_m2;
  m.H1 = k.B1_gf_cm2_per_cm * kes::kB_to_Nm;
  m.H2 = k.B2_gf_cm2_per_cm * kes::kB_to_Nm;
  m.Ds = k.G_gf_per_cm_deg * kes::kG_to_N_per_m_rad;
  const double Fm_N_per_m = k.Fm_gf_per_cm * kes::kForcePerWidth_to_N_per_m;

  // Tensile modulus per direction: given, or D = LT*Fm/EMT (energy-equivalent linear
  // modulus, WT = LT*Fm*EMT/2) or the secant Fm/EMT without LT.
  auto tensile = [&](const char* dname, const std::optional<double>& D, const char* ename,
                     const std::optional<double>& EMT, const char* lname,
                     const std::optional<double>& LT) -> double {
    if (D && EMT) {
      v.add(std::string(dname) + ", " + ename, num(*D) + " N/m, " + num(*EMT) + " %",
            "give one of them, not both");
      return FabricModuli::kUnset;
    }
    if (D) {
      v.require_positive(dname, *D, "N/m");
      return *D;
    }
    if (!EMT) {
      v.add(std::string(dname) + " / " + ename, "missing",
            std::string("give ") + ename + " (%, with optional " + lname + ") or " + dname +
                " (N/m)");
      return FabricModuli::kUnset;
    }
    v.require_positive(ename, *EMT, "%");
    double lt = 1.0;
    if (LT) {
      v.require_positive(lname, *LT, "");
      lt = *LT;
    }
    return lt * Fm_N_per_m / (*EMT / 100.0);
  };
  m.D1 = tensile("D1", k.D1_N_per_m, "EMT1", k.EMT1_percent, "LT1", k.LT1);
  m.D2 = tensile("D2", k.D2_N_per_m, "EMT2", k.EMT2_percent, "LT2", k.LT2);

  const bool have_tensile = std::isfinite(m.D1) && std::isfinite(m.D2) && std::isfinite(m.Ds) &&
                            m.D1 > 0 && m.D2 > 0 && m.Ds > 0;
  if (k.nu1 && k.D45_N_per_m) {
    v.add("nu1, D45", num(*k.nu1) + ", " + num(*k.D45_N_per_m) + " N/m",
          "give one of them, not both");
  } else if (k.nu1) {
    m.nu1 = *k.nu1;
    m.nu2 = k.nu2 ? *k.nu2 : (have_tensile ? *k.nu1 * m.D2 / m.D1 : FabricModuli::kUnset);
  } else if (k.D45_N_per_m) {
    if (k.nu2) v.add("nu2", num(*k.nu2), "is derived from D45; give D45 or nu1/nu2");
    v.require_positive("D45", *k.D45_N_per_m, "N/m");
    if (have_tensile) {
      // seed eq. 17
      m.nu1 = 0.5 * m.D1 * (1 / m.D1 + 1 / m.D2 + 1 / m.Ds - 4 / *k.D45_N_per_m);
      m.nu2 = m.nu1 * m.D2 / m.D1;
    }
  } else {
    v.add("nu1 / D45", "missing", "KES has no Poisson test: give nu1 (and nu2) or D45 (N/m)");
  }

  if (k.Hs_Nm && k.B45_gf_cm2_per_cm) {
    v.add("Hs, B45", num(*k.Hs_Nm) + " N*m, " + num(*k.B45_gf_cm2_per_cm) + " gf*cm^2/cm",
          "give one of them, not both");
  } else if (k.Hs_Nm) {
    m.Hs = *k.Hs_Nm;
  } else if (k.B45_gf_cm2_per_cm) {
    v.require_positive("B45", *k.B45_gf_cm2_per_cm, "gf*cm^2/cm");
    const double H45 = *k.B45_gf_cm2_per_cm * kes::kB_to_Nm;
    const double inv = 4 / H45 - 1 / m.H1 - 1 / m.H2;  // seed eq. 18
    if (std::isfinite(inv) && !(inv > 0))
      v.add("B45", num(*k.B45_gf_cm2_per_cm) + " gf*cm^2/cm",
            "gives no positive Hs: 4/H45 = " + num(4 / H45) + " must exceed 1/H1 + 1/H2 = " +
                num(1 / m.H1 + 1 / m.H2) + " 1/(N*m)");
    else
      m.Hs = 1 / inv;
  } else {
    v.add("Hs / B45", "missing", "KES has no twist test: give Hs (N*m) or B45 (gf*cm^2/cm)");
  }
  if (k.T_mm) {
    v.require_positive("T", *k.T_mm, "mm");
    m.thickness_m = *k.T_mm * kes::kT_to_m;
  }
  m.friction = k.friction;
  v.throw_if_any();
  return Fabric(m);
}

Fabric Fabric::from_bias(const BiasMeasurements& b) {
  ViolationList v("45-degree measurements");
  v.require_positive("rho", b.rho, "kg/m^2");
  v.require_positive("D1", b.D1, "N/m");
  v.require_positive("D2", b.D2, "N/m");
  v.require_positive("Ds", b.Ds, "N/m");
  v.require_positive("D45", b.D45, "N/m");
  v.require_positive("H1", b.H1, "N*m");
  v.require_positive("H2", b.H2, "N*m");
  v.require_positive("H45", b.H45, "N*m");
  v.require_finite("mu1", b.mu1, "");
  v.require_finite("mu2", b.mu2, "");
  v.throw_if_any();

  FabricModuli m;
  m.rho = b.rho;
  m.D1 = b.D1;
  m.D2 = b.D2;
  m.Ds = b.Ds;
  m.H1 = b.H1;
  m.H2 = b.H2;
  m.mu1 = b.mu1;
  m.mu2 = b.mu2;
  m.thickness_m = b.thickness_m;
  m.friction = b.friction;
  // seed eq. 17: nu1 = (D1/2)(1/D1 + 1/D2 + 1/Ds - 4/D45), nu2 by reciprocity (eq. 5)
  m.nu1 = 0.5 * b.D1 * (1 / b.D1 + 1 / b.D2 + 1 / b.Ds - 4 / b.D45);
  m.nu2 = m.nu1 * b.D2 / b.D1;
  if (m.nu1 * m.nu2 >= 1.0)
    v.add("D45", num(b.D45) + " N/m",
          "gives nu1 = " + num(m.nu1) + ", nu2 = " + num(m.nu2) + " with nu1*nu2 = " +
              num(m.nu1 * m.nu2) + " >= 1: not a valid material");
  // seed eq. 18, generalised by the bending Poisson term of eq. 16:
  // 1/Hs = 4/H45 - 1/H1 - 1/H2 + 2 mu1/H1
  const double inv_hs = 4 / b.H45 - 1 / b.H1 - 1 / b.H2 + 2 * b.mu1 / b.H1;
  if (!(inv_hs > 0))
    v.add("H45", num(b.H45) + " N*m",
          "gives no positive Hs: 4/H45 = " + num(4 / b.H45) + " must exceed 1/H1 + 1/H2 - 2 mu1/H1 = " +
              num(1 / b.H1 + 1 / b.H2 - 2 * b.mu1 / b.H1) + " 1/(N*m)");
  else
    m.Hs = 1 / inv_hs;
  v.throw_if_any();
  return Fabric(m);
}

Eigen::Matrix3d Fabric::C_membrane() const {
  return orthotropic_tensor(m_.D1, m_.D2, m_.Ds, m_.nu1, m_.nu2);
}

Eigen::Matrix3d Fabric::C_bending() const {
  return orthotropic_tensor(m_.H1, m_.H2, m_.Hs, m_.mu1, m_.mu2);
}

double Fabric::D_theta(double theta_rad) const {
  return off_axis(m_.D1, m_.D2, m_.Ds, m_.nu1, theta_rad);
}

double Fabric::H_theta(double theta_rad) const {
  return off_axis(m_.H1, m_.H2, m_.Hs, m_.mu1, theta_rad);
}

double Fabric::nu_theta(double theta_rad) const {
  // nu_theta = D_theta [nu1 (c^4 + s^4)/D1 - (1/D1 + 1/D2 - 1/Ds) s^2 c^2]
  const double c = std::cos(theta_rad), s = std::sin(theta_rad);
  const double c2 = c * c, s2 = s * s;
  return D_theta(theta_rad) *
         (m_.nu1 * (c2 * c2 + s2 * s2) / m_.D1 - (1 / m_.D1 + 1 / m_.D2 - 1 / m_.Ds) * s2 * c2);
}

double Fabric::D45() const { return D_theta(kPi / 4); }
double Fabric::H45() const { return H_theta(kPi / 4); }

double Fabric::bending_length_m(double theta_rad, double g_m_s2) const {
  return std::cbrt(H_theta(theta_rad) / (m_.rho * g_m_s2));
}

double Fabric::reciprocity_mismatch() const { return mismatch(m_.nu1 * m_.D2, m_.nu2 * m_.D1); }

double Fabric::bending_reciprocity_mismatch() const {
  return mismatch(m_.mu1 * m_.H2, m_.mu2 * m_.H1);
}

std::vector<std::string> Fabric::warnings() const {
  std::vector<std::string> w;
  const double r = reciprocity_mismatch();
  if (r > kReciprocityWarnThreshold)
    w.push_back("tensile data are not reciprocal (seed eq. 5): nu1*D2 = " + num4(m_.nu1 * m_.D2) +
                " N/m vs nu2*D1 = " + num4(m_.nu2 * m_.D1) + " N/m, " +
                format_number(100 * r, 2) +
                " % apart; the membrane tensor uses sqrt(nu1 nu2 D1 D2)/(1 - nu1 nu2)");
  const double rb = bending_reciprocity_mismatch();
  if (rb > kReciprocityWarnThreshold)
    w.push_back("bending data are not reciprocal (seed eq. 6): mu1*H2 = " + num4(m_.mu1 * m_.H2) +
                " N*m vs mu2*H1 = " + num4(m_.mu2 * m_.H1) + " N*m, " +
                format_number(100 * rb, 2) + " % apart");
  return w;
}

}  // namespace fabricdrape
