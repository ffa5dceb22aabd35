#include "fabricdrape/cloth/cloth_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "fabricdrape/common/error.hpp"

namespace fabricdrape {

ClothMesh::ClothMesh(int num_nodes, Eigen::MatrixX3i triangles, Corners rest_material_m,
                     std::vector<int> triangle_panel, std::vector<Panel> panels,
                     Eigen::MatrixX2d pattern_uv_m)
    : num_nodes_(num_nodes),
      triangles_(std::move(triangles)),
      rest_(std::move(rest_material_m)),
      tri_panel_(std::move(triangle_panel)),
      panels_(std::move(panels)),
      pattern_uv_(std::move(pattern_uv_m)) {
  ViolationList v("cloth mesh");
  const int nf = num_triangles();
  if (num_nodes_ < 3) v.add("num_nodes", std::to_string(num_nodes_), "must be >= 3");
  if (nf < 1) v.add("triangles", "0 rows", "must have at least one triangle");
  if (rest_.rows() != nf)
    v.add("rest_material_m", std::to_string(rest_.rows()) + " rows",
          "must have one row per triangle (" + std::to_string(nf) + ")");
  if (static_cast<int>(tri_panel_.size()) != nf)
    v.add("triangle_panel", std::to_string(tri_panel_.size()) + " entries",
          "must have one entry per triangle (" + std::to_string(nf) + ")");
  if (panels_.empty()) v.add("panels", "empty", "must name at least one panel");
  if (pattern_uv_.size() != 0 && pattern_uv_.rows() != num_nodes_)
    v.add("pattern_uv_m", std::to_string(pattern_uv_.rows()) + " rows",
          "must be empty or have one row per node (" + std::to_string(num_nodes_) + ")");
  v.throw_if_any();

  std::vector<int> uses(num_nodes_, 0);
  area_.resize(nf);
  constexpr int kMaxReported = 10;
  int reported = 0;
  auto report = [&](std::string field, std::string value, std::string rule) {
    if (reported++ < kMaxReported) v.add(std::move(field), std::move(value), std::move(rule));
  };
  for (int f = 0; f < nf; ++f) {
    const std::string name = "triangles[" + std::to_string(f) + "]";
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      const int i = triangles_(f, k);
      if (i < 0 || i >= num_nodes_) {
        report(name, std::to_string(i), "node index must be in [0, " + std::to_string(num_nodes_) + ")");
        ok = false;
      } else {
        ++uses[i];
      }
    }
    if (ok && (triangles_(f, 0) == triangles_(f, 1) || triangles_(f, 1) == triangles_(f, 2) ||
               triangles_(f, 0) == triangles_(f, 2)))
      report(name, "repeated node", "corners must be three distinct nodes");
    if (tri_panel_[f] < 0 || tri_panel_[f] >= static_cast<int>(panels_.size()))
      report("triangle_panel[" + std::to_string(f) + "]", std::to_string(tri_panel_[f]),
             "panel index must be in [0, " + std::to_string(panels_.size()) + ")");
    const auto r = rest_.row(f);
    const double a = 0.5 * ((r(2) - r(0)) * (r(5) - r(1)) - (r(4) - r(0)) * (r(3) - r(1)));
    area_(f) = a;
    if (!r.allFinite())
      report("rest_material_m[" + std::to_string(f) + "]", "non-finite", "must be finite");
    else if (!(a > 1e-14))
      report("rest_material_m[" + std::to_string(f) + "]", "area " + format_number(a) + " m^2",
             "rest triangles must be counter-clockwise with area > 1e-14 m^2");
  }
  for (int i = 0; i < num_nodes_; ++i)
    if (uses[i] == 0) report("node " + std::to_string(i), "unused", "every node must be in a triangle");
  if (reported > kMaxReported)
    v.add("cloth mesh", std::to_string(reported) + " problems", "only the first 10 are listed");
  v.throw_if_any();

  // Edge topology: the edge opposite corner k joins corners k+1 and k+2.
  std::map<std::pair<int, int>, int> edge_of;
  std::vector<std::pair<int, int>> edges;
  std::vector<std::vector<int>> etris;
  tri_edges_.resize(nf, 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      int a = triangles_(f, (k + 1) % 3), b = triangles_(f, (k + 2) % 3);
      if (a > b) std::swap(a, b);
      auto [it, inserted] = edge_of.emplace(std::make_pair(a, b), static_cast<int>(edges.size()));
      if (inserted) {
        edges.emplace_back(a, b);
        etris.emplace_back();
      }
      etris[it->second].push_back(f);
      tri_edges_(f, k) = it->second;
    }
  const int ne = static_cast<int>(edges.size());
  edges_.resize(ne, 2);
  edge_tris_.resize(ne, 2);
  boundary_node_.assign(num_nodes_, false);
  reported = 0;
  for (int e = 0; e < ne; ++e) {
    edges_(e, 0) = edges[e].first;
    edges_(e, 1) = edges[e].second;
    if (etris[e].size() > 2)
      report("edge (" + std::to_string(edges[e].first) + ", " + std::to_string(edges[e].second) + ")",
             std::to_string(etris[e].size()) + " triangles", "an edge may join at most two triangles");
    edge_tris_(e, 0) = etris[e][0];
    edge_tris_(e, 1) = etris[e].size() > 1 ? etris[e][1] : -1;
    if (etris[e].size() == 1) boundary_node_[edges[e].first] = boundary_node_[edges[e].second] = true;
  }
  v.throw_if_any();
  tri_nbrs_.resize(nf, 3);
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const int e = tri_edges_(f, k);
      tri_nbrs_(f, k) = edge_tris_(e, 0) == f ? edge_tris_(e, 1) : edge_tris_(e, 0);
    }
}

