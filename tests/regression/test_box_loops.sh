#!/usr/bin/env bash
# Loop closing end to end (the closing issue): test_box, 3 laps with a kidnap at frame 200
# (scenes/trajectories/test_box_kidnap.json), through sim, slam (cycle and pose_graph closing,
# and odometry only) and eval. check_loops.py asserts what must hold (no accepted false loop,
# relocalized within 10 frames of the kidnap, closing lowers the ATE); regress.py compares the
# figures with tests/baselines/test_box_loops.json.
# Usage: test_box_loops.sh BUILD_DIR [--update]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$1; shift
python=/usr/bin/python3
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
run() { local log=$1; shift; "$@" >"$log" 2>&1 || { cat "$log"; exit 1; }; }
run "$work/sim.log" "$build/sim/loopbench-sim" render --scene "$root/scenes/test_box.json" \
  --trajectory "$root/scenes/trajectories/test_box_kidnap.json" --out "$work/dataset" --seed 0
for variant in cycle pose_graph vo; do
  case $variant in
    vo) set_args=(--set loop.vote_enabled=false) ;;
    *) set_args=(--set closing.method=$variant) ;;
  esac
  run "$work/slam_$variant.log" "$build/slam/loopbench-slam" run "$work/dataset" --out "$work/$variant" --quiet "${set_args[@]}"
  run "$work/traj_$variant.log" "$build/eval/loopbench-eval" traj --ref "$work/dataset/groundtruth.txt" \
    --est "$work/$variant/trajectory_closed.txt" --align se3 --no-plots --out "$work/$variant/eval_traj"
done
# Loops too weak to close (loop.min_closing_inliers above any inlier count) are still accepted.
run "$work/slam_unclosed.log" "$build/slam/loopbench-slam" run "$work/dataset" --out "$work/unclosed" --quiet \
  --set loop.min_closing_inliers=1000000
# No keyframe ever gathers loop.vote.min_votes: the overlap views still find the revisits
# (loop.overlap_views_without_vote), and without them (the seed's rule) there is no candidate.
run "$work/slam_novote.log" "$build/slam/loopbench-slam" run "$work/dataset" --out "$work/novote" --quiet \
  --set loop.vote.min_votes=1000000
run "$work/slam_novote_seed.log" "$build/slam/loopbench-slam" run "$work/dataset" --out "$work/novote_seed" --quiet \
  --set loop.vote.min_votes=1000000 --set loop.overlap_views_without_vote=false
run "$work/loops.log" "$build/eval/loopbench-eval" loops --dataset "$work/dataset" --loops "$work/cycle/loops.json" \
  --no-plots --out "$work/cycle/eval_loops"
"$python" "$root/tests/regression/check_loops.py" "$work" --kidnap-frame 200
"$python" "$root/tests/regression/merge_metrics.py" "$work/metrics.json" \
  cycle="$work/cycle/eval_traj/metrics.json" pose_graph="$work/pose_graph/eval_traj/metrics.json" \
  vo="$work/vo/eval_traj/metrics.json" loops="$work/cycle/eval_loops/metrics.json"
"$python" "$root/scripts/regress.py" --baseline "$root/tests/baselines/test_box_loops.json" --metrics "$work/metrics.json" "$@"
