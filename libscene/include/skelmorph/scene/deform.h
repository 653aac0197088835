// The [[deform]] tables of a scene (docs/deform.md, "In scenes"): each mesh bound once to its rest
// curve (skin::AxialBinding), then deformed on every frame by its skeleton's curve with the
// blend's own moving frames. Binding is done once per run (scene::prepare); a frame only poses
// and deforms, into buffers of its own, so frames run in parallel.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/scene.h"
#include "skelmorph/skin/mesh.h"
#include "skelmorph/skin/user_mesh.h"
#include "skelmorph/skin/user_mesh_binding.h"

namespace skelmorph::scene {

/// A [[deform]] made ready for frames: its mesh's vertices bound to the rest curve.
struct DeformBinding {
  /// The mesh's vertices and normals bound to the rest curve (the curve bound to, with the
  /// frames it was bound in: binding.rest()); each normal turned by its vertex's rotation.
  skin::UserMeshBinding binding;
};
using DeformBindings = std::vector<std::shared_ptr<const DeformBinding>>;

/// The rest curve of `d`: its rest file's points (framed by their own shape, as keys are), or
/// its skeleton's curve on the frame of key `restKey` as scene::evaluate gives every frame's
/// (resampled to the skeleton's samples, the blend's frames, placed under its parent), so that
/// on that frame the mesh is its input exactly.
morph::Curve restCurve(const Scene& s, const Deform& d, const Timelines& timelines);

/// Binds every [[deform]] of `s`, O(V log n) each. Throws SceneError naming the table
/// (file:line:column) when a binding refuses its mesh or rest; io::Interrupted on a stop.
DeformBindings bindDeforms(const Scene& s, const Timelines& timelines,
                           const io::Interrupter* interrupter = nullptr);

/// bindDeforms(s, timelines) from `bound` (the same [[deform]]s bound before skeletons'
/// keys changed): the deforms whose rest is a key of a skeleton flagged in `moved` (one flag a
/// skeleton; those whose curves changed) bound again, the others shared with `bound` (a rest
/// file's binding reads no key). scene::reprepare.
DeformBindings rebindDeforms(const Scene& s, const Timelines& timelines,
                             const DeformBindings& bound, const std::vector<bool>& moved,
                             const io::Interrupter* interrupter = nullptr);

/// A [[deform]]'s mesh on one frame, in the scene's axes (z up; its file turns it to
/// Scene::up).
struct DeformedMesh {
  /// The template: faces, UVs, materials, and the input's positions and normals.
  std::shared_ptr<const skin::UserMesh> mesh;
  std::vector<morph::Vec3> positions;  ///< one per mesh vertex (world units)
  std::vector<morph::Vec3> normals;    ///< one per mesh normal, turned (empty: it has none)
};

/// Deforms `d`'s mesh by `curve` (its skeleton's curve on a frame, with its frames). When the
/// curve is the rest bit for bit (the rest key's frame), the input's positions and normals
/// exactly. Thread-safe. Throws SceneError naming the deform for a curve the binding refuses.
DeformedMesh deformMesh(const Scene& s, const Deform& d, const DeformBinding& b,
                        const morph::Curve& curve, const io::Interrupter* interrupter = nullptr);

/// What binding `d` found, for `skelmorph check`: a line with the mesh, its counts and the
/// rest, then one line per kind of vertex the rule had to decide (ambiguous, folded on the
/// rest, beyond the ends, off every cutting plane) with the first few (vertex indices in file
/// order from 0, arc lengths in world units).
std::vector<std::string> describeBinding(const Scene& s, const Deform& d, const DeformBinding& b);

/// The deformed mesh as triangles (polygons fanned) with area-weighted vertex normals, for
/// the preview's renderer.
skin::Mesh triangulated(const DeformedMesh& m);

}  // namespace skelmorph::scene
