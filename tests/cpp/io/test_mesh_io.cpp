#include "fabricdrape/io/mesh_io.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <tuple>

#include "support/shapes.hpp"

using namespace fabricdrape;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("fabricdrape_mesh_io_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// A torus with its vertex order shuffled, so that file order != first-use order.
test::Shape shuffled_torus() {
  test::Shape s = test::torus(0.4, 0.15, 12, 8);
  std::vector<int> perm(s.V.rows());
  for (size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<int>(i);
  std::shuffle(perm.begin(), perm.end(), std::mt19937(3));
  test::Shape t;
  t.V.resize(s.V.rows(), 3);
  for (size_t i = 0; i < perm.size(); ++i) t.V.row(perm[i]) = s.V.row(i);
  t.F = s.F;
  for (int f = 0; f < t.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) t.F(f, k) = perm[s.F(f, k)];
  return t;
}

// Float rounding of assimp (ai_real = float): relative 2^-24 plus an absolute floor.
void expect_same_vertex(const Eigen::RowVector3d& a, const Eigen::RowVector3d& b) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], 6e-8 * std::abs(b[k]) + 1e-30);
}

// Compares a read mesh with the written one up to a vertex permutation: each read vertex
// matches exactly one written vertex (nearest), and the faces map one to one in order.
void expect_equal_up_to_permutation(const TriangleMesh& r, const test::Shape& w) {
  ASSERT_EQ(r.V.rows(), w.V.rows());
  ASSERT_EQ(r.F.rows(), w.F.rows());
  std::vector<int> map(r.V.rows(), -1), used(w.V.rows(), 0);
  for (int i = 0; i < r.V.rows(); ++i) {
    int best = -1;
    double bd = 1e300;
    for (int j = 0; j < w.V.rows(); ++j) {
      const double d = (r.V.row(i) - w.V.row(j)).norm();
      if (d < bd) bd = d, best = j;
    }
    ASSERT_LT(bd, 1e-7);
    map[i] = best;
    ++used[best];
  }
  for (int u : used) ASSERT_EQ(u, 1);
  for (int f = 0; f < r.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) ASSERT_EQ(map[r.F(f, k)], w.F(f, k)) << "face " << f;
}

}  // namespace

TEST(MeshIO, PlyRoundTripKeepsVertexOrderExactlyWithKeepOrder) {
  const test::Shape s = shuffled_torus();
  for (bool binary : {true, false}) {
    const std::string path = (temp_dir() / (binary ? "t_bin.ply" : "t_ascii.ply")).string();
    WriteOptions wo;
    wo.binary = binary;
    write_mesh(path, s.V, s.F, wo);
    ReadOptions ro;
    ro.keep_order = true;
    const TriangleMesh m = read_mesh(path, ro);
    ASSERT_EQ(m.V.rows(), s.V.rows());
    ASSERT_EQ(m.F.rows(), s.F.rows());
    for (int i = 0; i < s.V.rows(); ++i) expect_same_vertex(m.V.row(i), s.V.row(i));
    EXPECT_EQ(m.F, s.F);
    // Without keep_order assimp's PLY reader happens to keep the order too (measured).
    const TriangleMesh d = read_mesh(path);
    EXPECT_EQ(d.F, s.F);
  }
}

TEST(MeshIO, ObjRoundTripIsExactUpToAssimpsFirstUseReordering) {
  const test::Shape s = shuffled_torus();
  const std::string path = (temp_dir() / "t.obj").string();
  write_mesh(path, s.V, s.F);
  for (bool keep : {false, true}) {
    ReadOptions ro;
    ro.keep_order = keep;
    const TriangleMesh m = read_mesh(path, ro);
    expect_equal_up_to_permutation(m, s);
    // assimp's OBJ importer numbers vertices by first use in the faces (documented
    // limitation): vertex 0 of the result is the first corner of face 0.
    EXPECT_EQ(m.F(0, 0), 0);
    expect_same_vertex(m.V.row(0), s.V.row(s.F(0, 0)));
  }
  // The file itself holds the vertices in the given order with 17 digits: parse line 2.
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::getline(in, line);
  double x, y, z;
  ASSERT_EQ(std::sscanf(line.c_str(), "v %lf %lf %lf", &x, &y, &z), 3);
  EXPECT_EQ(x, s.V(0, 0));
  EXPECT_EQ(y, s.V(0, 1));
  EXPECT_EQ(z, s.V(0, 2));
}

