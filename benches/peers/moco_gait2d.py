#!/usr/bin/env python3
"""Moco 4.6 peer for the 2D-gait benchmark of issue 6 (items 7-8): the half-gait-cycle tracking
and predictive problems on shared/opensim/example2DWalking/2D_gait.osim, solved with
MocoCasADiSolver at Moco's defaults except for the settings issue 6 names (mesh intervals,
tolerances 1e-4, max 1000 iterations). See benches/peers/MOCO_GAIT2D.md for what each goal computes.

Never import casadi in this process (the opensim wheel bundles its own CasADi).
Prints one JSON object per solved problem on stdout, as a line starting with '{"problem"'. OpenSim's
and Ipopt's logs also go to stdout, so extract the JSON with `grep '^{"problem"'`.

Usage (from the repository root):
  python3 benches/peers/moco_gait2d.py --problem both --intervals 50 --out /tmp/moco50
  python3 benches/peers/moco_gait2d.py --problem prediction --guess /tmp/moco50/tracking_solution.sto
  python3 benches/peers/moco_gait2d.py --problem metabolic --out /tmp/moco50met
    (example2DWalkingMetabolics: tracking with the metabolic cost of transport)
"""
import argparse
import json
import math
import os
import sys
import time

import opensim as osim

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.normpath(os.path.join(REPO, "..", "shared", "opensim", "example2DWalking"))
MODEL = os.path.join(DATA, "2D_gait.osim")
REF_COORDS = os.path.join(DATA, "referenceCoordinates.sto")
REF_GRF_XML = os.path.join(DATA, "referenceGRF.xml")
# Issue 6 states tf = 0.47008941 s (the last row of referenceCoordinates.sto). The 6 Hz filter
# first resamples the (not exactly uniform) table to interval 0.00959366 s, whose last sample is
# 0.4700893399999975 s, and MocoTrack refuses any final time past the filtered reference. So the
# times are left unset: MocoTrack then takes [first, last] of the filtered reference (7e-8 s less).
DEG = math.pi / 180.0

# Coordinate bounds shared by both problems (issue 6 item 7), radians / metres.
COORD_BOUNDS = [
    ("/jointset/groundPelvis/pelvis_tilt/value", -20 * DEG, -10 * DEG),
    ("/jointset/groundPelvis/pelvis_tx/value", 0.0, 1.0),
    ("/jointset/groundPelvis/pelvis_ty/value", 0.75, 1.25),
    ("/jointset/hip_l/hip_flexion_l/value", -10 * DEG, 60 * DEG),
    ("/jointset/hip_r/hip_flexion_r/value", -10 * DEG, 60 * DEG),
    ("/jointset/knee_l/knee_angle_l/value", -50 * DEG, 0.0),
    ("/jointset/knee_r/knee_angle_r/value", -50 * DEG, 0.0),
    ("/jointset/ankle_l/ankle_angle_l/value", -15 * DEG, 25 * DEG),
    ("/jointset/ankle_r/ankle_angle_r/value", -15 * DEG, 25 * DEG),
    ("/jointset/lumbar/lumbar/value", 0.0, 20 * DEG),
]


def mirror(path):
    """Swap the side suffix of every path element ('hip_r' -> 'hip_l'); None if no element has one."""
    parts = path.split("/")
    out, changed = [], False
    for p in parts:
        if p.endswith("_r"):
            out.append(p[:-2] + "_l")
            changed = True
        elif p.endswith("_l"):
            out.append(p[:-2] + "_r")
            changed = True
        else:
            out.append(p)
    return "/".join(out) if changed else None


