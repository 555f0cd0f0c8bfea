#!/usr/bin/env python3
"""Right-leg hip, knee and ankle angles and the right foot's vertical GRF of the main job over one
gait cycle (the step and its left/right mirror), against typical values of normal walking.

    python3 results/gait2d/native/normal_gait.py [RUN_DIR]   # default: this folder

Writes normal_gait.png next to this script. Needs numpy and matplotlib (optional for users).

Typical values at the events of the cycle (% from heel strike), approximate, read from the
textbook descriptions of normal walking (Perry J, Burnfield JM (2010) Gait Analysis: Normal and
Pathological Function, 2nd ed.; Winter DA (2009) Biomechanics and Motor Control of Human
Movement, 4th ed., Fig. 4.3), in OpenSim's signs (hip flexion +, knee flexion -, ankle
dorsiflexion +); drawn with +-5 deg (+-0.1 BW) bars. Not checked against the books in this
session.
"""
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

HERE = Path(__file__).resolve().parent
TYPICAL = {
    "hip_flexion": [(0, 30), (50, -10), (85, 35), (100, 30)],
    "knee_angle": [(0, -5), (15, -20), (40, -5), (60, -40), (73, -60), (100, -5)],
    "ankle_angle": [(0, 0), (8, -7), (45, 10), (62, -18), (85, 0)],
    "vgrf": [(12, 1.15), (30, 0.75), (48, 1.1), (60, 0.0)],
}


def sto(path):
    lines = path.read_text().splitlines()
    i = next(k for k, l in enumerate(lines) if l.startswith("endheader"))
    head = lines[i + 1].split("\t")
    rows = np.array([[float(v) for v in l.split("\t")] for l in lines[i + 2 :] if l.strip()])
    return {h: rows[:, j] for j, h in enumerate(head)}


def column(table, suffix):
    return table[next(k for k in table if k.endswith(suffix))]


def main():
    run = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE
    q, g = sto(run / "solution.sto"), sto(run / "grf.sto")
    weight = 75 * 9.80665
    t = q["time"]
    step = t[-1] - t[0]
    tc = np.concatenate([t, t[1:] + step])
    # the right leg over the cycle: its own step, then the left leg's (mirror image)
    def cycle(name, table, scale):
        r = column(table, f"{name}_r/value") if table is q else table[f"ground_force_r_{name}"]
        l = column(table, f"{name}_l/value") if table is q else table[f"ground_force_l_{name}"]
        return np.concatenate([r, l[1:]]) * scale

    fy = cycle("vy", g, 1 / weight)
    tg = np.concatenate([g["time"], g["time"][1:] + step])
    strike = next(k for k in range(len(fy)) if fy[k] > 0.02 and fy[k - 1] <= 0.02)
    t0 = tg[strike]
    pct = lambda tt: ((tt - t0) % (2 * step)) / (2 * step) * 100

    fig, axes = plt.subplots(1, 4, figsize=(16, 3.8))
    panels = [
        ("hip_flexion", "hip flexion (deg)"),
        ("knee_angle", "knee angle (deg)"),
        ("ankle_angle", "ankle angle (deg)"),
        ("vgrf", "vertical GRF (body weights)"),
    ]
    for ax, (name, label) in zip(axes, panels):
        if name == "vgrf":
            x, y, bar = pct(tg), fy, 0.1
        else:
            x, y, bar = pct(tc), cycle(name, q, 180 / np.pi), 5.0
        order = np.argsort(x)
        ax.plot(x[order], y[order], lw=2, label="sinew main job (right leg)")
        px, py = zip(*TYPICAL[name])
        ax.errorbar(px, py, yerr=bar, fmt="o", color="k", ms=4, capsize=3, label="typical normal walking")
        ax.set_xlabel("% gait cycle from right heel strike")
        ax.set_title(label)
        ax.set_xlim(0, 100)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    out = HERE / "normal_gait.png"
    fig.savefig(out, dpi=80)
    print(out)


if __name__ == "__main__":
    main()
