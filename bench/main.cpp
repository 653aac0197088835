// The benchmarks run the library with the heap the CLI and the Python module set
// (io::tuneHeap, before any thread starts): what users run. Under glibc's defaults a loop
// that makes and frees a few MB a turn can have its heap trimmed and faulted in again every
// turn (docs/performance.md, "A key's edit").
#include <benchmark/benchmark.h>

#include "skelmorph/io/heap.h"

int main(int argc, char** argv) {
  skelmorph::io::tuneHeap();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
