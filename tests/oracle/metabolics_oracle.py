#!/usr/bin/env python3
"""OpenSim 4.6 reference values for sinew's Bhargava et al. (2004) metabolic rate.

Usage (from the repository root, with `pip install opensim==4.6` and ../shared present):
    python3 tests/oracle/metabolics_oracle.py
Reads the sampled states of tests/data/osim/gait2d_states.csv (written by osim_oracle.py), draws
one excitation per muscle and sample (seed 20261221), and writes tests/data/osim/gait2d_metabolics.csv:
  e:<muscle>                       the excitation used (the muscle's control, set with
                                   Model.setControls)
  <variant>|<muscle>               that muscle's metabolic rate (W)
  <variant>|total                  Σ muscles + basal rate 1.2 W/kg · model mass (W)
for two Bhargava2004SmoothedMuscleMetabolics components with use_smoothing = true and OpenSim's
defaults otherwise: `default` (shortening constant 0.25 F), and `force_dependent`
(use_force_dependent_shortening_prop_constant = true).
"""
import os
import sys

import numpy as np
import opensim as osim

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SHARED = os.path.join(ROOT, "..", "shared", "opensim")
DATA = os.path.join(ROOT, "tests", "data", "osim")
FMT = "%.12g"


def main():
    osim_path = os.path.join(SHARED, "example2DWalking", "2D_gait.osim")
    if not os.path.isfile(osim_path):
        sys.exit(f"{osim_path} is absent")
    with open(os.path.join(DATA, "gait2d_states.csv")) as f:
        header = f.readline().strip().split(",")
        rows = np.array([[float(x) for x in l.split(",")] for l in f if l.strip()])
    model = osim.Model(osim_path)
    model.finalizeFromProperties()
    muscles = sorted(m.getName() for m in
                     (osim.Muscle.safeDownCast(c) for c in model.getComponentsList()) if m is not None)
    variants = {"default": False, "force_dependent": True}
    for name, force_dependent in variants.items():
        met = osim.Bhargava2004SmoothedMuscleMetabolics()
        met.setName(name)
        met.set_use_smoothing(True)
        met.set_use_force_dependent_shortening_prop_constant(force_dependent)
        for m in muscles:
            met.addMuscle(m, osim.Muscle.safeDownCast(model.getComponent(f"/{m}")))
        model.addComponent(met)
    model.finalizeConnections()
    state = model.initSystem()
    cs = model.getCoordinateSet()
    rng = np.random.default_rng(20261221)
    exc = rng.uniform(0.02, 1.0, (rows.shape[0], len(muscles)))
    col = {h: i for i, h in enumerate(header)}
    out = []
    for k, r in enumerate(rows):
        for i in range(cs.getSize()):
            c = cs.get(i).getName()
            cs.get(i).setValue(state, float(r[col[f"q:{c}"]]), False)
            cs.get(i).setSpeedValue(state, float(r[col[f"u:{c}"]]))
        for i, m in enumerate(muscles):
            mus = osim.Muscle.safeDownCast(model.getComponent(f"/{m}"))
            mus.setActivation(state, float(r[col[f"a:{m}"]]))
            if not mus.get_ignore_tendon_compliance():
                model.setStateVariableValue(state, f"/{m}/normalized_tendon_force",
                                            float(r[col[f"ft:{m}"]]))
        model.realizeVelocity(state)
        controls = model.updControls(state)
        for i, m in enumerate(muscles):
            mus = osim.Muscle.safeDownCast(model.getComponent(f"/{m}"))
            mus.setControls(osim.Vector(1, float(exc[k, i])), controls)
        model.setControls(state, controls)
        model.realizeDynamics(state)
        for i, m in enumerate(muscles):
            mus = osim.Muscle.safeDownCast(model.getComponent(f"/{m}"))
            assert abs(mus.getControl(state) - exc[k, i]) < 1e-15, (m, mus.getControl(state))
        row = list(exc[k])
        for name in variants:
            met = osim.Bhargava2004SmoothedMuscleMetabolics.safeDownCast(model.getComponent(f"/{name}"))
            per = [met.getMuscleMetabolicRate(state, f"/{m}") for m in muscles]
            row += per + [met.getTotalMetabolicRate(state)]
        out.append(row)
    head = [f"e:{m}" for m in muscles]
    for name in variants:
        head += [f"{name}|{m}" for m in muscles] + [f"{name}|total"]
    with open(os.path.join(DATA, "gait2d_metabolics.csv"), "w") as f:
        f.write(",".join(head) + "\n")
        for r in out:
            f.write(",".join(FMT % x for x in r) + "\n")
    print("OpenSim", osim.__version__, "wrote", os.path.join(DATA, "gait2d_metabolics.csv"))


if __name__ == "__main__":
    main()
