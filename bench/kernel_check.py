"""The kernels against stored medians of this machine type (bench/baseline_cpp2.json).

Runs skelmorph_bench's kernel benchmarks (the blend, the mix, the axial deformation and the
lerp floor; the filter and the repetitions are the baseline file's), medians of the
repetitions interleaved at random so that a change of load on a shared machine falls on all of
them alike, and compares each with its stored median and with a reference timed in the same
run: the blends' CPU time over BM_LerpBaseline's (a plain lerp of two point arrays, no
skelmorph code); the mix's ratio counter (its time over the two-key blend timed in the same
iterations); the deformation's vsMemcpy counter (its time over a memcpy of its bytes). A
kernel is slower when both its ratio and its time are more than `tolerance` above the stored
ones: load slows both sides of a ratio alike (the time moves, the ratio holds), and a
memory-bound reference (the lerp, the memcpy) under other processes' memory traffic moves the
ratio alone; a slower kernel moves both. The blends and the lerp are timed in CPU time, not
wall time: on a core shared with other builds the wall time counts their turns too (the mix
and the deformation time themselves: wall time). A benchmark above
the tolerance is measured once more; if the second run agrees, the check prints REGRESSION
with the figures and exits 1.

  kernel_check.py BENCH_BINARY [--baseline FILE]           check (make bench-peers)
  kernel_check.py BENCH_BINARY --record [--baseline FILE]  store this run as the baseline
  kernel_check.py --json RUN.json [--baseline FILE]        check a run already made

docs/performance.md "Stored medians" says when and how to refresh the baseline."""
import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_BASELINE = os.path.join(HERE, "baseline_cpp2.json")
MS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def machine():
    """This machine's description: CPU model and logical CPUs (what the baseline is of)."""
    model = platform.processor() or "unknown"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": model, "cpus": os.cpu_count()}


def run_bench(binary, spec):
    """Runs the benchmarks of `spec` and returns {name: median record} (its JSON output)."""
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as out:
        path = out.name
    try:
        cmd = [binary, f"--benchmark_filter={spec['filter']}",
               f"--benchmark_repetitions={spec['repetitions']}",
               "--benchmark_enable_random_interleaving=true",
               "--benchmark_report_aggregates_only=true",
               f"--benchmark_out={path}", "--benchmark_out_format=json"]
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        return medians(path)
    finally:
        os.unlink(path)


def medians(path):
    with open(path) as f:
        runs = json.load(f)["benchmarks"]
    return {r["run_name"]: r for r in runs if r.get("aggregate_name") == "median"}


def figures(run, spec):
    """{name: (median ms, ratio)} of the baseline's benchmarks found in `run`."""
    out = {}
    ref = run.get(spec["reference"])
    for name, stored in spec["benchmarks"].items():
        r = run.get(name)
        if r is None or r.get("error_occurred"):
            continue
        if stored["against"] == "reference":
            if ref is None:
                continue
            ms = r[spec["time"]] * MS[r.get("time_unit", "ns")]
            ratio = ms / (ref[spec["time"]] * MS[ref.get("time_unit", "ns")])
        else:  # a counter of the benchmark's own: its time over a reference timed alongside
            ms = r["real_time"] * MS[r.get("time_unit", "ns")]
            ratio = r[stored["against"]]
        out[name] = (ms, ratio)
    return out


def compare(fig, spec):
    """Prints the table; returns the names whose ratio is above the stored one + tolerance."""
    tol = spec["tolerance"]
    print(f"kernels against {os.path.basename(spec['path'])} ({spec['machine']['cpu']}, "
          f"{spec['machine']['cpus']} CPUs), tolerance +{100 * tol:.0f} % on the times and the "
          "ratios")
    print(f"{'benchmark':38} {'ms':>8} {'stored':>8} {'change':>7} {'ratio':>7} {'stored':>7} "
          f"{'change':>7}")
    slow = []
    for name, stored in spec["benchmarks"].items():
        against = spec["reference"] if stored["against"] == "reference" else stored["against"]
        if name not in fig:
            print(f"{name:42} not in this run (nothing to compare)")
            continue
        ms, ratio = fig[name]
        change = ratio / stored["ratio"] - 1
        change_ms = ms / stored["median_ms"] - 1
        verdict = ""
        if change > tol and change_ms > tol:
            verdict = "  REGRESSION?"
            slow.append(name)
        print(f"{name:38} {ms:8.3f} {stored['median_ms']:8.3f} {100 * change_ms:+6.1f}% "
              f"{ratio:7.3f} {stored['ratio']:7.3f} {100 * change:+6.1f}%{verdict}   "
              f"({stored.get('ratio_is', 'over ' + against)})")
    return slow


def record(fig, run, spec, path):
    ref = run[spec["reference"]]
    spec["machine"] = machine()
    spec["reference_median_ms"] = round(ref[spec["time"]] * MS[ref.get("time_unit", "ns")], 4)
    for name, stored in spec["benchmarks"].items():
        if name not in fig:
            sys.exit(f"kernel_check: {name} is not in this run; nothing recorded")
        stored["median_ms"] = round(fig[name][0], 4)
        stored["ratio"] = round(fig[name][1], 4)
    spec.pop("path")
    with open(path, "w") as f:
        json.dump(spec, f, indent=2)
        f.write("\n")
    print(f"kernel_check: recorded {len(fig)} medians in {path}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("binary", nargs="?", help="build/bench/skelmorph_bench")
    ap.add_argument("--json", help="a run already made (Google Benchmark JSON, aggregates)")
    ap.add_argument("--baseline", default=DEFAULT_BASELINE)
    ap.add_argument("--record", action="store_true", help="store this run as the baseline")
    args = ap.parse_args()
    if not args.binary and not args.json:
        ap.error("give the bench binary or --json RUN.json")
    try:
        with open(args.baseline) as f:
            spec = json.load(f)
    except (OSError, ValueError) as e:
        sys.exit(f"kernel_check: cannot read the baseline {args.baseline}: {e}")
    spec["path"] = args.baseline
    run = medians(args.json) if args.json else run_bench(args.binary, spec)
    fig = figures(run, spec)
    if args.record:
        record(fig, run, spec, args.baseline)
        return 0
    here = machine()
    if here != spec["machine"]:
        print(f"kernel_check: this machine ({here['cpu']}, {here['cpus']} CPUs) is not the "
              f"baseline's: the ratios are compared, but a difference may be the machine's")
    slow = compare(fig, spec)
    if slow and args.binary:
        print(f"kernel_check: {', '.join(slow)} above the tolerance; measuring again")
        again = figures(run_bench(args.binary, spec), spec)
        slow2 = compare(again, spec)
        slow = [n for n in slow if n in slow2]
    if slow:
        for name in slow:
            b = spec["benchmarks"][name]
            ms, ratio = (again if args.binary else fig)[name]
            print(f"REGRESSION: {name} {ms:.3f} ms ({100 * (ms / b['median_ms'] - 1):+.1f} %), "
                  f"{ratio:.3f}x its reference ({100 * (ratio / b['ratio'] - 1):+.1f} %); "
                  f"stored {b['median_ms']:.3f} ms, {b['ratio']:.3f}x, tolerance "
                  f"+{100 * spec['tolerance']:.0f} %")
        return 1
    print("kernel_check: no kernel above both its stored time and ratio + tolerance")
    return 0


if __name__ == "__main__":
    sys.exit(main())
