#!/usr/bin/env bash
# The lobby at 320x240 and 4 spp (issue 7's setting: its revisits come back at 30 deg yaw
# offsets), rendered at seeds 0 and 1 (sensor noise). With the appearance detector's defaults
# neither may have a false loop, and seed 0 must find loops at >= 84 % of its revisit frames
# (84.3 % when this was written; the issue wants 85 %). Two ablations show why two of its tests
# exist: without the neighbour-guided retries (loop.appearance.neighbour_guided_pairs) seed 0
# finds at least 2 frames fewer (82.7 %), and without the island test
# (loop.appearance.island_gap_pairs) seed 1 accepts false loops (7: pillars one spacing off).
# About 5 minutes on 2 cores.
# Usage: lobby_appearance.sh BUILD_DIR    (exit 0 pass, 1 fail, 77 a prerequisite is missing)
set -euo pipefail
name=lobby_appearance
source "$(dirname "$0")/regression_setup.sh" "$1"

for seed in 0 1; do
  run "$work/sim_$seed.log" "$sim" render --scene "$root/scenes/lobby.json" --trajectory "$root/scenes/trajectories/lobby.json" \
    --out "$work/dataset_$seed" --seed $seed --set rig.width=320 --set rig.height=240 --set render.samples_per_pixel=4
done
for variant in seed0_defaults seed0_no_retries seed1_defaults seed1_no_islands; do
  seed=${variant:4:1}
  case $variant in
    *_defaults) set_args=() ;;
    *_no_retries) set_args=(--set loop.appearance.neighbour_guided_pairs=0) ;;
    *_no_islands) set_args=(--set loop.appearance.island_gap_pairs=0) ;;
  esac
  run "$work/slam_$variant.log" "$slam" appearance "$work/dataset_$seed" --vocab "$vocab" --out "$work/$variant" "${set_args[@]}"
  run "$work/eval_$variant.log" "$eval" loops --dataset "$work/dataset_$seed" --loops "$work/$variant/loops.json" \
    --set loops.frame_step=5 --no-plots --out "$work/$variant/eval"
done
"$python" - "$work" <<'PY'
import json, os, sys
work = sys.argv[1]
found = {}
for variant in ("seed0_defaults", "seed0_no_retries", "seed1_defaults", "seed1_no_islands"):
    with open(os.path.join(work, variant, "eval", "metrics.json"), encoding="utf-8") as f:
        loops = json.load(f)["loops"]["sequence"]
    loops["false"] = loops["detections"] - loops["true_positives"]
    found[variant] = loops
    print("%-16s accepted %3d, false %2d, revisit frames found %3d of %3d (recall %.3f)"
          % (variant, loops["detections"], loops["false"], loops["detected_query_frames"], loops["gt_query_frames"],
             loops["recall"] or 0))
failures = []
for variant in ("seed0_defaults", "seed1_defaults"):
    if found[variant]["false"] != 0:
        failures.append("%s accepts %d false loops (must be 0)" % (variant, found[variant]["false"]))
if not (found["seed0_defaults"]["recall"] or 0) >= 0.84:
    failures.append("seed0_defaults finds loops at %.3f of the revisit frames (at least 0.84 wanted)"
                    % (found["seed0_defaults"]["recall"] or 0))
if found["seed0_no_retries"]["detected_query_frames"] > found["seed0_defaults"]["detected_query_frames"] - 2:
    failures.append("without the neighbour-guided retries %d revisit frames are found, against %d with them "
                    "(at least 2 fewer expected)" % (found["seed0_no_retries"]["detected_query_frames"],
                                                     found["seed0_defaults"]["detected_query_frames"]))
if found["seed1_no_islands"]["false"] < 1:
    failures.append("without the island test seed 1 accepts no false loop (the test would be unneeded here)")
for failure in failures:
    print("lobby_appearance: " + failure, file=sys.stderr)
sys.exit(1 if failures else 0)
PY
