// The heap's settings for a process that makes and frees large grids and meshes (glibc).
#pragma once

#include <cstddef>

// Defined in a build with a sanitizer, whose allocator replaces glibc's (mallopt does nothing
// there) and whose checks run at exit: GCC says so with __SANITIZE_*__, clang (14, the
// sanitize build's) only through __has_feature.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define SKELMORPH_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(leak_sanitizer) || __has_feature(memory_sanitizer)
#define SKELMORPH_SANITIZED 1
#endif
#endif

namespace skelmorph::io {

/// Sets glibc's heap to grow 16 MiB at a time (M_TOP_PAD) and to keep blocks up to 32 MiB
/// (M_MMAP_THRESHOLD, the end state of its dynamic threshold, which M_TOP_PAD turns off)
/// instead of mapping each fresh: with transparent huge pages (skelmorph's launcher asks
/// glibc for them) a heap grown by what was asked is faulted in 4 KiB at a time, one grown
/// 16 MiB at a time in 2 MiB pages (docs/performance.md, "The heap's growth").
/// Call early (skelmorph's main: before any thread starts; the Python module: at import): an
/// arena made before grows by the pad from then on. Leaves the heap as it was when the user
/// set either in GLIBC_TUNABLES (glibc.malloc.mmap_threshold, glibc.malloc.top_pad: their
/// choice is kept), when glibc refuses the threshold, and under a sanitizer
/// (SKELMORPH_SANITIZED), whose allocator is not glibc's.
void tuneHeap();

/// What an arena may keep beyond what it holds once tuneHeap() took effect (the pad), 0
/// before or without it: a run's memory budget counts it once an arena (scene::run).
std::size_t heapPadBytes();

}  // namespace skelmorph::io
