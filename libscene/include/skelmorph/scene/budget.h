// The memory a frame of a scene takes, estimated before anything is built, and the memory a
// run may give its frames in flight.
#pragma once

#include <string>
#include <vector>

#include "skelmorph/scene/evaluate.h"
#include "skelmorph/scene/scene.h"

namespace skelmorph::scene {

/// About how many bytes one frame takes while it is built and written: its curves, tubes,
/// convolution grids and meshes and preview, the largest over the key frames. `run` keeps
/// no more frames in flight than the machine's memory holds.
double frameBytes(const Scene& s, const Timelines& timelines);

/// The tightest memory limit of this process's cgroups, v2 (memory.max) and v1
/// (memory.limit_in_bytes), in bytes; 0 when there is none. A limit on any ancestor of the
/// process's cgroup applies too: SLURM puts a job's --mem on the job's cgroup and runs the
/// task in a child of it.
double cgroupMemoryLimit();

/// Bytes in a GiB (2^30): the unit of `--memory`, `memory=` (scene::memoryBytes) and of the
/// budget's messages.
inline constexpr double kGiB = 1073741824.0;

/// Bytes the frames in flight of a run may take by default: 80 % of the memory available now,
/// and no more than the cgroup's limit (a container or a SLURM job's --mem); 80 % of 4 GiB
/// when neither is known.
double memoryBudget();

/// "1.5 GiB" or "12.0 MiB".
std::string describeBytes(double bytes);

}  // namespace skelmorph::scene