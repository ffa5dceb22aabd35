// Which SUNDIALS the integrator library was built against.
#pragma once

#include <string>

#include "fabricdrape/integrate/export.hpp"

namespace fabricdrape {

/// SUNDIALS version string of the linked CVODE, e.g. "6.4.1".
FABRICDRAPE_CVODE_API std::string sundials_version();

}  // namespace fabricdrape
