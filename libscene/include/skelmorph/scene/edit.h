// A scene edited without its text: one key curve given new points (a DCC's live keys,
// docs/dcc.md), the scene checked as the parser checks a key's `points`, and its prepared
// form made again for only what depends on that skeleton. A live client that changes a key
// then pays for that skeleton's timeline, not for writing and parsing every key as text and
// preparing the whole animation; what it gets is bit for bit what parsing the same scene
// text and preparing it gives.
#pragma once

#include <cstddef>
#include <vector>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/scene/run.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::scene {

/// `s` with key `key` of skeleton `skeleton` (indices into s.skeletons and its keys) holding
/// `points` (world units; its parent's frame for a child), the key's frame, twist and place
/// in the file kept. Checked as scene::parse checks a key's `points = [...]`: a last point
/// within round-off of the first closes it (morph::snapClosure), then morph::validatePolyline
/// (2 or more points, finite, no edge of zero length: repeated points), the scene's key points
/// against `limits` (counted as the scene holds them: its keys', shapes' and file rests'
/// points, and `samples` more for each when the skeleton resamples), without `samples` the
/// point count of key 0 for every key and shape, and a skeleton that turns open or closed
/// with it (a loop when every key is) the same kind as its shapes and file rests; its tubes
/// follow (TubeOptions::closed). Throws SceneError naming the scene, skeleton and key like
/// "<live>:9:3: skeleton 'arm' key 1 points: ...", or InvalidArgument for indices out of range.
Scene withKeyPoints(const Scene& s, std::size_t skeleton, std::size_t key,
                    std::vector<morph::Vec3> points, const Limits& limits = {});

/// What prepare(edited) gives, from `p` (prepare() of a scene that `edited` differs from only
/// in skeleton `skeleton`'s keys' points, as withKeyPoints makes it): that skeleton's timeline
/// (and mixer) encoded again, the others shared with `p`; the [[deform]] bindings whose rest
/// is a key of that skeleton or of a descendant bound again, the others shared. When a
/// skeleton of `edited` avoids self-intersection, the "avoid" skeletons are encoded again
/// with the scene's own options and their choices made again over the whole animation (a
/// choice reads every skeleton that shares a skin), and every binding is made again. Throws
/// what prepare() throws.
PreparedScene reprepare(const PreparedScene& p, const Scene& edited, std::size_t skeleton,
                        const io::Interrupter* interrupter = nullptr);

}  // namespace skelmorph::scene
