#!/usr/bin/env python3
"""skelmorph.Blender.evaluate from Python against the C++ call it wraps, in one run.

The C++ side is Blender::evaluate(t, curve) into a reused curve, timed inside the module
(Blender._time_cpp); the Python side is Blender.evaluate(t), which returns a fresh (n, 3)
float64 array each call (the curve's points moved into it, no copy). Medians of REPEATS calls
each, alternating, and their ratio. Usage: PYTHONPATH=build/python bench/python_blend.py [N]
"""
import statistics
import sys
import time

import numpy as np

import skelmorph

n = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
repeats = 30
s = np.linspace(0, 1, n)
key0 = np.stack([2 * s, 0 * s, 0 * s], axis=1)
key1 = np.stack([s * np.cos(6 * s), s * np.sin(6 * s), 0.3 * s * s], axis=1)
for method in ("q", "a"):
    b = skelmorph.Blender(key0, key1, method=method)
    b.evaluate(0.37)  # warm
    py, cpp = [], []
    for _ in range(repeats):
        start = time.perf_counter()
        b.evaluate(0.37)
        py.append(time.perf_counter() - start)
        cpp.extend(b._time_cpp(0.37, 1))
    mp, mc = statistics.median(py), statistics.median(cpp)
    print(f"method {method}, {n} points: python {mp * 1e3:.3f} ms, C++ {mc * 1e3:.3f} ms, "
          f"ratio {mp / mc:.3f} (median of {repeats})")
