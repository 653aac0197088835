#include "skelmorph/io/heap.h"

#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace skelmorph::io {
namespace {

constexpr int kPad = 16 << 20, kThreshold = 32 << 20;
std::atomic<std::size_t> gPad{0};

}  // namespace

void tuneHeap() {
  // The user's own choice of either setting (GLIBC_TUNABLES, read by glibc at start-up) is
  // kept: mallopt would override it. The launcher's hugetlb tunable is no such choice.
  if (const char* t = std::getenv("GLIBC_TUNABLES"))
    if (std::strstr(t, "glibc.malloc.mmap_threshold") || std::strstr(t, "glibc.malloc.top_pad"))
      return;
  // The threshold first: a refused one changes nothing, and then the pad is not set either
  // (the pad alone would turn the dynamic threshold off and leave it at 128 KiB).
  if (mallopt(M_MMAP_THRESHOLD, kThreshold) == 0) return;
  if (mallopt(M_TOP_PAD, kPad) != 0) gPad = kPad;
}

std::size_t heapPadBytes() {
  return gPad;
}

}  // namespace skelmorph::io
