#include "fabricdrape/integrate/sundials_info.hpp"

#include <sundials/sundials_version.h>

namespace fabricdrape {

std::string sundials_version() {
  char buf[32] = {0};
  if (SUNDIALSGetVersion(buf, sizeof buf) != 0) return "unknown";
  return buf;
}

}  // namespace fabricdrape
