#include "fabricdrape/io/triangle_mesh.hpp"

#include <cmath>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

void validate_triangle_mesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                            const std::string& context) {
  ViolationList v(context);
  if (V.rows() == 0) v.add("V", "0 rows", "must hold at least one vertex");
  if (F.rows() == 0) v.add("F", "0 rows", "must hold at least one triangle");
  // Cap each kind of report so that a broken 1M-vertex mesh gives a readable message.
  constexpr int kMaxReported = 10;
  int bad_coords = 0;
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(V(i, k)) && bad_coords++ < kMaxReported)
        v.add("V(" + std::to_string(i) + "," + std::to_string(k) + ")", format_number(V(i, k)),
              "coordinates must be finite");
  if (bad_coords > kMaxReported)
    v.add("V", std::to_string(bad_coords) + " non-finite coordinates", "(first 10 listed)");
  int bad_index = 0;
  const long long nv = V.rows();
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      if ((F(f, k) < 0 || F(f, k) >= nv) && bad_index++ < kMaxReported)
        v.add("F(" + std::to_string(f) + "," + std::to_string(k) + ")", std::to_string(F(f, k)),
              "must be a vertex index in [0, " + std::to_string(nv) + ")");
  if (bad_index > kMaxReported)
    v.add("F", std::to_string(bad_index) + " out-of-range indices", "(first 10 listed)");
  v.throw_if_any();
}

}  // namespace fabricdrape
