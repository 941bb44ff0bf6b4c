#!/usr/bin/env bash
# The lobby at 320x240 and 4 spp (issue 7's setting: its revisits come back at 30 deg yaw
# offsets): the appearance detector's defaults must accept no false loop and find loops at
# >= 85 % of the revisit frames (the issue's target; 85.5 % when this was written), and without
# the neighbour-guided retries (loop.appearance.neighbour_guided_pairs) at least 2 frames fewer
# (83.9 %): the reason the retries exist. About 3 minutes on 2 cores.
# Usage: lobby_appearance.sh BUILD_DIR    (exit 0 pass, 1 fail, 77 a prerequisite is missing)
set -euo pipefail
name=lobby_appearance
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
build=$1
python=/usr/bin/python3
sim=$build/sim/loopbench-sim
slam=$build/slam/loopbench-slam
eval=$build/eval/loopbench-eval
vocab=$root/scenes/vocab/default.vocab
for file in "$sim" "$slam" "$eval" "$python"; do
  [[ -x $file ]] || { echo "$name: missing $file" >&2; exit 77; }
done
[[ -f $vocab ]] || { echo "$name: missing $vocab" >&2; exit 77; }
mkdir -p "$build/tests/regression"
work=$(mktemp -d "$build/tests/regression/$name.XXXXXX"); trap 'rm -rf "$work"' EXIT
run() { local log=$1; shift; "$@" >"$log" 2>&1 || { cat "$log"; exit 1; }; }

run "$work/sim.log" "$sim" render --scene "$root/scenes/lobby.json" --trajectory "$root/scenes/trajectories/lobby.json" \
  --out "$work/dataset" --seed 0 --set rig.width=320 --set rig.height=240 --set render.samples_per_pixel=4
for variant in defaults no_retries; do
  case $variant in
    defaults) set_args=() ;;
    no_retries) set_args=(--set loop.appearance.neighbour_guided_pairs=0) ;;
  esac
  run "$work/slam_$variant.log" "$slam" appearance "$work/dataset" --vocab "$vocab" --out "$work/$variant" "${set_args[@]}"
  run "$work/eval_$variant.log" "$eval" loops --dataset "$work/dataset" --loops "$work/$variant/loops.json" \
    --set loops.frame_step=5 --no-plots --out "$work/$variant/eval"
done
"$python" - "$work" <<'PY'
import json, os, sys
work = sys.argv[1]
found = {}
for variant in ("defaults", "no_retries"):
    with open(os.path.join(work, variant, "eval", "metrics.json"), encoding="utf-8") as f:
        loops = json.load(f)["loops"]["sequence"]
    found[variant] = loops
    print("%-11s accepted %3d, false %2d, revisit frames found %3d of %3d (recall %.3f)"
          % (variant, loops["detections"], loops["detections"] - loops["true_positives"],
             loops["detected_query_frames"], loops["gt_query_frames"], loops["recall"] or 0))
failures = []
defaults, no_retries = found["defaults"], found["no_retries"]
if defaults["detections"] != defaults["true_positives"]:
    failures.append("the defaults accept %d false loops (must be 0)" % (defaults["detections"] - defaults["true_positives"]))
if not (defaults["recall"] or 0) >= 0.85:
    failures.append("the defaults find loops at %.3f of the revisit frames (at least 0.85 wanted)" % (defaults["recall"] or 0))
if no_retries["detected_query_frames"] > defaults["detected_query_frames"] - 2:
    failures.append("without the neighbour-guided retries %d revisit frames are found, against %d with them "
                    "(at least 2 fewer expected)" % (no_retries["detected_query_frames"], defaults["detected_query_frames"]))
for failure in failures:
    print("lobby_appearance: " + failure, file=sys.stderr)
sys.exit(1 if failures else 0)
PY