def symmetry_goal(model):
    """Half-cycle symmetry: final state of one side equals initial state of the other side."""
    goal = osim.MocoPeriodicityGoal("symmetryGoal")
    model.initSystem()
    names = model.getStateVariableNames()
    pairs = []
    for i in range(names.getSize()):
        s = names.get(i)
        if not s.startswith("/jointset"):
            continue
        m = mirror(s)
        if m is not None:
            pairs.append((s, m))
        elif not s.endswith("pelvis_tx/value"):
            pairs.append((s, s))
    # Muscle activations, found by state name: Model.getMuscles() is empty for this model's
    # DeGrooteFregly2016Muscles in the 4.6 Python bindings.
    for i in range(names.getSize()):
        s = names.get(i)
        if s.endswith("/activation"):
            m = mirror(s)
            pairs.append((s, m if m is not None else s))
    for a, b in pairs:
        goal.addStatePair(osim.MocoPeriodicityGoalPair(a, b))
    goal.addControlPair(osim.MocoPeriodicityGoalPair("/lumbarAct"))
    return goal, pairs


def apply_bounds(problem):
    for name, lo, hi in COORD_BOUNDS:
        problem.setStateInfo(name, [lo, hi])


MAX_ITER = [1000]


def configure_solver(solver, intervals):
    solver.set_num_mesh_intervals(intervals)
    solver.set_verbosity(2)
    solver.set_optim_solver("ipopt")
    solver.set_optim_convergence_tolerance(1e-4)
    solver.set_optim_constraint_tolerance(1e-4)
    solver.set_optim_max_iterations(MAX_ITER[0])


def solver_settings(solver):
    keys = ["num_mesh_intervals", "transcription_scheme", "multibody_dynamics_mode",
            "optim_hessian_approximation", "parallel", "optim_finite_difference_scheme",
            "optim_sparsity_detection", "minimize_implicit_auxiliary_derivatives",
            "implicit_auxiliary_derivatives_weight", "minimize_implicit_multibody_accelerations",
            "scale_variables_using_bounds", "interpolate_control_mesh_interior_points",
            "enforce_constraint_derivatives", "kinematic_constraint_method",
            "optim_convergence_tolerance", "optim_constraint_tolerance", "optim_max_iterations",
            "optim_solver", "optim_ipopt_print_level", "output_interval"]
    out = {}
    for k in keys:
        try:
            out[k] = solver.getPropertyByName(k).toString()
        except Exception as e:  # property absent in this Moco version
            out[k] = "n/a (%s)" % type(e).__name__
    return out


def new_track(name, model, state_weight):
    """A MocoTrack of the 6 Hz low-passed reference coordinates and their speeds, with the
    tracked states as the guess (as Moco's example2DWalking and its metabolic variant)."""
    track = osim.MocoTrack()
    track.setName(name)
    track.setModel(osim.ModelProcessor(model))
    # Build the processor step by step: a chained temporary (`A | B`) crashes SWIG in 4.6.
    ref = osim.TableProcessor(REF_COORDS)
    ref.append(osim.TabOpLowPassFilter(6))
    track.setStatesReference(ref)
    track.set_states_global_tracking_weight(state_weight)
    track.set_allow_unused_references(True)
    track.set_track_reference_position_derivatives(True)
    track.set_apply_tracked_states_to_guess(True)
    return track


def build_tracking(intervals):
    track = new_track("gaitTracking", MODEL, 1.0)
    track.set_control_effort_weight(10.0)
    study = track.initialize()
    problem = study.updProblem()
    model = osim.Model(MODEL)
    goal, pairs = symmetry_goal(model)
    problem.addGoal(goal)
    effort = osim.MocoControlGoal.safeDownCast(problem.updGoal("control_effort"))
    effort.setWeight(10.0)
    contact = osim.MocoContactTrackingGoal("contact", 1.0)
    contact.setExternalLoadsFile(REF_GRF_XML)
    right = osim.StdVectorString()
    right.append("contactHeel_r")
    right.append("contactFront_r")
    left = osim.StdVectorString()
    left.append("contactHeel_l")
    left.append("contactFront_l")
    contact.addContactGroup(right, "Right_GRF")
    contact.addContactGroup(left, "Left_GRF")
    contact.setProjection("plane")
    contact.setProjectionVector(osim.Vec3(0, 0, 1))
    problem.addGoal(contact)
    apply_bounds(problem)
    solver = osim.MocoCasADiSolver.safeDownCast(study.updSolver())
    configure_solver(solver, intervals)
    return study, len(pairs)


