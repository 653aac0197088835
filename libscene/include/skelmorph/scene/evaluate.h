// A scene's skeletons on a frame: the scene's animation prepared once (scene::Timelines: the
// key curves encoded into timelines, the blend shapes into mixers), then evaluated at any
// frame, whole or fractional, and placed in the parents' frames.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "skelmorph/io/interrupter.h"
#include "skelmorph/morph/curve.h"
#include "skelmorph/morph/mix.h"
#include "skelmorph/morph/timeline.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::scene {

/// The animation of a scene, prepared once (buildTimelines, scene::prepare): every skeleton's
/// keys encoded into a morph::Timeline and, for a skeleton with blend shapes, its key and
/// shapes encoded into a morph::Mixer. Everything that evaluates frames of the scene
/// (evaluate, frameBytes, the self-intersection checks, the outputs, the preview, the run)
/// reads this value: nothing is encoded again per frame. Move-only (share() gives a copy
/// holding the same encoded skeletons, each replaced only by its own rebuild); const use is
/// thread-safe.
class Timelines {
 public:
  Timelines() = default;
  Timelines(Timelines&&) = default;
  Timelines& operator=(Timelines&&) = default;
  Timelines(const Timelines&) = delete;
  Timelines& operator=(const Timelines&) = delete;
  /// The same skeletons' timelines and mixers, shared, not copied (O(skeletons)): a rebuild
  /// of one replaces it in this value alone (scene::reprepare).
  Timelines share() const {
    Timelines t;
    t.skeletons_ = skeletons_;
    return t;
  }
  /// Skeletons prepared, one per skeleton of the scene it was built for.
  std::size_t size() const { return skeletons_.size(); }
  /// Skeleton i's timeline (a skeleton with blend shapes: the one of its key, unused by
  /// evaluate).
  const morph::Timeline& timeline(std::size_t i) const { return skeletons_.at(i)->timeline; }
  /// Skeleton i's blend shapes (its key the base); nullptr when it has none.
  const morph::Mixer* mixer(std::size_t i) const {
    const std::optional<morph::Mixer>& m = skeletons_.at(i)->mixer;
    return m ? &*m : nullptr;
  }
  /// Encodes skeleton i of `s` again, after its options changed (the "avoid" choices,
  /// scene::avoidSelfIntersections) or a key did (scene::reprepare). Throws SceneError naming it;
  /// `interrupter` as below.
  void rebuild(const Scene& s, std::size_t i, const io::Interrupter* interrupter = nullptr);
  /// As above, where `before` is the scene skeleton i was last built from (the caller's
  /// promise: nothing else can tell): its keys whose points are those of `before`'s bit for
  /// bit (same key, same `samples`; -0.0 is not 0.0) keep their resampled points
  /// (morph::Timeline::resampledKeys), not resampled again. Bit for bit the same timeline;
  /// what a key's edit or another blend option costs is then that skeleton's encoding and
  /// the edited keys' resampling alone.
  void rebuild(const Scene& s, std::size_t i, const Scene& before,
               const io::Interrupter* interrupter = nullptr);

 private:
  struct Entry {
    morph::Timeline timeline;
    std::optional<morph::Mixer> mixer;
  };
  static std::shared_ptr<const Entry> build(const Scene& s, std::size_t i,
                                            const io::Interrupter* interrupter,
                                            const std::vector<morph::KeyPoints>& resampled = {});
  friend Timelines buildTimelines(const Scene& s, const io::Interrupter* interrupter);
  std::vector<std::shared_ptr<const Entry>> skeletons_;  // immutable once built: shared
};

/// Every skeleton's timeline (its keys encoded once) and mixer (its blend shapes encoded once,
/// and mixed at every frame and half frame a run evaluates, so that a weight that would shrink
/// an edge to nothing is refused here). Throws SceneError naming the skeleton. `interrupter`
/// is polled while a loop's timeline is built (seconds for hundreds of points).
Timelines buildTimelines(const Scene& s, const io::Interrupter* interrupter = nullptr);

/// The skeleton curves of every skeleton at `frame` (hierarchy applied: a child lives in its
/// parent's frame at its attachment point), in scene order. A frame is the timelines' time
/// and the sliders' (frame 12.5 lies half way from 12 to 13), whole or not; frames outside
/// the keys hold the first or last key. `frame` must be finite (scene::requireFrame, scene/run.h,
/// checks it and the scene's range). Throws SceneError when blend shapes cannot be mixed there.
std::vector<morph::Curve> evaluate(const Scene& s, const Timelines& timelines, double frame);

/// The skeleton curves a convolution skin blends, with its radius field.
std::vector<vdb::ConvolutionCurve> convolutionCurves(const Convolution& c,
                                                     const std::vector<morph::Curve>& curves);

}  // namespace skelmorph::scene
