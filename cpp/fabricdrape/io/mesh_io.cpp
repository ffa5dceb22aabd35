// The only translation unit of fabricdrape that includes assimp.
#include "fabricdrape/io/mesh_io.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <unordered_map>

namespace fabricdrape {

namespace {

std::string file_context(const std::string& path) { return "mesh file '" + path + "'"; }

[[noreturn]] void fail(const std::string& path, std::string field, std::string value,
                       std::string rule) {
  throw MeshFileError(path, {Violation{std::move(field), std::move(value), std::move(rule)}});
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string join_names(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? ", '" : "'") + names[i] + "'";
  return s.empty() ? "(none)" : s;
}

Eigen::Matrix4d to_eigen(const aiMatrix4x4& m) {
  Eigen::Matrix4d e;
  e << m.a1, m.a2, m.a3, m.a4, m.b1, m.b2, m.b3, m.b4, m.c1, m.c2, m.c3, m.c4, m.d1, m.d2, m.d3,
      m.d4;
  return e;
}

// Key for welding bit-identical positions; -0 and +0 are the same point.
struct PosKey {
  float x, y, z;
  bool operator==(const PosKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PosKeyHash {
  size_t operator()(const PosKey& k) const {
    std::uint32_t b[3];
    const float c[3] = {k.x + 0.0f, k.y + 0.0f, k.z + 0.0f};  // -0 + 0 = +0
    std::memcpy(b, c, sizeof b);
    size_t h = b[0];
    h = h * 0x9E3779B97F4A7C15ull ^ b[1];
    h = h * 0x9E3779B97F4A7C15ull ^ b[2];
    return h;
  }
};

}  // namespace

MeshFileError::MeshFileError(std::string path, std::vector<Violation> violations)
    : InvalidInput(file_context(path), std::move(violations)), path_(std::move(path)) {}

TriangleMesh read_mesh(const std::string& path, const ReadOptions& opts) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    fail(path, "path", path, "file does not exist or is not a regular file");

  const std::string ext = lower_extension(path);
  const bool per_corner_importer = ext == ".obj" || ext == ".stl";
  const bool join = !opts.keep_order;
  const bool weld = !opts.keep_order || per_corner_importer;

  Assimp::Importer importer;
  // Without SBP_REMOVE, FindDegenerates turns degenerate triangles into lines and points
  // that SortByPType then splits into extra meshes (stack notes, "assimp").
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  unsigned flags = aiProcess_Triangulate | aiProcess_GenSmoothNormals | aiProcess_FindDegenerates |
                   aiProcess_SortByPType;
  if (join) flags |= aiProcess_JoinIdenticalVertices;
  // Read raw first and look for NaN/inf before post-processing: JoinIdenticalVertices'
  // spatial sort silently merges a NaN vertex into a finite one (measured with assimp 5.2.5:
  // a face (0, nan-vertex, 2) came back as (0, 0, 1)), so the check must precede it.
  const aiScene* scene = importer.ReadFile(path, 0);
  if (scene == nullptr || scene->mRootNode == nullptr)
    fail(path, "path", path, std::string("assimp cannot read it: ") + importer.GetErrorString());
  {
    ViolationList bad(file_context(path));
    int count = 0;
    for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[m];
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D& a = mesh->mVertices[v];
        if (std::isfinite(a.x) && std::isfinite(a.y) && std::isfinite(a.z)) continue;
        if (count++ < 10)
          bad.add("mesh '" + std::string(mesh->mName.C_Str()) + "' vertex " + std::to_string(v),
                  "(" + format_number(a.x) + ", " + format_number(a.y) + ", " +
                      format_number(a.z) + ")",
                  "coordinates must be finite");
      }
    }
    if (count > 10)
      bad.add("vertices", std::to_string(count) + " non-finite vertices", "(first 10 listed)");
    if (!bad.empty()) throw MeshFileError(path, bad.violations());
  }
  scene = importer.ApplyPostProcessing(flags);
  if (scene == nullptr || scene->mRootNode == nullptr)
    fail(path, "path", path,
         std::string("assimp post-processing failed: ") + importer.GetErrorString());

