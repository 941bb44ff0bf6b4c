# Sourced by the twin_corridors regressions (twin_ablation.sh, twin_full_size.sh), after
# `name=<script name>` and with the build folder as "$1": what regression_setup.sh sets and
# defines, and run_variant VARIANT ARGS... (the
# appearance detector on "$work/dataset", every frame into the matrix, with ARGS, into
# "$work/VARIANT", and eval's loops into "$work/VARIANT/eval"), exits 77 when a prerequisite is
# missing, and writes "$work/trajectory.json": the scene's trajectory at 2 Hz instead of 10 Hz
# (the same poses as every 5th frame of the full dataset).
source "$(dirname "${BASH_SOURCE[0]}")/regression_setup.sh" "$1"
run_variant() {
  local variant=$1; shift
  run "$work/slam_$variant.log" "$slam" appearance "$work/dataset" --vocab "$vocab" --out "$work/$variant" \
    --set loop.appearance.frame_step=1 "$@"
  run "$work/eval_$variant.log" "$eval" loops --dataset "$work/dataset" --loops "$work/$variant/loops.json" \
    --set loops.frame_step=1 --no-plots --out "$work/$variant/eval"
}

"$python" - "$root/scenes/trajectories/twin_corridors.json" "$work/trajectory.json" <<'PY'
import json, sys
with open(sys.argv[1], encoding="utf-8") as f:
    trajectory = json.load(f)
trajectory["frame_rate_hz"] = 2  # 10 Hz in the scene's trajectory: 5x fewer frames
with open(sys.argv[2], "w", encoding="utf-8") as f:
    json.dump(trajectory, f, indent=1)
PY
