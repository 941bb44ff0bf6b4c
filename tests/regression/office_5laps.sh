#!/usr/bin/env bash
# The closing issue's targets in CI: the office 5 laps (scenes/experiments/office_5laps.json,
# 320x240, 4 spp, render seed 0) through sim, slam (voting + cycle closing) and eval, exactly as
# `scripts/experiment.py` runs it. check_office_loops.py asserts the targets (recall of revisit
# frames at precision 1.0 >= 0.95, no accepted false loop, closed ATE <= 0.2 % of the path, the
# odometry's KITTI drift <= 1 %); regress.py compares the figures with tests/baselines/office_5laps.json,
# so that a change that loses loops shows here before it reaches a sweep.
# Usage: office_5laps.sh BUILD_DIR [--update]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=$1; shift
python=/usr/bin/python3
mkdir -p "$build/tests/regression"
work=$(mktemp -d "$build/tests/regression/office_5laps.XXXXXX"); trap 'rm -rf "$work"' EXIT
# Exit code 3 = a target of the experiment file was missed (the odometry's drift): the check
# below names it, so the experiment's own verdict is kept and reported there.
status=0
"$python" "$root/scripts/experiment.py" "$root/scenes/experiments/office_5laps.json" --build "$build" --root "$work" \
  >"$work/experiment.log" 2>&1 || status=$?
if [[ $status != 0 && $status != 3 ]]; then cat "$work/experiment.log"; exit 1; fi
out=$work/office_5laps
"$python" "$root/tests/regression/check_office_loops.py" "$out/headline.json"
"$python" "$root/tests/regression/merge_metrics.py" "$work/metrics.json" headline="$out/headline.json"
"$python" "$root/scripts/regress.py" --baseline "$root/tests/baselines/office_5laps.json" --metrics "$work/metrics.json" "$@"
