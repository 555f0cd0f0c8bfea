#!/usr/bin/env python3
"""Recompute, outside Moco's solver, every goal term of a 2D-gait solution written by
moco_gait2d.py, from the formulas in benches/peers/MOCO_GAIT2D.md, and compare with the term
values Moco reported. Also exports the references evaluated on the solution's grid (the exact
numbers sinew must subtract) so sinew's tests can reproduce Moco's objective without splines.

Usage (from the repository root):
  python3 benches/peers/moco_gait2d_goals.py --problem tracking --dir results/gait2d/moco \
      --solution tracking_solution.sto --tracked-states gaitTracking_tracked_states.sto \
      [--export-grid tracking_reference_grid.sto]
  python3 benches/peers/moco_gait2d_goals.py --problem prediction --dir ... --solution ...
Prints one JSON object: our value of each term next to the value in the solution's header.
"""
import argparse
import json
import math
import os

import opensim as osim

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.normpath(os.path.join(REPO, "..", "shared", "opensim", "example2DWalking"))
MODEL = os.path.join(DATA, "2D_gait.osim")
REF_GRF = os.path.join(DATA, "referenceGRF.sto")
GROUPS = [("Right_GRF", ["/contactHeel_r", "/contactFront_r"], "ground_force_r_v"),
          ("Left_GRF", ["/contactHeel_l", "/contactFront_l"], "ground_force_l_v")]


def simpson_weights(t):
    """Quadrature weights on the Hermite-Simpson grid (mesh points at even indices, interval
    midpoints at odd indices): h/6, 4h/6, h/6 per interval, summed where intervals meet."""
    w = [0.0] * len(t)
    for i in range(0, len(t) - 1, 2):
        h = t[i + 2] - t[i]
        w[i] += h / 6.0
        w[i + 1] += 4.0 * h / 6.0
        w[i + 2] += h / 6.0
    return w


def splines(table):
    """Moco's reference splines: GCVSplineSet of the table, degree 5, error variance 0."""
    return osim.GCVSplineSet(table)


def spline_value(ss, name, t):
    return ss.get(name).calcValue(osim.Vector(1, t))


def column(traj, kind, name):
    mat = traj.getStateMat(name) if kind == "state" else traj.getControlMat(name)
    return [float(v) for v in mat]


def state_tracking(traj, times, w, tracked_file, export):
    table = osim.TimeSeriesTable(tracked_file)
    ss = splines(table)
    labels = list(table.getColumnLabels())
    total = 0.0
    grid = {}
    for name in labels:
        y = column(traj, "state", name)
        ref = [spline_value(ss, name, t) for t in times]
        grid[name] = ref
        total += sum(wk * (yk - rk) ** 2 for wk, yk, rk in zip(w, y, ref))
    return total, grid


def contact_forces(model, traj):
    """Per grid point and group: summed sphere-side force of the group's contact elements."""
    st = traj.exportToStatesTrajectory(model)
    forces = []
    for k in range(st.getSize()):
        s = st.get(k)
        model.realizeVelocity(s)
        row = []
        for _, paths, _ in GROUPS:
            f = [0.0, 0.0, 0.0]
            for p in paths:
                c = osim.SmoothSphereHalfSpaceForce.safeDownCast(model.getComponent(p))
                rec = c.getRecordValues(s)
                for i in range(3):
                    f[i] += rec.get(i)
            row.append(f)
        forces.append(row)
    return forces, st


def contact_tracking(model, traj, times, w, grid):
    forces, st = contact_forces(model, traj)
    s0 = st.get(0)
    g = model.get_gravity()
    mg = model.getTotalMass(s0) * math.sqrt(sum(g.get(i) ** 2 for i in range(3)))
    ss = splines(osim.TimeSeriesTable(REF_GRF))
    integral = 0.0
    for gi, (_, _, fid) in enumerate(GROUPS):
        refs = [[spline_value(ss, fid + ax, t) for t in times] for ax in "xyz"]
        for ax, r in zip("xyz", refs):
            grid["%s%s" % (fid, ax)] = r
        for k, t in enumerate(times):
            fm = forces[k][gi]
            # plane projection with normal z: drop the z component of the error
            ex = fm[0] - refs[0][k]
            ey = fm[1] - refs[1][k]
            integral += w[k] * (ex * ex + ey * ey)
        grid["model_" + fid + "x"] = [forces[k][gi][0] for k in range(len(times))]
        grid["model_" + fid + "y"] = [forces[k][gi][1] for k in range(len(times))]
    return integral / mg, mg


def com_displacement(model, traj):
    st = traj.exportToStatesTrajectory(model)
    a, b = st.get(0), st.get(st.getSize() - 1)
    model.realizePosition(a)
    model.realizePosition(b)
    ra = model.calcMassCenterPosition(a)
    rb = model.calcMassCenterPosition(b)
    d = [rb.get(i) - ra.get(i) for i in range(3)]
    return math.sqrt(sum(x * x for x in d)), d


def effort(traj, w, exponent):
    total = 0.0
    for name in traj.getControlNames():
        u = column(traj, "control", name)
        total += sum(wk * abs(uk) ** exponent for wk, uk in zip(w, u))
    return total


def reported_terms(path):
    """Moco writes 'objective_<term>=value' lines into the .sto header."""
    out = {}
    with open(path) as f:
        for line in f:
            if line.startswith("endheader"):
                break
            if line.startswith("objective"):
                k, v = line.strip().split("=", 1)
                out[k] = float(v)
    return out


def write_grid(path, times, grid):
    names = list(grid.keys())
    table = osim.TimeSeriesTable()
    table.setColumnLabels(names)
    for k, t in enumerate(times):
        row = osim.RowVector(len(names))
        for j, n in enumerate(names):
            row[j] = grid[n][k]
        table.appendRow(t, row)
    osim.STOFileAdapter.write(table, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", choices=["tracking", "prediction"], required=True)
    ap.add_argument("--dir", required=True)
    ap.add_argument("--solution", required=True)
    ap.add_argument("--tracked-states", default="gaitTracking_tracked_states.sto")
    ap.add_argument("--export-grid", default=None)
    a = ap.parse_args()
    sol_path = os.path.join(a.dir, a.solution)
    traj = osim.MocoTrajectory(sol_path)
    model = osim.Model(MODEL)
    model.initSystem()
    times = [float(t) for t in traj.getTimeMat()]
    w = simpson_weights(times)
    rec = {"problem": a.problem, "solution": a.solution, "grid_points": len(times),
           "reported": reported_terms(sol_path)}
    dist, d = com_displacement(model, traj)
    rec["com_displacement_m"] = d
    rec["avg_speed_norm"] = dist / (times[-1] - times[0])
    if a.problem == "tracking":
        st, grid = state_tracking(traj, times, w, os.path.join(a.dir, a.tracked_states),
                                  a.export_grid)
        ct, mg = contact_tracking(model, traj, times, w, grid)
        ef = effort(traj, w, 2)
        rec["ours"] = {"state_tracking": st, "control_effort": 10.0 * ef, "contact": ct}
        rec["mg_N"] = mg
        if a.export_grid:
            write_grid(os.path.join(a.dir, a.export_grid), times, grid)
    else:
        ef = effort(traj, w, 3)
        rec["ours"] = {"effort": 10.0 * ef / dist}
    rec["ours"]["total"] = sum(rec["ours"].values())
    print(json.dumps(rec))


if __name__ == "__main__":
    main()
