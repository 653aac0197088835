"""Prints bench/bench_process.cpp's results (Google Benchmark JSON) as one table: work,
skelmorph, peer, ratio (skelmorph / peer; below 1 skelmorph is faster), peak memory; then
bench/bench_deform.cpp's BM_AxialDeform, one frame of axial deformation against a memcpy of
the bytes it reads and writes (its counter vsMemcpy, the ratio of their times; target 4)."""
import json
import sys

WORK = {
    "BM_ProcessStartup": "start and exit: --help           vs a program linking OpenVDB",
    "BM_ProcessConvolve/20/0": "convolve helix, h 0.002, .vdb    vs OpenVDB union",
    "BM_ProcessConvolve/10/0": "convolve helix, h 0.001, .vdb    vs OpenVDB union",
    "BM_ProcessConvolve/20/1": "convolve helix, h 0.002, +mesh   vs union + volumeToMesh + OBJ",
    "BM_ProcessConvolve/10/1": "convolve helix, h 0.001, +mesh   vs union + volumeToMesh + OBJ",
    "BM_ProcessTube/0": "tube 1e5 x 32, binary PLY        vs VTK tube + vtkPLYWriter",
    "BM_ProcessTube/1": "tube 1e5 x 32, OBJ               vs VTK tube + vtkOBJWriter",
    "BM_AxialDeform/normals:0": "axial deform 1e6 vertices       vs memcpy of its bytes",
    "BM_AxialDeform/normals:1": "axial deform 1e6 v. + normals   vs memcpy of its bytes",
}
AXIAL_TARGET = 4.0  # the deform's target: within 4 times the memcpy (docs/deform.md)

runs = json.load(open(sys.argv[1]))["benchmarks"]
runs_of_scenes = [r for r in runs if r["name"].startswith("BM_ProcessRun")]
runs_of_axial = [r for r in runs if r["name"].startswith("BM_AxialDeform")]
runs = [r for r in runs if not r["name"].startswith(("BM_ProcessRun", "BM_AxialDeform"))]
print(f"{'work':66} {'skelmorph':>10} {'peer':>8} {'ratio':>6} {'peak MB':>8} {'peer MB':>8}")
for r in runs:
    name = r["name"].split("/iterations")[0].replace("/manual_time", "")
    if "error_occurred" in r and r["error_occurred"]:
        print(f"{WORK.get(name, name):66} skipped: {r.get('error_message', '')}")
        continue
    print(f"{WORK.get(name, name):66} {r['skelmorph_s']:9.3f}s {r['peer_s']:7.3f}s "
          f"{r['ratio']:6.2f} {r['peak_MB']:8.0f} {r['peer_peak_MB']:8.0f}")

# BM_AxialDeform: real_time is the deform's (manual time) in time_unit, memcpyMs the copy's,
# vsMemcpy their ratio; it measures no process, so no peak memory.
SECONDS = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
for r in runs_of_axial:
    name = r["name"].split("/iterations")[0].replace("/manual_time", "")
    if r.get("error_occurred"):
        print(f"{WORK.get(name, name):66} skipped: {r.get('error_message', '')}")
        continue
    deform_s = r["real_time"] * SECONDS[r.get("time_unit", "ns")]
    verdict = "within" if r["vsMemcpy"] <= AXIAL_TARGET else "above"
    print(f"{WORK.get(name, name):66} {deform_s:9.4f}s {1e-3 * r['memcpyMs']:7.4f}s "
          f"{r['vsMemcpy']:6.2f} {'-':>8} {'-':>8}  ({verdict} the target {AXIAL_TARGET:g})")

if runs_of_scenes:
    print()
    print(f"{'skelmorph run, one compute thread':40} {'frames':>6} {'run':>8} {'kernels':>8} "
          f"{'outside':>8} {'cpu':>8} {'outside':>8} {'peak MB':>8}")
    for r in runs_of_scenes:
        name = "demo" if "/0/" in r["name"] else "scenes/creature.toml"
        if r.get("error_occurred"):
            print(f"{name:40} skipped: {r.get('error_message', '')}")
            continue
        print(f"{name:40} {r['frames']:6.0f} {r['run_s']:7.2f}s {r['kernels_s']:7.2f}s "
              f"{100 * r['outside_share']:7.0f}% {r['cpu_s']:7.2f}s "
              f"{100 * r['outside_cpu_share']:7.0f}% {r['peak_MB']:8.0f}")
