"""The closing issue's targets on the office 5 laps (tests/regression/office_5laps.sh), read from
scripts/experiment.py's headline.json: voting's accepted loops find the revisit of at least 95 %
of the ground-truth query frames with no false loop among them (recall at 100 % precision), the
closed trajectory's ATE is at most 0.2 % of the path, and the odometry alone drifts at most 1 %
(KITTI). Exit 1 with one line per missed target."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from loopbench_scripts.json_fields import read_json as load  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("headline", help="headline.json of scripts/experiment.py")
    parser.add_argument("--min-recall", type=float, default=0.95)
    parser.add_argument("--max-closed-ate-pct", type=float, default=0.2)
    parser.add_argument("--max-kitti-drift-pct", type=float, default=1.0)
    args = parser.parse_args()
    h = load(args.headline)
    failures = []
    if h["loop_precision"] != 1.0:
        failures.append("accepted false loops: precision %.4f (1.0 wanted)" % h["loop_precision"])
    if not h["accepted_loop_recall_at_100_precision"] >= args.min_recall:
        failures.append("recall of revisit frames at precision 1.0: %.4f (>= %.2f wanted)"
                        % (h["accepted_loop_recall_at_100_precision"], args.min_recall))
    closed_pct = 100 * h["closed_ate_rmse_m"] / h["path_length_m"]
    if not closed_pct <= args.max_closed_ate_pct:
        failures.append("closed ATE %.4f m = %.3f %% of the %.1f m path (<= %.2f %% wanted)"
                        % (h["closed_ate_rmse_m"], closed_pct, h["path_length_m"], args.max_closed_ate_pct))
    if not h["kitti_drift_pct"] <= args.max_kitti_drift_pct:
        failures.append("odometry KITTI drift %.3f %% (<= %.1f %% wanted)" % (h["kitti_drift_pct"], args.max_kitti_drift_pct))
    print("office 5 laps: recall %.4f at precision %.4f, closed ATE %.4f m (%.3f %% of %.1f m), KITTI drift %.3f %%"
          % (h["accepted_loop_recall_at_100_precision"], h["loop_precision"], h["closed_ate_rmse_m"], closed_pct,
             h["path_length_m"], h["kitti_drift_pct"]))
    for failure in failures:
        print("check_office_loops: " + failure, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
