#!/usr/bin/env bash
# twin_corridors at the renderer's default 640x480 (2 Hz, as twin_ablation.sh): the appearance
# detector's defaults must accept no false loop, and without the transitive look-alike test
# (look_alike_transitive_rows) it must accept some: at this size the first lap's north segment
# against its south twin, which no stronger sequence claims yet, verifies at most of its pairs
# and passes the verified-fraction rule that keeps it out at 320x240.
# Usage: twin_full_size.sh BUILD_DIR    (exit 0 pass, 1 fail, 77 a prerequisite is missing)
set -euo pipefail
name=twin_full_size
source "$(dirname "$0")/twin_setup.sh" "$1"

run "$work/sim.log" "$sim" render --scene "$root/scenes/twin_corridors.json" --trajectory "$work/trajectory.json" \
  --out "$work/dataset" --seed 0
for variant in defaults no_transitive; do
  case $variant in
    defaults) set_args=() ;;
    no_transitive) set_args=(--set loop.appearance.look_alike_transitive_rows=0) ;;
  esac
  run_variant "$variant" "${set_args[@]}"
done
"$python" - "$work" <<'PY'
import json, os, sys
work = sys.argv[1]
false_loops = {}
for variant in ("defaults", "no_transitive"):
    with open(os.path.join(work, variant, "eval", "metrics.json"), encoding="utf-8") as f:
        loops = json.load(f)["loops"]["sequence"]
    false_loops[variant] = loops["detections"] - loops["true_positives"]
    print("%-14s accepted %3d, true %3d, false %3d, recall %.3f"
          % (variant, loops["detections"], loops["true_positives"], false_loops[variant], loops["recall"] or 0))
failures = []
if false_loops["defaults"] != 0:
    failures.append("the defaults accept %d false loops at 640x480 (must be 0)" % false_loops["defaults"])
if false_loops["no_transitive"] < 1:
    failures.append("without the transitive look-alike test no false loop is accepted (the test would be unneeded here)")
for failure in failures:
    print("twin_full_size: " + failure, file=sys.stderr)
sys.exit(1 if failures else 0)
PY
