#!/usr/bin/env bash
# Why the appearance detector (seed 001) removes common-mode similarity, tests the significance
# of a sequence and suppresses look-alike sequences: twin_corridors (look-alike corridors that also pass the loop
# geometry, since they are geometrically identical) must give no accepted false loop with the
# defaults, and switching the steps off must accept false loops there. check_twin_ablation.py
# says which ablations are asserted and why.
# Kept small for CI: 320x240 and the trajectory at 2 Hz instead of 10 Hz (332 frames, the same
# poses as every 5th frame of the full dataset), every frame into the matrix (frame_step 1).
# Usage: twin_ablation.sh BUILD_DIR    (exit 0 pass, 1 fail, 77 a prerequisite is missing)
set -euo pipefail
name=twin_ablation
source "$(dirname "$0")/twin_setup.sh" "$1"

run "$work/sim.log" "$sim" render --scene "$root/scenes/twin_corridors.json" --trajectory "$work/trajectory.json" \
  --out "$work/dataset" --seed 0 --set rig.width=320 --set rig.height=240

# Two pipelines. Today's defaults (standardised matrix, sign-coherent common mode, step-down
# null, ...) and the seed's own pipeline (`seed`: none of those additions, the seed's reading of
# each step, at the 1e-8 bound its guards need without the verified-fraction rule and the
# transitive look-alike test). The
# ablations remove one guard each from the configuration that needs it: no_verified_fraction
# (with the transitive look-alike test, which keeps the same first-lap look-alike out) and
# no_look_alike from the defaults, no_common_mode, no_significance and neither from the
# seed's pipeline, where common-mode removal is the only normalisation of the matrix (today's
# standardisation also takes out what a one-signed component carries).
seed=(--set loop.appearance.standardize.enabled=false --set loop.appearance.common_mode.min_sign_coherence=0
      --set loop.appearance.sequence.stop_scores=false --set loop.appearance.sequence.stop_penalty=0.1
      --set loop.appearance.sequence.match_offset=0.1 --set loop.appearance.significance.step_down_rounds=0
      --set loop.appearance.significance.max_p_value=1e-8 --set loop.appearance.min_verified_pairs=1
      --set loop.appearance.min_verified_fraction=0 --set loop.appearance.look_alike_transitive_rows=0)
for variant in defaults seed_guards no_verified_fraction no_look_alike no_common_mode no_significance neither; do
  case $variant in
    defaults) set_args=() ;;
    seed_guards) set_args=("${seed[@]}") ;;
    no_verified_fraction) set_args=(--set loop.appearance.min_verified_pairs=1 --set loop.appearance.min_verified_fraction=0
                                    --set loop.appearance.look_alike_transitive_rows=0) ;;
    no_look_alike) set_args=(--set loop.appearance.min_verified_pairs=1 --set loop.appearance.min_verified_fraction=0
                             --set loop.appearance.look_alike_ratio=0) ;;
    no_common_mode) set_args=("${seed[@]}" --set loop.appearance.common_mode.enabled=false) ;;
    no_significance) set_args=("${seed[@]}" --set loop.appearance.significance.enabled=false) ;;
    neither) set_args=("${seed[@]}" --set loop.appearance.common_mode.enabled=false --set loop.appearance.significance.enabled=false) ;;
  esac
  run_variant "$variant" "${set_args[@]}"
done
"$python" "$root/tests/regression/check_twin_ablation.py" "$work"
