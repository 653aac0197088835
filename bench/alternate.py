"""Builds timed in turn on one core: the blend's benchmarks of each binary, medians of 5,
one binary after the other, ROUNDS times (A B C A B C ...), with each round's ratios to the
first binary. A change of load on a shared machine then falls on neighbouring runs alike.
Times are CPU times (TIME=real_time for wall times): on a core other processes also use, the
wall time counts their turns. docs/performance.md "The blend's regression" used it.

  python3 bench/alternate.py ROUNDS LABEL=BINARY [LABEL=BINARY ...]
  (FILTER=REGEX for other benchmarks; CPU=N for another core, default 1)"""
import json
import os
import subprocess
import sys
import tempfile

NAMES = ["BM_BlendQ/1000000", "BM_BlendA/1000000", "BM_LerpBaseline/1000000"]


def medians(binary, filt, field):
    fd, out = tempfile.mkstemp(suffix=".json")
    os.close(fd)
    try:
        subprocess.run(["taskset", "-c", os.environ.get("CPU", "1"), binary,
                        f"--benchmark_filter={filt}", "--benchmark_repetitions=5",
                        "--benchmark_report_aggregates_only=true", f"--benchmark_out={out}",
                        "--benchmark_out_format=json"], check=True, stdout=subprocess.DEVNULL)
        with open(out) as f:
            runs = json.load(f)["benchmarks"]
    finally:
        os.unlink(out)
    return {r["run_name"]: r[field] / 1e3 for r in runs if r.get("aggregate_name") == "median"}


def main():
    if len(sys.argv) < 3 or any("=" not in a for a in sys.argv[2:]):
        sys.exit(__doc__)
    rounds, bins = int(sys.argv[1]), [a.split("=", 1) for a in sys.argv[2:]]
    filt = os.environ.get("FILTER", "BM_(BlendQ|BlendA|LerpBaseline)/1000000$")
    field = os.environ.get("TIME", "cpu_time")
    for r in range(1, rounds + 1):
        res = {}
        for label, binary in bins:
            m = res[label] = medians(binary, filt, field)
            print(f"round {r} {label:10} " + "  ".join(
                f"{n.split('/')[0][3:]} {m.get(n, float('nan')):6.2f} ms" for n in NAMES) +
                f"   Q/lerp {m[NAMES[0]] / m[NAMES[2]]:.2f}"
                f"  A/lerp {m[NAMES[1]] / m[NAMES[2]]:.2f}",
                flush=True)
        ref = bins[0][0]
        for label, _ in bins[1:]:
            print(f"round {r} {label} / {ref}: " + "  ".join(
                f"{n.split('/')[0][3:]} {res[label][n] / res[ref][n]:.3f}" for n in NAMES),
                flush=True)


if __name__ == "__main__":
    main()
