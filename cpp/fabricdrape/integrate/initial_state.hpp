// Internal to libfabricdrape_cvode: the input checks both integrators share.
#pragma once

#include <Eigen/Core>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/integrate/second_order_problem.hpp"

namespace fabricdrape {
namespace detail {

/// Adds violations for a state (t_s, x_m, v_m_s) that does not fit `problem` (n dofs):
/// wrong sizes, non-finite entries, non-finite t. `masses_kg` is the problem's mass
/// diagonal; its size and positivity are checked too.
void check_state(ViolationList& violations, Eigen::Index n, const Eigen::VectorXd& masses_kg,
                 double t_s, const Eigen::Ref<const Eigen::VectorXd>& x_m,
                 const Eigen::Ref<const Eigen::VectorXd>& v_m_s);

}  // namespace detail
}  // namespace fabricdrape