  // Names a selection may use: mesh names and the names of nodes that hold meshes.
  std::vector<std::string> available;
  const auto add_name = [&](const std::string& n) {
    if (!n.empty() && std::find(available.begin(), available.end(), n) == available.end())
      available.push_back(n);
  };
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) add_name(scene->mMeshes[m]->mName.C_Str());
  std::function<void(const aiNode*)> collect = [&](const aiNode* node) {
    if (node->mNumMeshes > 0) add_name(node->mName.C_Str());
    for (unsigned c = 0; c < node->mNumChildren; ++c) collect(node->mChildren[c]);
  };
  collect(scene->mRootNode);
  const auto selected = [&](const std::string& n) {
    return std::find(opts.mesh_names.begin(), opts.mesh_names.end(), n) != opts.mesh_names.end();
  };

  std::vector<Eigen::Vector3d> verts;
  std::vector<Eigen::Vector3i> faces;
  TriangleMesh out;
  std::vector<int> face_mesh;
  std::function<void(const aiNode*, const Eigen::Matrix4d&)> visit =
      [&](const aiNode* node, const Eigen::Matrix4d& parent) {
        const Eigen::Matrix4d T = parent * to_eigen(node->mTransformation);
        // A mirroring transform reverses the winding; re-wind to keep outward normals.
        const bool mirrored = T.topLeftCorner<3, 3>().determinant() < 0.0;
        const bool node_selected = selected(node->mName.C_Str());
        for (unsigned i = 0; i < node->mNumMeshes; ++i) {
          const aiMesh* mesh = scene->mMeshes[node->mMeshes[i]];
          if (!opts.mesh_names.empty() && !node_selected && !selected(mesh->mName.C_Str()))
            continue;
          if (!(mesh->mPrimitiveTypes & aiPrimitiveType_TRIANGLE)) continue;
          const int mesh_id = static_cast<int>(out.mesh_names.size());
          out.mesh_names.emplace_back(mesh->mName.C_Str());
          std::vector<int> remap(mesh->mNumVertices);
          std::unordered_map<PosKey, int, PosKeyHash> welded;
          for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
            const aiVector3D& a = mesh->mVertices[v];
            if (weld) {
              const auto it = welded.emplace(PosKey{a.x, a.y, a.z}, static_cast<int>(verts.size()));
              remap[v] = it.first->second;
              if (!it.second) continue;
            } else {
              remap[v] = static_cast<int>(verts.size());
            }
            const Eigen::Vector4d h = T * Eigen::Vector4d(a.x, a.y, a.z, 1.0);
            verts.push_back(h.head<3>());
          }
          for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
            const aiFace& face = mesh->mFaces[f];
            if (face.mNumIndices != 3) continue;
            Eigen::Vector3i t(remap[face.mIndices[0]], remap[face.mIndices[1]],
                              remap[face.mIndices[2]]);
            if (mirrored) std::swap(t[1], t[2]);
            faces.push_back(t);
            face_mesh.push_back(mesh_id);
          }
        }
        for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], T);
      };
  visit(scene->mRootNode, Eigen::Matrix4d::Identity());

  if (!opts.mesh_names.empty() && out.mesh_names.empty())
    fail(path, "mesh_names", join_names(opts.mesh_names),
         "no mesh or node of the file has these names; available: " + join_names(available));
  if (faces.empty())
    fail(path, "triangles", "0", "the file holds no triangle (after dropping points and lines)");

  out.V.resize(static_cast<Eigen::Index>(verts.size()), 3);
  for (size_t i = 0; i < verts.size(); ++i) out.V.row(i) = verts[i].transpose();
  out.F.resize(static_cast<Eigen::Index>(faces.size()), 3);
  for (size_t i = 0; i < faces.size(); ++i) out.F.row(i) = faces[i].transpose();
  out.face_mesh = Eigen::Map<const Eigen::VectorXi>(face_mesh.data(),
                                                     static_cast<Eigen::Index>(face_mesh.size()));
  try {
    validate_triangle_mesh(out.V, out.F, file_context(path));
  } catch (const InvalidInput& e) {
    throw MeshFileError(path, e.violations());
  }
  return out;
}

namespace {

// --- writers -------------------------------------------------------------------------------

template <typename T>
void put(std::ostream& os, T x) {  // little-endian machines only (x86-64, arm64)
  os.write(reinterpret_cast<const char*>(&x), sizeof x);
}

std::uint8_t color_byte(double c) {
  return static_cast<std::uint8_t>(std::lround(255.0 * c));
}

void write_obj(std::ostream& os, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
               const WriteOptions& o) {
  char buf[160];
  os << "# fabricdrape write_mesh: " << V.rows() << " vertices, " << F.rows() << " triangles\n";
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    // %.17g: every double survives the text round trip exactly.
    std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g", V(i, 0), V(i, 1), V(i, 2));
    os << buf;
    if (o.colors.rows() > 0) {
      std::snprintf(buf, sizeof buf, " %.9g %.9g %.9g", o.colors(i, 0), o.colors(i, 1),
                    o.colors(i, 2));
      os << buf;
    }
    os << '\n';
  }
  const bool normals = o.normals.rows() > 0;
  for (Eigen::Index i = 0; normals && i < V.rows(); ++i) {
    std::snprintf(buf, sizeof buf, "vn %.17g %.17g %.17g\n", o.normals(i, 0), o.normals(i, 1),
                  o.normals(i, 2));
    os << buf;
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    os << 'f';
    for (int k = 0; k < 3; ++k) {
      const int i = F(f, k) + 1;  // OBJ indices start at 1
      os << ' ' << i;
      if (normals) os << "//" << i;
    }
    os << '\n';
  }
}

