#!/usr/bin/env python3
"""Timing of the shared Gait10dof18musc trial through the TOML problem (issue 9 item 6).

Usage (repository root, ../shared present, after `cargo build --release`):
    python3 results/static_opt/trial_bench.py [repeats] [--opensim]
Runs `sinew solve problems/so/gait10dof18musc_alpha.toml` once per exponent (2, 3) and thread
count (1, 2), `repeats` times each (default 3), and appends the best run of each to
results/static_opt/bench.jsonl: end-to-end wall time of the process, the phases from
summary.json (model/data load, inverse dynamics, frame construction, SO frame loop, writing),
frames/s of the SO loop and the ratios to OpenSim's SO. With --opensim, OpenSim 4.6 runs
first in the same session (`tests/oracle/so_oracle.py p dgf --timing-only`, once per
exponent; needs `pip install opensim`) and the ratios use its whole-process wall time and its
AnalyzeTool.run() time; otherwise they use the issue's figures (16 s for α = 2 idle, 125 s for
α = 3 under load, 1321 frames).
"""
import json
import os
import re
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OPENSIM = {2: 16.0, 3: 125.0}


def run_opensim(p):
    """OpenSim's SO on the same trial: (whole-process wall s, AnalyzeTool.run() s)."""
    cmd = ["python3", os.path.join(ROOT, "tests/oracle/so_oracle.py"), str(p), "dgf", "--timing-only"]
    t0 = time.perf_counter()
    out = subprocess.run(cmd, cwd=ROOT, check=True, capture_output=True, text=True).stdout
    wall = time.perf_counter() - t0
    tool = float(re.search(r"SO p=\S+ \(dgf\) ([0-9.]+) s", out).group(1))
    return wall, tool


def run(p, threads, out, opensim):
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
        "opensim_seconds": opensim[p][0],
        "opensim_tool_seconds": opensim[p][1],
        "opensim_source": opensim["source"],
        "speedup_end_to_end": opensim[p][0] / wall,
        "speedup_so_loop": opensim[p][0] / r["solve_seconds"],
        "speedup_tool_vs_frames_and_loop": opensim[p][1] / (s["seconds"]["frames"] + r["solve_seconds"]),
        "load_average": os.getloadavg()[0],
    }


def main():
    args = [a for a in sys.argv[1:] if a != "--opensim"]
    repeats = int(args[0]) if args else 3
    if "--opensim" in sys.argv:
        opensim = {p: run_opensim(p) for p in (2, 3)}
        opensim["source"] = "measured in this run (tests/oracle/so_oracle.py, whole process)"
        for p in (2, 3):
            print(f"OpenSim p={p}: process {opensim[p][0]:.2f} s, AnalyzeTool.run {opensim[p][1]:.2f} s")
    else:
        opensim = {p: (OPENSIM[p], OPENSIM[p]) for p in (2, 3)}
        opensim["source"] = "issue 9 (16 s idle, 125 s under load)"
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        for threads in (1, 2):
            for p in (2, 3):
                runs = [run(p, threads, os.path.join(tmp, f"r{p}{threads}{k}"), opensim)
                        for k in range(repeats)]
                best = min(runs, key=lambda r: r["process_seconds"])
                best["so_seconds_best"] = min(r["so_seconds"] for r in runs)
                lines.append(best)
                best["process_seconds_median"] = sorted(r["process_seconds"] for r in runs)[len(runs) // 2]
                print(f"p={p} threads={threads}: process best {best['process_seconds']:.3f} s "
                      f"({best['speedup_end_to_end']:.0f}x), median {best['process_seconds_median']:.3f} s "
                      f"({opensim[p][0] / best['process_seconds_median']:.0f}x); frames + SO loop "
                      f"{best['speedup_tool_vs_frames_and_loop']:.0f}x OpenSim's tool run; "
                      f"SO loop best {best['so_seconds_best']:.3f} s "
                      f"({opensim[p][0] / best['so_seconds_best']:.0f}x, "
                      f"{best['frames'] / best['so_seconds_best']:.0f} frames/s), "
                      f"{best['solved']}/{best['frames']} solved, KKT {best['max_kkt_scaled']:.1e}, "
                      f"load {best['load_average']:.1f}")
    with open(os.path.join(ROOT, "results/static_opt/bench.jsonl"), "a") as f:
        for l in lines:
            f.write(json.dumps(l, sort_keys=True) + "\n")


if __name__ == "__main__":
    main()