def build_metabolic_tracking(intervals):
    """Moco's example2DWalkingMetabolics: coordinate tracking (weight 30, values and speeds of the
    6 Hz low-passed reference), control effort 0.1, and the Bhargava2004SmoothedMuscleMetabolics
    total rate (every muscle, OpenSim's defaults, use_smoothing) as a MocoOutputGoal of weight 0.1
    divided by displacement and mass; symmetry; no GRF tracking."""
    model = osim.Model(MODEL)
    met = osim.Bhargava2004SmoothedMuscleMetabolics()
    met.setName("metabolic_cost")
    met.set_use_smoothing(True)
    model.finalizeFromProperties()
    for c in model.getComponentsList():
        m = osim.Muscle.safeDownCast(c)
        if m is not None:
            met.addMuscle(m.getName(), osim.Muscle.safeDownCast(model.getComponent(m.getAbsolutePathString())))
    model.addComponent(met)
    model.finalizeConnections()
    track = new_track("gaitTrackingMetCost", model, 30.0)
    study = track.initialize()
    problem = study.updProblem()
    goal, pairs = symmetry_goal(osim.Model(MODEL))
    problem.addGoal(goal)
    effort = osim.MocoControlGoal.safeDownCast(problem.updGoal("control_effort"))
    effort.setWeight(0.1)
    met_goal = osim.MocoOutputGoal("met", 0.1)
    problem.addGoal(met_goal)
    met_goal.setOutputPath("/metabolic_cost|total_metabolic_rate")
    met_goal.setDivideByDisplacement(True)
    met_goal.setDivideByMass(True)
    apply_bounds(problem)
    solver = osim.MocoCasADiSolver.safeDownCast(study.updSolver())
    solver.resetProblem(problem)
    configure_solver(solver, intervals)
    return study, len(pairs)


def build_prediction(intervals, guess_file):
    study = osim.MocoStudy()
    study.setName("gaitPrediction")
    problem = study.updProblem()
    problem.setModelProcessor(osim.ModelProcessor(MODEL))
    model = osim.Model(MODEL)
    goal, pairs = symmetry_goal(model)
    problem.addGoal(goal)
    speed = osim.MocoAverageSpeedGoal("speed")
    speed.set_desired_average_speed(1.2)
    problem.addGoal(speed)
    effort = osim.MocoControlGoal("effort", 10.0)
    effort.setExponent(3)
    effort.setDivideByDisplacement(True)
    problem.addGoal(effort)
    apply_bounds(problem)
    problem.setTimeBounds(0.0, [0.4, 0.6])
    solver = study.initCasADiSolver()
    configure_solver(solver, intervals)
    solver.setGuessFile(guess_file)
    return study, len(pairs)


def nlp_size(solution, scheme):
    """Variables of Moco's CasADi transcription: every grid point carries states, controls,
    multipliers and derivatives; plus the two times and the parameters. For Hermite-Simpson
    the grid has 2N+1 points (mesh points and interval midpoints)."""
    npts = solution.getNumTimes()
    per = (solution.getNumStates() + solution.getNumControls() + solution.getNumMultipliers()
           + solution.getNumDerivatives())
    return {"grid_points": npts, "per_point": per, "times": 2,
            "parameters": solution.getNumParameters(),
            "total": npts * per + 2 + solution.getNumParameters(), "scheme": scheme}