void write_ply(std::ostream& os, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
               const WriteOptions& o) {
  const bool normals = o.normals.rows() > 0, colors = o.colors.rows() > 0,
             scalar = o.scalar.size() > 0;
  os << "ply\nformat " << (o.binary ? "binary_little_endian" : "ascii") << " 1.0\n"
     << "comment fabricdrape write_mesh\n"
     << "element vertex " << V.rows() << "\n"
     << "property double x\nproperty double y\nproperty double z\n";
  if (normals) os << "property double nx\nproperty double ny\nproperty double nz\n";
  if (colors) os << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (scalar) os << "property double " << o.scalar_name << "\n";
  os << "element face " << F.rows() << "\nproperty list uchar int vertex_indices\nend_header\n";
  char buf[64];
  const auto num = [&](double x) {
    if (o.binary) {
      put(os, x);
    } else {
      std::snprintf(buf, sizeof buf, " %.17g", x);
      os << buf;
    }
  };
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    for (int k = 0; k < 3; ++k) num(V(i, k));
    for (int k = 0; normals && k < 3; ++k) num(o.normals(i, k));
    for (int k = 0; colors && k < 3; ++k) {
      if (o.binary) put(os, color_byte(o.colors(i, k)));
      else os << ' ' << int(color_byte(o.colors(i, k)));
    }
    if (scalar) num(o.scalar[i]);
    if (!o.binary) os << '\n';
  }
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    if (o.binary) {
      put(os, std::uint8_t{3});
      for (int k = 0; k < 3; ++k) put(os, static_cast<std::int32_t>(F(f, k)));
    } else {
      os << "3 " << F(f, 0) << ' ' << F(f, 1) << ' ' << F(f, 2) << '\n';
    }
  }
}

void write_stl(std::ostream& os, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
               const WriteOptions& o) {
  const auto normal = [&](Eigen::Index f) {
    const Eigen::Vector3d a = V.row(F(f, 0)), b = V.row(F(f, 1)), c = V.row(F(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double l = n.norm();
    return l > 0.0 ? Eigen::Vector3d(n / l) : Eigen::Vector3d::Zero();
  };
  if (o.binary) {
    char header[80] = {};
    std::snprintf(header, sizeof header, "fabricdrape write_mesh binary STL");
    os.write(header, sizeof header);
    put(os, static_cast<std::uint32_t>(F.rows()));
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const Eigen::Vector3d n = normal(f);
      for (int k = 0; k < 3; ++k) put(os, static_cast<float>(n[k]));
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) put(os, static_cast<float>(V(F(f, c), k)));
      put(os, std::uint16_t{0});
    }
  } else {
    char buf[160];
    os << "solid fabricdrape\n";
    for (Eigen::Index f = 0; f < F.rows(); ++f) {
      const Eigen::Vector3d n = normal(f);
      std::snprintf(buf, sizeof buf, "facet normal %.9g %.9g %.9g\n outer loop\n", n[0], n[1], n[2]);
      os << buf;
      for (int c = 0; c < 3; ++c) {
        std::snprintf(buf, sizeof buf, "  vertex %.17g %.17g %.17g\n", V(F(f, c), 0),
                      V(F(f, c), 1), V(F(f, c), 2));
        os << buf;
      }
      os << " endloop\nendfacet\n";
    }
    os << "endsolid fabricdrape\n";
  }
}

