// Reading and writing triangle meshes (mannequins, obstacles, draped cloth, fit maps).
//
// Reading goes through assimp (only mesh_io.cpp includes it); writing of OBJ, PLY and STL is
// done here by hand, because assimp's OBJ exporter re-indexes vertices (it deduplicates them
// in first-use order), which breaks the correspondence between a cloth's nodes and the file.
// GLB is written through assimp's glTF 2 exporter.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "fabricdrape/common/error.hpp"
#include "fabricdrape/io/triangle_mesh.hpp"

namespace fabricdrape {

/// An unreadable, missing or unusable mesh file. what() contains the file's path.
class MeshFileError : public InvalidInput {
 public:
  MeshFileError(std::string path, std::vector<Violation> violations);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// Options of read_mesh.
struct ReadOptions {
  /// Keep only the meshes whose name (or the name of a scene node holding them) is in this
  /// list; empty = merge every mesh. If none matches, read_mesh throws MeshFileError
  /// listing the available names.
  std::vector<std::string> mesh_names;
  /// Keep the file's vertex order where the importer allows it: skip assimp's
  /// JoinIdenticalVertices and the position welding below. Exact for PLY (vertex i of the
  /// result is the file's vertex i, duplicates and unused vertices kept). OBJ and STL
  /// importers emit one vertex per face corner, so for them bit-identical positions are
  /// still welded, giving first-use order (OBJ: the file order only if the file lists its
  /// vertices in first-use order; unused vertices are dropped by assimp).
  bool keep_order = false;
};

/// Reads every triangle of a mesh file (any format assimp 5.2 reads: OBJ, PLY, STL, glTF,
/// FBX, ...), in file units, merging its meshes into one with the scene-graph transforms
/// applied (faces of mirrored instances are re-wound to keep their orientation). Points and
/// lines are dropped (assimp post-processing: Triangulate, JoinIdenticalVertices,
/// GenSmoothNormals, FindDegenerates, SortByPType with AI_CONFIG_PP_SBP_REMOVE =
/// POINT | LINE). Unless keep_order, vertices of one source mesh with bit-identical
/// positions are welded, so texture or normal seams do not cut the surface open.
/// Precision: assimp stores coordinates as float, so values are float-rounded (~6e-8
/// relative).
/// Throws MeshFileError (message contains `path`) if the file is missing, assimp cannot read
/// it (assimp's error text), no mesh matches opts.mesh_names, it holds no triangle, or a
/// coordinate is NaN or infinite.
TriangleMesh read_mesh(const std::string& path, const ReadOptions& opts = {});

/// Options of write_mesh: optional per-vertex data.
struct WriteOptions {
  /// #V x 3 per-vertex normals, or empty. Written to OBJ (vn), PLY (nx ny nz), GLB.
  Eigen::MatrixX3d normals;
  /// #V per-vertex scalar (e.g. contact pressure in Pa for a fit map), or empty. PLY only,
  /// as a double vertex property named `scalar_name`.
  Eigen::VectorXd scalar;
  std::string scalar_name = "quality";  ///< PLY property name (MeshLab reads "quality")
  /// #V x 3 per-vertex colours in [0, 1], or empty. PLY (uchar red green blue), OBJ
  /// ("v x y z r g b", read by assimp and MeshLab), GLB (COLOR_0).
  Eigen::MatrixX3d colors;
  bool binary = true;  ///< PLY and STL: binary little-endian (true) or ASCII (false)
};

/// Writes V (#V x 3) and F (#F x 3) in the format given by the extension of `path`
/// (case-insensitive): .obj (ASCII, 17 significant digits, vertices in the given order),
/// .ply (double coordinates, order kept), .stl (one facet per face, float, no indices: the
/// reader welds by position), .glb (glTF 2 binary through assimp, float).
/// Throws InvalidInput for an invalid mesh, an unknown extension, per-vertex arrays of the
/// wrong size, data the format cannot hold (scalar outside PLY, normals/colours in STL), or
/// colours outside [0, 1]; MeshFileError if the file cannot be written.
void write_mesh(const std::string& path, const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                const WriteOptions& opts = {});

}  // namespace fabricdrape
