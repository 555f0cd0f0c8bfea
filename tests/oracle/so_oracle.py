#!/usr/bin/env python3
"""Run OpenSim 4.6's StaticOptimization (AnalyzeTool) on the shared Gait10dof18musc walk.

Usage (repository root, `pip install opensim==4.6`, ../shared present):
    python3 tests/oracle/so_oracle.py [exponent] [model: dgf|dgf-compliant|millard]
Inputs, as issue 9 item 5 asks: subject01.osim (Millard muscles replaced by
ModOpReplaceMusclesWithDeGrooteFregly2016, the substitution sinew makes, and rigid tendons by
ModOpIgnoreTendonCompliance (`dgf-compliant` keeps compliant tendons, `millard` the original)), reserves gait10dof_Reserve_Actuators.xml, GRF external loads
ExperimentalData/subject01_walk_grf.xml, RRA-adjusted kinematics
RRA/Results/subject_adjusted_Kinematics_q.sto, t in [0.6, 1.9] s, use_muscle_physiology,
coordinates NOT filtered (lowpass -1, as the shared CMC setup does with the same RRA output: it
is an integrator's output, already smooth; with a 6 Hz cutoff OpenSim's Storage::lowpassIIR
resamples the non-uniform RRA rows at their smallest step, ~5e-5 s, i.e. ~26000 frames).
OpenSim then runs on the rows of the file in [0.6, 1.9] s (1321 frames: the 1 ms grid plus the
off-grid integrator steps).
Note: OpenSim's SO applies each muscle as an override actuation a*F_active, so passive fiber
force and damping are absent from its moment balance (tests/static_opt_trial.rs compares with
sinew's passive force set to zero accordingly).
Writes the full OpenSim output to target/so_oracle/ and the rows at multiples of 10 ms to
tests/data/so/opensim_so_p<exponent>_<model>_activation.sto (with --timing-only: into
target/so_oracle/ instead); prints the SO wall time.
"""
import os
import sys
import time

import opensim as osim

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
G = os.path.join(ROOT, "..", "shared", "opensim", "Gait10dof18musc")


TIMING_ONLY = "--timing-only" in sys.argv


def main():
    args = [a for a in sys.argv[1:] if a != "--timing-only"]
    exponent = float(args[0]) if len(args) > 0 else 2.0
    kind = args[1] if len(args) > 1 else "dgf"
    out = os.path.join(ROOT, "target", "so_oracle", f"p{exponent:g}_{kind}")
    os.makedirs(out, exist_ok=True)
    path = os.path.join(G, "subject01.osim")
    if kind in ("dgf", "dgf-compliant"):
        mp = osim.ModelProcessor(path)
        mp.append(osim.ModOpReplaceMusclesWithDeGrooteFregly2016())
        if kind == "dgf":
            # Rigid tendon, the convention of issue 9 and of sinew's ForceModel::Physiology.
            # (Measured: `dgf-compliant` gives a byte-identical activation file, OpenSim's SO
            # uses the inextensible-tendon active force either way.)
            mp.append(osim.ModOpIgnoreTendonCompliance())
        model = mp.process()
    else:
        model = osim.Model(path)
    model_file = os.path.join(out, "model.osim")
    model.printToXML(model_file)

    tool = osim.AnalyzeTool()
    tool.setName("subject01_walk")
    tool.setModelFilename(model_file)
    tool.setReplaceForceSet(False)
    files = osim.ArrayStr()
    files.append(os.path.join(G, "gait10dof_Reserve_Actuators.xml"))
    tool.setForceSetFiles(files)
    tool.setResultsDir(out)
    tool.setInitialTime(0.6)
    tool.setFinalTime(1.9)
    tool.setCoordinatesFileName(os.path.join(G, "RRA", "Results", "subject_adjusted_Kinematics_q.sto"))
    tool.setLowpassCutoffFrequency(-1.0)
    tool.setExternalLoadsFileName(os.path.join(G, "ExperimentalData", "subject01_walk_grf.xml"))
    so = osim.StaticOptimization()
    so.setStartTime(0.6)
    so.setEndTime(1.9)
    so.setActivationExponent(exponent)
    so.setUseMusclePhysiology(True)
    so.setStepInterval(1)
    tool.getAnalysisSet().cloneAndAppend(so)
    setup = os.path.join(out, "setup_SO.xml")
    tool.printToXML(setup)
    tool = osim.AnalyzeTool(setup)  # loads the model, appends the reserves, reads the coordinates
    cwd = os.getcwd()
    os.chdir(os.path.join(G, "ExperimentalData"))  # the loads XML names its .mot relatively
    t0 = time.perf_counter()
    ok = tool.run()
    wall = time.perf_counter() - t0
    os.chdir(cwd)
    if not ok:
        sys.exit("AnalyzeTool failed")
    src = os.path.join(out, "subject01_walk_StaticOptimization_activation.sto")
    fixture = os.path.join(ROOT, "tests", "data", "so", f"opensim_so_p{exponent:g}_{kind}_activation.sto")
    if TIMING_ONLY:  # benchmark runs leave the committed fixtures alone
        fixture = os.path.join(out, "activation_10ms.sto")
    subsample(src, fixture)
    print(f"OpenSim {osim.__version__}: SO p={exponent:g} ({kind}) {wall:.2f} s; wrote {fixture}")


def on_10ms_grid(row):
    t = float(row.split()[0]) * 100.0
    return abs(t - round(t)) < 1e-6


def subsample(src, dst):
    with open(src) as f:
        lines = f.readlines()
    end = next(i for i, l in enumerate(lines) if l.strip() == "endheader")
    head, cols, rows = lines[: end + 1], lines[end + 1], lines[end + 2 :]
    kept = [r for r in rows if r.strip() and on_10ms_grid(r)]
    head = [f"nRows={len(kept)}\n" if h.startswith("nRows") else h for h in head]
    with open(dst, "w") as f:
        f.writelines(head + [cols] + kept)


if __name__ == "__main__":
    main()
