#include "skelmorph/skin/user_mesh_binding.h"

#include <cstddef>

namespace skelmorph::skin {

namespace {

// The same curve bit for bit: points and frames.
bool sameCurve(const morph::Curve& a, const morph::Curve& b) {
  if (a.points != b.points || a.frames.size() != b.frames.size()) return false;
  for (std::size_t i = 0; i < a.frames.size(); ++i)
    if (a.frames[i].coeffs() != b.frames[i].coeffs()) return false;
  return true;
}

// Whether every normal is its own vertex's (PLY, NOFF): then one binding turns both.
bool onePerVertex(const UserMesh& mesh) {
  if (mesh.normals.size() != mesh.vertexCount()) return false;
  for (std::size_t k = 0; k < mesh.normalVertex.size(); ++k)
    if (mesh.normalVertex[k] != static_cast<int>(k)) return false;
  return true;
}

AxialBinding bindVertices(const UserMesh& mesh, const morph::Curve& rest,
                          const AxialOptions& options, const std::vector<double>* weights,
                          const io::Interrupter* interrupter) {
  return AxialBinding(mesh.positions, rest, options, onePerVertex(mesh) ? &mesh.normals : nullptr,
                      weights, interrupter);
}

}  // namespace

UserMeshBinding::UserMeshBinding(const UserMesh& mesh, const morph::Curve& rest,
                                 const AxialOptions& options, const std::vector<double>* weights,
                                 const io::Interrupter* interrupter)
    : rest_(rest),
      input_(mesh.positions),
      vertices_(bindVertices(mesh, rest, options, weights, interrupter)),
      normalVertex_(mesh.normalVertex),
      fileNormals_(mesh.normals) {
  if (mesh.normals.empty() || vertices_.hasNormals()) return;
  // Each normal bound where its vertex is, with its vertex's weight: the same place, so the
  // same rotation. One no corner uses is bound anywhere and written back as the file's.
  std::vector<Vec3> at(mesh.normals.size());
  std::vector<double> w;
  if (weights) w.resize(at.size(), 1.0);
  for (std::size_t k = 0; k < at.size(); ++k) {
    const int v = mesh.normalVertex[k];
    at[k] = mesh.positions[v >= 0 ? static_cast<std::size_t>(v) : 0];
    if (weights && v >= 0) w[k] = (*weights)[v];
  }
  normals_.emplace(at, rest, options, &mesh.normals, weights ? &w : nullptr, interrupter);
}

void UserMeshBinding::deform(const AxialPose& pose, std::vector<Vec3>& positions,
                             std::vector<Vec3>& normals, const AxialDeformOptions& options) const {
  positions.resize(vertices_.vertexCount());
  normals.resize(fileNormals_.size());
  if (!normals_) {
    vertices_.deform(pose, positions.data(), normals.empty() ? nullptr : normals.data(), options);
    return;
  }
  AxialDeformOptions quiet = options;
  quiet.folds = nullptr;  // the vertices' folds only
  vertices_.deform(pose, positions.data(), nullptr, options);
  // The normals' binding writes its positions too: they land in a scratch of its own.
  thread_local std::vector<Vec3> at;
  at.resize(normals_->vertexCount());
  normals_->deform(pose, at.data(), normals.data(), quiet);
  for (std::size_t k = 0; k < normals.size(); ++k)
    if (normalVertex_[k] < 0) normals[k] = fileNormals_[k];
}

void UserMeshBinding::deform(const morph::Curve& target, std::vector<Vec3>& positions,
                             std::vector<Vec3>& normals, const AxialDeformOptions& options) const {
  if (sameCurve(target, rest_)) {
    positions = input_;
    normals = fileNormals_;
    return;
  }
  AxialPose p;
  pose(target, p);
  deform(p, positions, normals, options);
}

}  // namespace skelmorph::skin