Eigen::VectorXd ClothMesh::lumped_masses_kg(const std::vector<double>& rho_kg_m2_per_panel) const {
  ViolationList v("lumped masses");
  if (rho_kg_m2_per_panel.size() != panels_.size())
    v.add("rho_kg_m2_per_panel", std::to_string(rho_kg_m2_per_panel.size()) + " values",
          "must have one areal density per panel (" + std::to_string(panels_.size()) + ")");
  for (size_t p = 0; p < rho_kg_m2_per_panel.size(); ++p)
    v.require_positive("rho_kg_m2_per_panel[" + std::to_string(p) + "]", rho_kg_m2_per_panel[p],
                       "kg/m^2");
  v.throw_if_any();
  Eigen::VectorXd m = Eigen::VectorXd::Zero(num_nodes_);
  for (int f = 0; f < num_triangles(); ++f) {
    const double share = rho_kg_m2_per_panel[tri_panel_[f]] * area_(f) / 3.0;
    for (int k = 0; k < 3; ++k) m(triangles_(f, k)) += share;
  }
  return m;
}

ClothMesh make_rectangle(double size_x_m, double size_y_m, int nx, int ny,
                         double grain_angle_rad, bool alternating_diagonals) {
  ViolationList v("rectangular cloth");
  v.require_positive("size_x_m", size_x_m, "m");
  v.require_positive("size_y_m", size_y_m, "m");
  if (nx < 2) v.add("nx", std::to_string(nx), "must be >= 2 nodes");
  if (ny < 2) v.add("ny", std::to_string(ny), "must be >= 2 nodes");
  v.require_finite("grain_angle_rad", grain_angle_rad, "rad");
  v.throw_if_any();
  const int nv = nx * ny;
  Eigen::MatrixX2d uv(nv, 2);
  const double dx = size_x_m / (nx - 1), dy = size_y_m / (ny - 1);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) uv.row(j * nx + i) << i * dx, j * dy;
  const int nf = 2 * (nx - 1) * (ny - 1);
  Eigen::MatrixX3i F(nf, 3);
  int f = 0;
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const int a = j * nx + i, b = a + 1, c = a + nx, d = c + 1;
      if (!alternating_diagonals || (i + j) % 2 == 0) {  // diagonal a-d
        F.row(f++) << a, b, d;
        F.row(f++) << a, d, c;
      } else {  // diagonal b-c
        F.row(f++) << a, b, c;
        F.row(f++) << b, d, c;
      }
    }
  // Material coordinates: u along the warp w = (cos t, sin t), v along (-sin t, cos t).
  const double c = std::cos(grain_angle_rad), s = std::sin(grain_angle_rad);
  ClothMesh::Corners rest(nf, 6);
  for (int t = 0; t < nf; ++t)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector2d p = uv.row(F(t, k));
      rest(t, 2 * k) = c * p.x() + s * p.y();
      rest(t, 2 * k + 1) = -s * p.x() + c * p.y();
    }
  return ClothMesh(nv, std::move(F), std::move(rest), std::vector<int>(nf, 0),
                   {Panel{"rectangle", grain_angle_rad}}, std::move(uv));
}

Eigen::MatrixX3d horizontal_sheet(const Eigen::MatrixX2d& pattern_uv_m, double height_m) {
  const Eigen::RowVector2d centre =
      0.5 * (pattern_uv_m.colwise().minCoeff() + pattern_uv_m.colwise().maxCoeff());
  Eigen::MatrixX3d X(pattern_uv_m.rows(), 3);
  for (Eigen::Index i = 0; i < pattern_uv_m.rows(); ++i)
    X.row(i) << pattern_uv_m(i, 0) - centre(0), height_m, centre(1) - pattern_uv_m(i, 1);
  return X;
}

Eigen::VectorXd ClothMesh::rest_edge_lengths_m() const {
  Eigen::VectorXd L = Eigen::VectorXd::Zero(edges_.rows());
  for (Eigen::Index f = 0; f < triangles_.rows(); ++f)
    for (int k = 0; k < 3; ++k) {  // the edge opposite corner k joins corners i and j
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      const double du = rest_(f, 2 * i) - rest_(f, 2 * j), dv = rest_(f, 2 * i + 1) - rest_(f, 2 * j + 1);
      L[tri_edges_(f, k)] = std::sqrt(du * du + dv * dv);
    }
  return L;
}

}  // namespace fabricdrape
