#include "skelmorph/io/heap.h"

#include <malloc.h>

#include <atomic>

namespace skelmorph::io {
namespace {

constexpr int kPad = 16 << 20, kThreshold = 32 << 20;
std::atomic<std::size_t> gPad{0};

}  // namespace

void tuneHeap() {
  // The threshold first: a refused one changes nothing, and then the pad is not set either
  // (the pad alone would turn the dynamic threshold off and leave it at 128 KiB).
  if (mallopt(M_MMAP_THRESHOLD, kThreshold) == 0) return;
  if (mallopt(M_TOP_PAD, kPad) != 0) gPad = kPad;
}

std::size_t heapPadBytes() {
  return gPad;
}

}  // namespace skelmorph::io
