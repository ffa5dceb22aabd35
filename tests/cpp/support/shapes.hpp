// Closed and open test meshes generated in code (no files), outward-oriented.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

namespace fabricdrape::test {

struct Shape {
  Eigen::MatrixX3d V;
  Eigen::MatrixX3i F;
};

inline Shape from_vectors(const std::vector<Eigen::Vector3d>& v,
                          const std::vector<Eigen::Vector3i>& f) {
  Shape s;
  s.V.resize(v.size(), 3);
  s.F.resize(f.size(), 3);
  for (size_t i = 0; i < v.size(); ++i) s.V.row(i) = v[i].transpose();
  for (size_t i = 0; i < f.size(); ++i) s.F.row(i) = f[i].transpose();
  return s;
}

/// Icosahedron subdivided `levels` times, vertices on the sphere of `radius` around `center`.
inline Shape icosphere(int levels, double radius, const Eigen::Vector3d& center = {0, 0, 0}) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<Eigen::Vector3i> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                    {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                    {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                    {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (auto& p : v) p.normalize();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    const auto midpoint = [&](int a, int b) {
      const auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      mid[key] = static_cast<int>(v.size()) - 1;
      return static_cast<int>(v.size()) - 1;
    };
    std::vector<Eigen::Vector3i> g;
    for (const auto& tri : f) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]),
                c = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], a, c});
      g.push_back({tri[1], b, a});
      g.push_back({tri[2], c, b});
      g.push_back({a, b, c});
    }
    f = std::move(g);
  }
  for (auto& p : v) p = center + radius * p;
  return from_vectors(v, f);
}

/// Torus around the z axis: tube centre radius R, tube radius r, nu x nv quads split in two.
inline Shape torus(double R, double r, int nu, int nv) {
  std::vector<Eigen::Vector3d> v;
  std::vector<Eigen::Vector3i> f;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, w = 2 * M_PI * j / nv;
      v.push_back({(R + r * std::cos(w)) * std::cos(u), (R + r * std::cos(w)) * std::sin(u),
                   r * std::sin(w)});
    }
  const auto id = [&](int i, int j) { return ((i + nu) % nu) * nv + (j + nv) % nv; };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      // (u, w) increasing is outward-oriented for this parametrisation.
      f.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      f.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  return from_vectors(v, f);
}

/// Unit cube [0, 1]^3, 12 outward triangles.
inline Shape cube() {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i) v.push_back({double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)});
  std::vector<Eigen::Vector3i> f = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},   // z=0, z=1
                                    {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},   // y=0, y=1
                                    {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};  // x=0, x=1
  return from_vectors(v, f);
}

}  // namespace fabricdrape::test
