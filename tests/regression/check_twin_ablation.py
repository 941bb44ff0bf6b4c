"""What must hold for the appearance detector on the reduced twin_corridors run
(tests/regression/twin_ablation.sh): the defaults accept no false loop, and switching off each
guard that really matters there accepts false loops.

The guards overlap, so each is removed from a configuration that needs it:
- defaults: today's pipeline (standardised matrix, sign-coherent common mode, step-down null,
  view-overlap and neighbour tests), significance bound 0.5 % (the seed's), a sequence's pairs
  accepted only when at least 3 and 50 % of them verify (min_verified_pairs,
  min_verified_fraction);
- no_verified_fraction: the defaults without that rule and without the transitive look-alike
  test (look_alike_transitive_rows), either of which keeps the first lap's look-alike, which no
  stronger sequence claims, out; no_look_alike: no_verified_fraction without look-alike
  suppression;
- seed_guards: the seed's own pipeline (none of today's additions to the matrix, the
  significance or the look-alikes) with the seed's guards alone, at the 1e-8 bound they need then;
  no_common_mode, no_significance and neither remove one more from it. In today's pipeline the
  standardisation takes out what a one-signed component carries, so removing the common mode
  there changes nothing on this run; in the seed's, it is the only normalisation.
Measured on this run (320x240, 2 Hz, frame_step 1; accepted / false): defaults 301 / 0,
no_verified_fraction 340 / 39, no_look_alike 491 / 150, seed_guards 148 / 0, no_common_mode
152 / 0, no_significance 170 / 22, neither 178 / 26.
So asserted: defaults and seed_guards accept none; no_verified_fraction, no_significance and
neither accept at least one false loop; no_look_alike accepts more than no_verified_fraction
(look-alike suppression cuts the false loops when the verified-fraction rule does not guard);
neither accepts more than no_significance (common-mode removal cuts the false loops when the
significance test does not guard). Not asserted: no_common_mode alone, because the shuffle null
then carries the common mode too and rejects every sequence but the true lap; the significance
test masks the missing removal. Printed, not asserted.
Exit 1 with one line per failed check."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from loopbench_scripts.json_fields import read_json as load  # noqa: E402

VARIANTS = ("defaults", "seed_guards", "no_verified_fraction", "no_look_alike", "no_common_mode", "no_significance",
            "neither")


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("work", help="folder holding one run folder per variant (with eval/metrics.json)")
    args = parser.parse_args()
    false_loops = {}
    for variant in VARIANTS:
        loops = load(os.path.join(args.work, variant, "eval", "metrics.json"))["loops"]["sequence"]
        false_loops[variant] = loops["detections"] - loops["true_positives"]
        print("%-16s accepted %3d, true %3d, false %3d, recall %.3f"
              % (variant, loops["detections"], loops["true_positives"], false_loops[variant], loops["recall"] or 0))
    failures = []
    for variant in ("defaults", "seed_guards"):
        if false_loops[variant] != 0:
            failures.append("%s accept %d false loops (must be 0)" % (variant, false_loops[variant]))
    for variant in ("no_verified_fraction", "no_significance", "neither"):
        if false_loops[variant] < 1:
            failures.append("%s accepts no false loop (the step it removes would be unneeded here)" % variant)
    if not false_loops["no_look_alike"] > false_loops["no_verified_fraction"]:
        failures.append("without the verified-fraction rule, look-alike suppression no longer cuts the false loops (%d with it, %d without)"
                        % (false_loops["no_verified_fraction"], false_loops["no_look_alike"]))
    if not false_loops["neither"] > false_loops["no_significance"]:
        failures.append("without the significance test, common-mode removal no longer cuts the false loops (%d with it, %d without)"
                        % (false_loops["no_significance"], false_loops["neither"]))
    for failure in failures:
        print("check_twin_ablation: " + failure, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