void write_glb(const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
               const WriteOptions& o) {
  // aiScene's destructor frees everything below it, so all parts are new[]-allocated.
  aiScene scene;
  scene.mRootNode = new aiNode("fabricdrape");
  scene.mRootNode->mNumMeshes = 1;
  scene.mRootNode->mMeshes = new unsigned[1]{0};
  scene.mNumMaterials = 1;
  scene.mMaterials = new aiMaterial*[1]{new aiMaterial()};
  scene.mNumMeshes = 1;
  scene.mMeshes = new aiMesh*[1]{new aiMesh()};
  aiMesh* m = scene.mMeshes[0];
  m->mName = "mesh";
  m->mMaterialIndex = 0;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mNumVertices = static_cast<unsigned>(V.rows());
  m->mVertices = new aiVector3D[V.rows()];
  for (Eigen::Index i = 0; i < V.rows(); ++i)
    m->mVertices[i] = aiVector3D(static_cast<ai_real>(V(i, 0)), static_cast<ai_real>(V(i, 1)),
                                 static_cast<ai_real>(V(i, 2)));
  if (o.normals.rows() > 0) {
    m->mNormals = new aiVector3D[V.rows()];
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      m->mNormals[i] = aiVector3D(static_cast<ai_real>(o.normals(i, 0)),
                                  static_cast<ai_real>(o.normals(i, 1)),
                                  static_cast<ai_real>(o.normals(i, 2)));
  }
  if (o.colors.rows() > 0) {
    m->mColors[0] = new aiColor4D[V.rows()];
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      m->mColors[0][i] = aiColor4D(static_cast<ai_real>(o.colors(i, 0)),
                                   static_cast<ai_real>(o.colors(i, 1)),
                                   static_cast<ai_real>(o.colors(i, 2)), 1);
  }
  m->mNumFaces = static_cast<unsigned>(F.rows());
  m->mFaces = new aiFace[F.rows()];
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    aiFace& face = m->mFaces[f];
    face.mNumIndices = 3;
    face.mIndices = new unsigned[3];
    for (int k = 0; k < 3; ++k) face.mIndices[k] = static_cast<unsigned>(F(f, k));
  }
  Assimp::Exporter exporter;
  if (exporter.Export(&scene, "glb2", path, 0) != aiReturn_SUCCESS)
    fail(path, "path", path, std::string("assimp cannot write it: ") + exporter.GetErrorString());
}

}  // namespace

void write_mesh(const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                const WriteOptions& opts) {
  validate_triangle_mesh(V, F, "write_mesh '" + path + "'");
  const std::string ext = lower_extension(path);
  ViolationList v("write_mesh '" + path + "'");
  const bool known = ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".glb";
  if (!known) v.add("path", path, "extension must be .obj, .ply, .stl or .glb");
  const std::string nv = std::to_string(V.rows());
  if (opts.normals.rows() != 0 && opts.normals.rows() != V.rows())
    v.add("normals", std::to_string(opts.normals.rows()) + " rows", "must be empty or #V = " + nv);
  if (opts.colors.rows() != 0 && opts.colors.rows() != V.rows())
    v.add("colors", std::to_string(opts.colors.rows()) + " rows", "must be empty or #V = " + nv);
  if (opts.scalar.size() != 0 && opts.scalar.size() != V.rows())
    v.add("scalar", std::to_string(opts.scalar.size()) + " entries", "must be empty or #V = " + nv);
  if (opts.scalar.size() != 0 && known && ext != ".ply")
    v.add("scalar", "given", "per-vertex scalars can only be written to .ply");
  if (ext == ".stl" && (opts.normals.rows() != 0 || opts.colors.rows() != 0))
    v.add("normals/colors", "given", ".stl holds no per-vertex data; use .ply or .obj");
  if (opts.normals.rows() > 0 && !opts.normals.allFinite())
    v.add("normals", "non-finite entries", "must be finite");
  if (opts.scalar.size() > 0 && !opts.scalar.allFinite())
    v.add("scalar", "non-finite entries", "must be finite");
  if (opts.colors.rows() > 0 && !(opts.colors.array() >= 0.0 && opts.colors.array() <= 1.0).all())
    v.add("colors", "entries outside [0, 1] (or NaN)", "must lie in [0, 1]");
  if (opts.scalar_name.empty() ||
      opts.scalar_name.find_first_of(" \t\r\n") != std::string::npos)
    v.add("scalar_name", "'" + opts.scalar_name + "'", "must be one non-empty word");
  v.throw_if_any();

  if (ext == ".glb") {
    write_glb(path, V, F, opts);
    return;
  }
  std::ofstream os(path, std::ios::binary);
  if (!os) fail(path, "path", path, "cannot open the file for writing");
  if (ext == ".obj") write_obj(os, V, F, opts);
  else if (ext == ".ply") write_ply(os, V, F, opts);
  else write_stl(os, V, F, opts);
  os.flush();
  if (!os) fail(path, "path", path, "writing failed (disk full or I/O error)");
}

}  // namespace fabricdrape
