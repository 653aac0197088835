"""The module sets glibc's heap as the command line does (io::tuneHeap at import, docs/python.md
"Memory"): the megabytes of a frame's arrays come back from the heap call after call instead
of being mapped afresh and faulted in page by page. Counted, not timed: the minor page
faults of repeated calls against the pages their arrays take."""
import os
import resource
import subprocess
import sys

import numpy as np
import pytest

import skelmorph


@pytest.mark.skipif(skelmorph._skelmorph._heap_pad_bytes == 0,
                    reason="the heap left as it was (the user's own GLIBC_TUNABLES, a "
                           "sanitizer's allocator)")
def test_repeated_tubes_reuse_the_heap_instead_of_faulting_fresh_pages():
    u = np.linspace(0, 1, 10000)
    curve = np.stack([np.cos(20 * u), np.sin(20 * u), 2 * u], 1)
    for _ in range(2):  # the heap grows to its size once
        skelmorph.tube(curve, 0.1, sides=16)
    calls, pages = 6, 0
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(calls):
        t = skelmorph.tube(curve, 0.1, sides=16)
        pages += sum(a.nbytes for a in (t.vertices, t.normals, t.faces, t.uv)) // 4096
        del t
    faults = resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before
    assert faults < 0.1 * pages, (faults, pages)


def test_the_users_own_heap_tunables_are_kept():
    env = dict(os.environ,
               GLIBC_TUNABLES="glibc.malloc.mmap_threshold=4096:glibc.malloc.top_pad=0")
    out = subprocess.run([sys.executable, "-c", "import skelmorph; print(skelmorph._skelmorph._heap_pad_bytes)"],
                         env=env, capture_output=True, text=True, check=True).stdout
    assert out.strip() == "0"