TEST(MeshIO, StlRoundTripUpToVertexMerging) {
  const test::Shape s = shuffled_torus();
  for (bool binary : {true, false}) {
    const std::string path = (temp_dir() / (binary ? "t_bin.stl" : "t_ascii.stl")).string();
    WriteOptions wo;
    wo.binary = binary;
    write_mesh(path, s.V, s.F, wo);
    expect_equal_up_to_permutation(read_mesh(path), s);
    ReadOptions ro;
    ro.keep_order = true;  // STL still welds: the format has no shared vertices
    expect_equal_up_to_permutation(read_mesh(path, ro), s);
  }
}

TEST(MeshIO, GlbRoundTrip) {
  const test::Shape s = shuffled_torus();
  const std::string path = (temp_dir() / "t.glb").string();
  write_mesh(path, s.V, s.F);
  const TriangleMesh m = read_mesh(path, {{}, true});
  ASSERT_EQ(m.V.rows(), s.V.rows());
  for (int i = 0; i < s.V.rows(); ++i) expect_same_vertex(m.V.row(i), s.V.row(i));
  EXPECT_EQ(m.F, s.F);
}

TEST(MeshIO, PlyWithNormalsColorsAndScalarIsReadableAndHasTheProperties) {
  const test::Shape s = test::icosphere(1, 1.0);
  WriteOptions wo;
  wo.normals = s.V;  // unit sphere: normal = position
  wo.colors = (s.V.array() * 0.5 + 0.5).matrix();
  wo.scalar = s.V.col(2);
  wo.scalar_name = "pressure_Pa";
  wo.binary = false;
  const std::string path = (temp_dir() / "fit.ply").string();
  write_mesh(path, s.V, s.F, wo);
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("property double pressure_Pa"), std::string::npos);
  EXPECT_NE(text.find("property uchar red"), std::string::npos);
  EXPECT_NE(text.find("property double nx"), std::string::npos);
  const TriangleMesh m = read_mesh(path, {{}, true});
  EXPECT_EQ(m.F, s.F);
  // A scalar cannot go to OBJ; colours must be in [0, 1]; sizes must match.
  EXPECT_THROW(write_mesh((temp_dir() / "x.obj").string(), s.V, s.F, wo), InvalidInput);
  WriteOptions bad;
  bad.colors = Eigen::MatrixX3d::Constant(s.V.rows(), 3, 2.0);
  bad.normals = Eigen::MatrixX3d::Zero(3, 3);
  try {
    write_mesh((temp_dir() / "x.ply").string(), s.V, s.F, bad);
    FAIL();
  } catch (const InvalidInput& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("colors"), std::string::npos) << w;
    EXPECT_NE(w.find("normals = 3 rows"), std::string::npos) << w;
  }
  EXPECT_THROW(write_mesh((temp_dir() / "x.dae").string(), s.V, s.F), InvalidInput);
}

TEST(MeshIO, MultiMeshObjMergesAndSelectsByName) {
  const std::string path = (temp_dir() / "two.obj").string();
  {
    std::ofstream o(path);
    o << "o body\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n"
         "o table\nv 0 0 -1\nv 2 0 -1\nv 0 2 -1\nf 5 6 7\n";
  }
  const TriangleMesh all = read_mesh(path);
  EXPECT_EQ(all.V.rows(), 7);
  EXPECT_EQ(all.F.rows(), 3);
  ASSERT_EQ(all.mesh_names.size(), 2u);
  EXPECT_EQ(all.mesh_names[0], "body");
  EXPECT_EQ(all.mesh_names[1], "table");
  EXPECT_EQ(all.face_mesh, Eigen::Vector3i(0, 0, 1));
  EXPECT_EQ(all.V(all.F(2, 1), 0), 2.0);  // the table's face indexes the table's vertices

  ReadOptions ro;
  ro.mesh_names = {"table"};
  const TriangleMesh table = read_mesh(path, ro);
  EXPECT_EQ(table.V.rows(), 3);
  EXPECT_EQ(table.F.rows(), 1);
  EXPECT_EQ(table.V.col(2).maxCoeff(), -1.0);

  ro.mesh_names = {"chair"};
  try {
    read_mesh(path, ro);
    FAIL();
  } catch (const MeshFileError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("two.obj"), std::string::npos) << w;
    EXPECT_NE(w.find("'chair'"), std::string::npos) << w;
    EXPECT_NE(w.find("available: 'body', 'table'"), std::string::npos) << w;
  }
}

