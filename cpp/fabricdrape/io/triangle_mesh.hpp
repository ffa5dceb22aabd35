// A triangle surface as plain arrays: the value that mesh I/O produces and that collision
// and mesh checks consume. Kept free of any geometry library so that io/ (assimp) and
// collision/ (CGAL) meet only on Eigen types.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace fabricdrape {

/// A triangle mesh, possibly merged from several named meshes of one file.
struct TriangleMesh {
  /// #V x 3 vertex positions, in m inside the simulator or in file units straight from a
  /// file (read_mesh does not rescale).
  Eigen::MatrixX3d V;
  /// #F x 3 vertex indices into V; the orientation (counter-clockwise seen from outside)
  /// is the file's.
  Eigen::MatrixX3i F;
  /// Names of the source meshes merged into V/F, in merge order (may hold empty strings:
  /// some formats do not name meshes).
  std::vector<std::string> mesh_names;
  /// #F index into mesh_names: the source mesh of each face.
  Eigen::VectorXi face_mesh;
};

/// Checks that V (#V x 3) and F (#F x 3) form a usable triangle mesh: at least one vertex
/// and one face, finite coordinates, every index in [0, #V). Throws InvalidInput listing
/// every violation (the first 10 of each kind) under `context`.
void validate_triangle_mesh(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F,
                            const std::string& context);

}  // namespace fabricdrape
