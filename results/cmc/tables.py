#!/usr/bin/env python3
"""Regenerate tracking.csv, reserves.csv and excitation_correlation.csv of results/cmc from run
directories (see README.md for the commands that make them):

    python3 results/cmc/tables.py target/cmc_runs

expects <dir>/sinew (default settings), <dir>/before (the earlier procedure: dynamics_at =
interval-start, reserve_controls = constant, muscle_weights = max-isometric-force), the
ablations <dir>/reserve_constant, <dir>/dynamics_start, <dir>/weights_f0, <dir>/mean_target,
and <dir>/opensim (benches/peers/opensim_cmc.py). OpenSim's reference outputs are read from
../shared/opensim/Gait10dof18musc/OutputReference/CMC/ResultsCMC.
"""
import json
import os
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
REF = os.path.join(ROOT, "..", "shared", "opensim", "Gait10dof18musc", "OutputReference", "CMC", "ResultsCMC")
NAME = "walk_subject"
T0 = 0.63 - 1e-9


def sto(path):
    lines = open(path).read().splitlines()
    i = next(k for k, l in enumerate(lines) if l.strip().lower() == "endheader")
    labels = [x.strip() for x in lines[i + 1].split("\t")]
    data = np.array([[float(x) for x in l.split()] for l in lines[i + 2:] if l.strip()])
    return labels, data


def col(table, name, times=None):
    labels, data = table
    j = labels.index(name)
    if times is None:
        m = data[:, 0] >= T0
        return data[m, j]
    return np.interp(times, data[:, 0], data[:, j])


def summary(d):
    return json.load(open(os.path.join(d, f"{NAME}_cmc_summary.json")))


def main():
    base = sys.argv[1]
    runs = {k: os.path.join(base, k) for k in
            ["sinew", "before", "reserve_constant", "dynamics_start", "weights_f0", "mean_target"]}
    osim_dir = os.path.join(base, "opensim")
    here = os.path.dirname(os.path.abspath(__file__))
    s = {k: summary(v) for k, v in runs.items()}
    rms = {k: {t["coordinate"]: t for t in v["tracking"]} for k, v in s.items()}
    perr_here, perr_ref = sto(os.path.join(osim_dir, f"{NAME}_pErr.sto")), sto(os.path.join(REF, f"{NAME}_pErr.sto"))
    rows = ["coordinate,unit,sinew_rms,sinew_peak,before_rms,before_peak,rms_reserve_controls_constant,"
            "rms_dynamics_at_interval_start,rms_muscle_weights_max_isometric,rms_force_target_mean,"
            "opensim_run_here_rms,opensim_reference_rms"]
    for c, t in rms["sinew"].items():
        f = 1e3 if t["unit"] == "m" else 1.0
        unit = "mm" if t["unit"] == "m" else "deg"
        g = 1e3 if t["unit"] == "m" else 180 / np.pi
        o = [np.sqrt(np.mean(col(p, c) ** 2)) * g for p in (perr_here, perr_ref)]
        vals = [rms[k][c]["rms"] * f for k in ["sinew"]] + [rms["sinew"][c]["peak"] * f] + \
               [rms["before"][c]["rms"] * f, rms["before"][c]["peak"] * f] + \
               [rms[k][c]["rms"] * f for k in ["reserve_constant", "dynamics_start", "weights_f0", "mean_target"]] + o
        rows.append(f"{c},{unit}," + ",".join(f"{v:.4f}" for v in vals))
    open(os.path.join(here, "tracking.csv"), "w").write("\n".join(rows) + "\n")

    act = sto(os.path.join(osim_dir, f"{NAME}_Actuation_force.sto"))
    rows = ["reserve,coordinate,sinew_peak,sinew_rms,before_peak,opensim_run_here_peak,id_peak"]
    before = {r["reserve"]: r for r in s["before"]["reserves"]}
    for r in s["sinew"]["reserves"]:
        o = np.max(np.abs(col(act, r["reserve"])))
        rows.append(f"{r['reserve']},{r['coordinate']},{r['peak']:.3f},{r['rms']:.3f},"
                    f"{before[r['reserve']]['peak']:.3f},{o:.3f},{r['id_peak']:.3f}")
    open(os.path.join(here, "reserves.csv"), "w").write("\n".join(rows) + "\n")

    ctrl_here, ctrl_ref = sto(os.path.join(osim_dir, f"{NAME}_controls.sto")), sto(os.path.join(REF, f"{NAME}_controls.sto"))
    rows = ["muscle,r_vs_opensim_run_here,r_vs_opensim_reference,before_r_vs_opensim_run_here,"
            "before_r_vs_opensim_reference,r_opensim_here_vs_reference"]
    mine = {k: sto(os.path.join(runs[k], f"{NAME}_controls.sto")) for k in ["sinew", "before"]}
    stats = {k: [] for k in range(5)}
    for m in mine["sinew"][0][1:]:
        if m not in ctrl_ref[0] or m in before:  # reserves are not muscles
            continue
        t = mine["sinew"][1][:, 0]
        x = mine["sinew"][1][:, mine["sinew"][0].index(m)]
        xb = mine["before"][1][:, mine["before"][0].index(m)]
        h, r = col(ctrl_here, m, t), col(ctrl_ref, m, t)
        v = [np.corrcoef(x, h)[0, 1], np.corrcoef(x, r)[0, 1], np.corrcoef(xb, h)[0, 1],
             np.corrcoef(xb, r)[0, 1], np.corrcoef(h, r)[0, 1]]
        for k in range(5):
            stats[k].append(v[k])
        rows.append(m + "," + ",".join(f"{a:.3f}" for a in v))
    rows.append("mean," + ",".join(f"{np.mean(stats[k]):.3f}" for k in range(5)))
    rows.append("count_r_ge_0.7," + ",".join(str(sum(a >= 0.7 for a in stats[k])) for k in range(5)))
    open(os.path.join(here, "excitation_correlation.csv"), "w").write("\n".join(rows) + "\n")


if __name__ == "__main__":
    main()