TEST(MeshIO, NodeTransformsAreApplied) {
  // A glTF file with one mesh instanced by two nodes, one translated by +5 in x.
  const std::string path = (temp_dir() / "inst.gltf").string();
  {
    // 3 float vertices (36 bytes) + 3 ushort indices (6 bytes, padded to 8) as base64.
    const float v[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    const unsigned short idx[4] = {0, 1, 2, 0};
    std::string bytes(reinterpret_cast<const char*>(v), 36);
    bytes.append(reinterpret_cast<const char*>(idx), 8);
    static const char* b64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string enc;
    for (size_t i = 0; i < bytes.size(); i += 3) {
      const unsigned n = (unsigned char)bytes[i] << 16 |
                         (i + 1 < bytes.size() ? (unsigned char)bytes[i + 1] << 8 : 0) |
                         (i + 2 < bytes.size() ? (unsigned char)bytes[i + 2] : 0);
      enc += b64[n >> 18 & 63];
      enc += b64[n >> 12 & 63];
      enc += i + 1 < bytes.size() ? b64[n >> 6 & 63] : '=';
      enc += i + 2 < bytes.size() ? b64[n & 63] : '=';
    }
    std::ofstream o(path);
    o << R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0,1]}],
 "nodes":[{"mesh":0,"name":"a"},{"mesh":0,"name":"b","translation":[5,0,0]}],
 "meshes":[{"name":"tri","primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
 "buffers":[{"byteLength":44,"uri":"data:application/octet-stream;base64,)"
      << enc << R"("}],
 "bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":6}],
 "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
  {"bufferView":1,"componentType":5123,"count":3,"type":"SCALAR"}]})";
  }
  const TriangleMesh m = read_mesh(path);
  ASSERT_EQ(m.F.rows(), 2);
  EXPECT_EQ(m.V.col(0).maxCoeff(), 6.0);
  EXPECT_EQ(m.V.col(0).minCoeff(), 0.0);
  ReadOptions ro;
  ro.mesh_names = {"b"};  // select by node name
  const TriangleMesh b = read_mesh(path, ro);
  ASSERT_EQ(b.F.rows(), 1);
  EXPECT_EQ(b.V.col(0).minCoeff(), 5.0);
}

TEST(MeshIO, ErrorsNameTheFile) {
  const auto message = [](const std::string& path) -> std::string {
    try {
      read_mesh(path);
    } catch (const MeshFileError& e) {
      EXPECT_EQ(e.path(), path);
      return e.what();
    } catch (...) {
      return "other exception";
    }
    return "no exception";
  };
  const std::string missing = (temp_dir() / "does_not_exist.obj").string();
  std::string w = message(missing);
  EXPECT_NE(w.find("does_not_exist.obj"), std::string::npos) << w;
  EXPECT_NE(w.find("does not exist"), std::string::npos) << w;

  const std::string garbage = (temp_dir() / "garbage.ply").string();
  {
    std::ofstream o(garbage, std::ios::binary);
    o << "\x01\x02 this is not a mesh \xff\xfe";
  }
  w = message(garbage);
  EXPECT_NE(w.find("garbage.ply"), std::string::npos) << w;
  EXPECT_NE(w.find("assimp cannot read it"), std::string::npos) << w;

  const std::string nan = (temp_dir() / "nan.obj").string();
  {
    std::ofstream o(nan);
    o << "v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n";
  }
  w = message(nan);
  EXPECT_NE(w.find("nan.obj"), std::string::npos) << w;
  EXPECT_NE(w.find("finite"), std::string::npos) << w;

  const std::string empty = (temp_dir() / "points.obj").string();
  {
    std::ofstream o(empty);
    o << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  }
  w = message(empty);
  EXPECT_NE(w.find("points.obj"), std::string::npos) << w;
}