def run(problem_name, intervals, out_dir, guess):
    t0 = time.perf_counter()
    if problem_name == "tracking":
        study, npairs = build_tracking(intervals)
    elif problem_name == "metabolic":
        study, npairs = build_metabolic_tracking(intervals)
    else:
        study, npairs = build_prediction(intervals, guess)
    solver = osim.MocoCasADiSolver.safeDownCast(study.updSolver())
    settings = solver_settings(solver)
    study.printToXML(os.path.join(out_dir, "%s_study.omoco" % problem_name))
    load_start = open("/proc/loadavg").read().split()[:3]
    t1 = time.perf_counter()
    solution = study.solve()
    t2 = time.perf_counter()
    solution.unseal()
    base = os.path.join(out_dir, "%s_solution" % problem_name)
    solution.write(base + ".sto")
    full = osim.createPeriodicTrajectory(solution)
    full.write(base + "_fullcycle.sto")
    model = osim.Model(MODEL)
    right = osim.StdVectorString()
    right.append("contactHeel_r")
    right.append("contactFront_r")
    left = osim.StdVectorString()
    left.append("contactHeel_l")
    left.append("contactFront_l")
    grf = osim.createExternalLoadsTableForGait(model, full, right, left)
    osim.STOFileAdapter.write(grf, os.path.join(out_dir, "%s_grf_fullcycle.sto" % problem_name))
    grf1 = osim.createExternalLoadsTableForGait(model, solution, right, left)
    osim.STOFileAdapter.write(grf1, os.path.join(out_dir, "%s_grf.sto" % problem_name))
    t3 = time.perf_counter()
    terms = {}
    names = solution.getObjectiveTermNames()
    for i in range(len(names)):
        terms[names[i]] = solution.getObjectiveTerm(names[i])
    par = os.environ.get("OPENSIM_MOCO_PARALLEL")
    rec = {
        "problem": problem_name, "intervals": intervals,
        "wall_s": round(t2 - t1, 3), "total_s": round(t3 - t0, 3),
        "setup_s": round(t1 - t0, 3), "solver_duration_s": solution.getSolverDuration(),
        "iterations": solution.getNumIterations(), "status": solution.getStatus(),
        "success": bool(solution.success()), "objective": solution.getObjective(),
        "terms": terms, "final_time": solution.getFinalTime(),
        "nlp": nlp_size(solution, settings["transcription_scheme"]),
        "symmetry_pairs": npairs,
        "threads": {"parallel_property": settings["parallel"], "OPENSIM_MOCO_PARALLEL": par,
                    "cpus": os.cpu_count()},
        "loadavg_start": load_start, "loadavg_end": open("/proc/loadavg").read().split()[:3],
        "solver_settings": settings, "guess": guess if problem_name == "prediction" else
        "MocoTrack reference states (apply_tracked_states_to_guess)",
        "opensim_version": osim.__version__,
        "utc": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
    }
    print(json.dumps(rec), flush=True)
    return base + ".sto"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--problem", choices=["tracking", "prediction", "both", "metabolic"],
                    default="both")
    ap.add_argument("--intervals", type=int, default=50)
    ap.add_argument("--out", default=".")
    ap.add_argument("--guess", default=None,
                    help="prediction guess (default: tracking solution computed now or in --out)")
    ap.add_argument("--max-iterations", type=int, default=1000, help="smoke tests only")
    a = ap.parse_args()
    MAX_ITER[0] = a.max_iterations
    os.makedirs(a.out, exist_ok=True)
    if a.guess:
        a.guess = os.path.abspath(a.guess)
    # Moco writes side files into the working directory (MocoTrack's processed reference
    # `gaitTracking_tracked_states.sto`, CasADi's `delete_this_to_stop_optimization_*.txt`):
    # keep them with the results instead of the repository.
    os.chdir(a.out)
    a.out = "."
    guess = a.guess
    if a.problem in ("tracking", "both"):
        tracked = run("tracking", a.intervals, a.out, None)
        guess = guess or tracked
    if a.problem == "metabolic":
        run("metabolic", a.intervals, a.out, None)
    if a.problem in ("prediction", "both"):
        guess = os.path.abspath(guess or os.path.join(a.out, "tracking_solution.sto"))
        if not os.path.exists(guess):
            sys.exit("prediction guess %s not found (run tracking first or pass --guess)" % guess)
        run("prediction", a.intervals, a.out, guess)


if __name__ == "__main__":
    main()
