// The user's own mesh file (skin/user_mesh.h) bound to a rest curve (skin/axial.h): its
// vertices and its normals, each normal turned by the rotation of the vertex it belongs to.
// The one path from a mesh file to its deformed positions and normals, for the command line,
// scenes and the Python module alike.
#pragma once

#include <optional>
#include <vector>

#include "skelmorph/skin/axial.h"
#include "skelmorph/skin/user_mesh.h"

namespace skelmorph::skin {

class UserMeshBinding {
 public:
  /// Binds `mesh`'s vertices to `rest` (as AxialBinding does) and its normals at their
  /// vertices (UserMesh::normalVertex: PLY's and OFF's their own, an OBJ `vn` its first
  /// corner's). `weights`: one a vertex in [0, 1], or nullptr (a normal takes its vertex's).
  /// Throws what AxialBinding throws.
  UserMeshBinding(const UserMesh& mesh, const morph::Curve& rest, const AxialOptions& options = {},
                  const std::vector<double>* weights = nullptr,
                  const io::Interrupter* interrupter = nullptr);

  const AxialBinding& vertices() const { return vertices_; }
  /// Prepares a target curve for deform() (AxialBinding::pose), reusing `pose`'s storage.
  void pose(const morph::Curve& target, AxialPose& pose) const { vertices_.pose(target, pose); }
  /// The deformed positions (one a mesh vertex) and normals (one a mesh normal; a `vn` that no
  /// corner uses keeps the file's), resized to fit: writes into kept vectors, allocating
  /// nothing once they have their size.
  void deform(const AxialPose& pose, std::vector<Vec3>& positions, std::vector<Vec3>& normals,
              const AxialDeformOptions& options = {}) const;
  /// pose() then deform() (allocates a pose).
  void deform(const morph::Curve& target, std::vector<Vec3>& positions, std::vector<Vec3>& normals,
              const AxialDeformOptions& options = {}) const;

 private:
  morph::Curve rest_;
  std::vector<Vec3> input_;  // the mesh's positions, given back for the rest itself
  AxialBinding vertices_;
  std::optional<AxialBinding> normals_;  // normals not one a vertex: bound at their vertices
  std::vector<int> normalVertex_;
  std::vector<Vec3> fileNormals_;  // the file's, for those no corner uses
};

}  // namespace skelmorph::skin
