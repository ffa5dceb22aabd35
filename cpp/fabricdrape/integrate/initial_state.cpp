#include "fabricdrape/integrate/initial_state.hpp"

#include <cmath>
#include <string>

namespace fabricdrape {
namespace detail {

namespace {
void check_vector(ViolationList& violations, const char* field, Eigen::Index n,
                  const Eigen::Ref<const Eigen::VectorXd>& a, const char* unit) {
  if (a.size() != n) {
    violations.add(field, "size " + std::to_string(a.size()),
                   "must have num_dofs() = " + std::to_string(n) + " entries");
    return;
  }
  for (Eigen::Index i = 0; i < n; ++i)
    if (!std::isfinite(a[i])) {
      violations.add(std::string(field) + "[" + std::to_string(i) + "]",
                     format_number(a[i]) + " " + unit, "must be finite");
      return;  // one report per vector keeps the message short
    }
}
}  // namespace

void check_state(ViolationList& violations, Eigen::Index n, const Eigen::VectorXd& masses_kg,
                 double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                 const Eigen::Ref<const Eigen::VectorXd>& v_m_s) {
  if (n <= 0) {
    violations.add("problem.num_dofs()", std::to_string(n), "must be > 0");
    return;
  }
  violations.require_finite("t", t_s, "s");
  if (masses_kg.size() != n) {
    violations.add("problem.masses_kg()", "size " + std::to_string(masses_kg.size()),
                   "must have num_dofs() = " + std::to_string(n) + " entries");
  } else {
    for (Eigen::Index i = 0; i < n; ++i)
      if (!(std::isfinite(masses_kg[i]) && masses_kg[i] > 0)) {
        violations.require_positive("problem.masses_kg()[" + std::to_string(i) + "]",
                                    masses_kg[i], "kg");
        break;
      }
  }
  check_vector(violations, "x", n, x_m, "m");
  check_vector(violations, "v", n, v_m_s, "m/s");
}

}  // namespace detail
}  // namespace fabricdrape
