"""What must hold for loop closing on the kidnapped test_box run (tests/regression/test_box_loops.sh):
at most 2 % of the accepted loops are not ground-truth loops (true revisits seen 40-44 deg apart
fall just under the 0.3 overlap of the definition: their loop poses are within 6 cm of the ground
truth), the kidnap is relocalized within 10 frames by every method, and the default method (cycle)
lowers the ATE below the odometry's (the others' figures are in the baseline); a run whose loops are all
below loop.min_closing_inliers accepts loops but closes none; with no keyframe reaching
loop.vote.min_votes the overlap views still accept loops, and without them there is no candidate. Exit 1 with one line per failed check."""
import argparse
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts"))
from loopbench_scripts.json_fields import read_json as load  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("work", help="folder holding cycle/, pose_graph/, vo/, unclosed/, novote/, novote_seed/ run folders")
    parser.add_argument("--kidnap-frame", type=int, required=True)
    parser.add_argument("--max-relocalization-frames", type=int, default=10)
    args = parser.parse_args()
    failures = []
    loops = load(os.path.join(args.work, "cycle", "eval_loops", "metrics.json"))["loops"]["vote"]
    if loops["detections"] == 0:
        failures.append("no loop accepted")
    elif loops["detections"] - loops["true_positives"] > 0.02 * loops["detections"]:
        failures.append("accepted false loops: %d of %d (more than 2 %%)" % (loops["detections"] - loops["true_positives"], loops["detections"]))
    vo_ate = load(os.path.join(args.work, "vo", "eval_traj", "metrics.json"))["ate"]["rmse_m"]
    for method in ("cycle", "pose_graph"):
        run = load(os.path.join(args.work, method, "run.json"))
        events = [e["frame"] for e in run["loops"]["relocalization_events"] if e["frame"] >= args.kidnap_frame]
        if not events or events[0] - args.kidnap_frame > args.max_relocalization_frames:
            failures.append("%s: not relocalized within %d frames of the kidnap at frame %d (events %s)"
                            % (method, args.max_relocalization_frames, args.kidnap_frame, events))
        ate = load(os.path.join(args.work, method, "eval_traj", "metrics.json"))["ate"]["rmse_m"]
        if method == "cycle" and not ate < vo_ate:
            failures.append("%s: ATE after closing %.4f m is not below the odometry's %.4f m" % (method, ate, vo_ate))
        print("%s: ATE %.4f m (odometry %.4f m), relocalized at %s" % (method, ate, vo_ate, events[:1]))
    unclosed = load(os.path.join(args.work, "unclosed", "run.json"))["loops"]
    if unclosed["closings"] != 0 or unclosed["accepted"] == 0:
        failures.append("loop.min_closing_inliers above every inlier count: expected accepted loops and no closing, "
                        "got %d accepted, %d closings" % (unclosed["accepted"], unclosed["closings"]))
    novote = load(os.path.join(args.work, "novote", "run.json"))["loops"]
    if novote["accepted"] == 0:
        failures.append("loop.vote.min_votes above every vote count: expected loops accepted through the overlap "
                        "views (loop.overlap_views_without_vote), got none")
    novote_seed = load(os.path.join(args.work, "novote_seed", "run.json"))["loops"]
    if novote_seed["candidates"] != 0:
        failures.append("loop.vote.min_votes above every vote count and loop.overlap_views_without_vote false: "
                        "expected no loop candidate, got %d" % novote_seed["candidates"])
    print("without votes: %d accepted (overlap views), %d candidates (the seed's rule)"
          % (novote["accepted"], novote_seed["candidates"]))
    print("loops: %d accepted, %d true, recall %.3f" % (loops["detections"], loops["true_positives"], loops["recall"] or 0))
    for failure in failures:
        print("check_loops: " + failure, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
