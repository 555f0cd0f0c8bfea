#!/bin/sh
# Copy the outputs of moco_gait2d.py runs into results/gait2d/moco/ and recompute every goal term
# with moco_gait2d_goals.py (appended to goals_check.jsonl).
# Usage (repository root): sh benches/peers/moco_gait2d_collect.sh RUN_DIR [SUFFIX [PROBLEM]]
#   PROBLEM: tracking or prediction to collect only that one (default both).
#   RUN_DIR: the --out of a moco_gait2d.py run; SUFFIX: e.g. N25 (file-name tag; empty for the
#   main 50-interval run, whose files get the plain names).
set -e
run=$1
tag=${2:+_$2}
dst=results/gait2d/moco
mkdir -p "$dst"
only=${3:-}
for p in tracking prediction; do
    [ -f "$run/${p}_solution.sto" ] || continue
    [ -z "$only" ] || [ "$only" = "$p" ] || continue
    grep -h "^{\"problem\": \"$p\"" "$run"/moco.log >> "$dst/moco.jsonl" || true
    cp "$run/${p}_solution.sto" "$dst/${p}_solution${tag}.sto"
    cp "$run/${p}_grf.sto" "$dst/${p}_grf${tag}.sto"
    cp "$run/${p}_grf_fullcycle.sto" "$dst/${p}_grf_fullcycle${tag}.sto"
done
if [ -f "$run/tracking_solution.sto" ] && [ "$only" != prediction ]; then
    cp "$run/gaitTracking_tracked_states.sto" "$dst/gaitTracking_tracked_states.sto"
    python3 benches/peers/moco_gait2d_goals.py --problem tracking --dir "$run" \
        --solution tracking_solution.sto --export-grid tracking_reference_grid.sto \
        2>/dev/null | grep '^{' >> "$dst/goals_check.jsonl"
    cp "$run/tracking_reference_grid.sto" "$dst/tracking_reference_grid${tag}.sto"
fi
if [ -f "$run/prediction_solution.sto" ] && [ "$only" != tracking ]; then
    python3 benches/peers/moco_gait2d_goals.py --problem prediction --dir "$run" \
        --solution prediction_solution.sto 2>/dev/null | grep '^{' >> "$dst/goals_check.jsonl"
fi
du -sh "$dst"
