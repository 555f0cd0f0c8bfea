#!/usr/bin/env python3
"""Timing of the shared Gait10dof18musc trial through the TOML problem (issue 9 item 6).

Usage (repository root, ../shared present, after `cargo build --release`):
    python3 results/static_opt/trial_bench.py [repeats]
Runs `sinew solve problems/so/gait10dof18musc_alpha.toml` once per exponent (2, 3) and thread
count (1, 2), `repeats` times each (default 3), and appends the best run of each to
results/static_opt/bench.jsonl: end-to-end wall time of the process, the phases from
summary.json (model/data load, inverse dynamics, frame construction, SO frame loop, writing),
frames/s of the SO loop and the ratios to OpenSim's SO (issue 9: 16 s for α = 2 idle,
125 s for α = 3 under load, 1321 frames).
"""
import json
import os
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OPENSIM = {2: 16.0, 3: 125.0}


def run(p, threads, out):
    cmd = [os.path.join(ROOT, "target/release/sinew"), "solve",
           "problems/so/gait10dof18musc_alpha.toml", "--out", out,
           "--set", f"static_optimization.exponents=[{p}]",
           "--set", f"static_optimization.threads={threads}",
           "--set", "output.plots=false"]
    t0 = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    s = json.load(open(os.path.join(out, "summary.json")))
    r = s["static_optimization"]["runs"][0]
    return {
        "bench": "static_opt_trial_toml", "exponent": p, "threads": threads,
        "frames": r["frames"], "solved": r["solved"], "max_kkt_scaled": r["max_kkt_scaled"],
        "mean_iterations": r["mean_iterations"], "process_seconds": wall,
        "phases": s["seconds"], "so_seconds": r["solve_seconds"],
        "frames_per_second": r["frames"] / r["solve_seconds"],
        "opensim_seconds": OPENSIM[p],
        "speedup_end_to_end": OPENSIM[p] / wall,
        "speedup_so_loop": OPENSIM[p] / r["solve_seconds"],
        "load_average": os.getloadavg()[0],
    }


def main():
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        for threads in (1, 2):
            for p in (2, 3):
                runs = [run(p, threads, os.path.join(tmp, f"r{p}{threads}{k}")) for k in range(repeats)]
                best = min(runs, key=lambda r: r["process_seconds"])
                best["so_seconds_best"] = min(r["so_seconds"] for r in runs)
                lines.append(best)
                print(f"p={p} threads={threads}: process {best['process_seconds']:.3f} s "
                      f"({best['speedup_end_to_end']:.0f}x), SO loop best {best['so_seconds_best']:.3f} s "
                      f"({OPENSIM[p] / best['so_seconds_best']:.0f}x, "
                      f"{best['frames'] / best['so_seconds_best']:.0f} frames/s), "
                      f"{best['solved']}/{best['frames']} solved, KKT {best['max_kkt_scaled']:.1e}, "
                      f"load {best['load_average']:.1f}")
    with open(os.path.join(ROOT, "results/static_opt/bench.jsonl"), "a") as f:
        for l in lines:
            f.write(json.dumps(l, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
