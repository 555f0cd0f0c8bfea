#!/usr/bin/env python3
"""Peer benchmark: OpenSim 4.6's CMCTool on the shared Gait10dof18musc CMC setup.

Usage (repository root, `pip install opensim==4.6`, ../shared present):
    python3 benches/peers/opensim_cmc.py [out_dir]
Runs ../shared/opensim/Gait10dof18musc/CMC/walk_Setup_CMC.xml unchanged (subject01.osim with
its Millard2012EquilibriumMuscles, gait10dof_Reserve_Actuators.xml, GRF external loads, RRA
kinematics, tasks gait10dof_Kinematics_Tracking_Tasks.xml, t in [0.6, 1.9] s, cmc_time_window
0.005 s, fast target) except for the results directory (default target/opensim_cmc/), and
prints one JSON line with the wall time of CMCTool.run() (model loading included, as a user
running `opensim-cmd run-tool` would see it).
"""
import json
import os
import sys
import time

import opensim as osim

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SETUP = os.path.join(ROOT, "..", "shared", "opensim", "Gait10dof18musc", "CMC", "walk_Setup_CMC.xml")


def main():
    out = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "opensim_cmc"))
    os.makedirs(out, exist_ok=True)
    setup_dir = os.path.dirname(os.path.abspath(SETUP))
    cwd = os.getcwd()
    os.chdir(setup_dir)  # the setup's relative paths are resolved from its folder
    try:
        t0 = time.perf_counter()
        tool = osim.CMCTool(SETUP)
        tool.setResultsDir(out)
        ok = tool.run()
        wall = time.perf_counter() - t0
    finally:
        os.chdir(cwd)
    print(json.dumps({"tool": "opensim-4.6-CMCTool", "ok": bool(ok), "wall_s": round(wall, 3),
                      "results": out, "opensim": osim.__version__}))


if __name__ == "__main__":
    main()
