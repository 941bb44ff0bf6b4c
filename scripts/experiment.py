#!/usr/bin/python3
"""One experiment end to end: render the dataset if it is missing, run loopbench-slam, run
loopbench-eval traj, print the headline metrics.

    scripts/experiment.py scenes/experiments/office_5laps.json [--build BUILD] [--root DIR]
                          [--set key=value ...] [--force-slam]

The experiment file (JSON) names the scene, the trajectory, the render overrides ("render_set",
optional "render_frames"), slam overrides ("slam_set"), optionally a vocabulary for the run's
appearance pass ("slam_vocab", relative to the repository: `loopbench-slam run --vocab`) and eval options ("eval": align,
segments_m). Outputs go to ROOT/<name>/{dataset,run,eval}; the dataset is reused when its
dataset.json exists and it was rendered with every "render_set" value (else exit 2 naming the
option: a dataset is never replaced silently); a folder without dataset.json is an unfinished
render and is resumed. The run is reused when its command line had exactly the experiment's slam
overrides and vocabulary, else slam runs again. The drift figures (ATE, KITTI drift, the target)
are the odometry's before any loop closing: from a second run with voting off (run_vo) unless the
experiment turns voting off itself; the loop figures come from the full run. Exit code: 0 ok, 2 bad
input, 1 a tool failed, 3 a target in "targets" was missed.
Debian's python3 only (standard library; numpy/matplotlib are not needed).
"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from loopbench_scripts import dotted  # noqa: E402

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KNOWN_KEYS = {"name", "description", "scene", "trajectory", "render_set", "render_frames", "slam_set", "slam_vocab",
              "eval", "targets"}
KNOWN_EVAL_KEYS = {"align", "segments_m"}
KNOWN_TARGETS = {"kitti_drift_pct_max"}


def fail(message):
    print(f"experiment.py: error: {message}", file=sys.stderr)
    sys.exit(2)


def read_json_or_fail(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        fail(f"{path}: cannot read ({e.strerror})")
    except json.JSONDecodeError as e:
        fail(f"{path}: line {e.lineno}: malformed JSON: {e.msg}")


def load_experiment(path):
    spec = read_json_or_fail(path)
    if not isinstance(spec, dict):
        fail(f"{path}: expected a JSON object")
    for key in spec:
        if key not in KNOWN_KEYS:
            fail(f"{path}: {key}: unknown key (expected one of {sorted(KNOWN_KEYS)})")
    for key in spec.get("eval", {}):
        if key not in KNOWN_EVAL_KEYS:
            fail(f"{path}: eval.{key}: unknown key (expected one of {sorted(KNOWN_EVAL_KEYS)})")
    for key in spec.get("targets", {}):
        if key not in KNOWN_TARGETS:
            fail(f"{path}: targets.{key}: unknown key (expected one of {sorted(KNOWN_TARGETS)})")
    for key in ("name", "scene", "trajectory"):
        if not isinstance(spec.get(key), str):
            fail(f"{path}: {key}: expected a string")
    if "slam_vocab" in spec:
        vocab = spec["slam_vocab"]
        if not isinstance(vocab, str) or not os.path.isfile(os.path.join(REPO, vocab)):
            fail(f"{path}: slam_vocab: expected a vocabulary file relative to the repository, got {vocab!r}")
    return spec


def parse_value(text):
    """An override's value as JSON when it parses (320, 0.5, true), else the text itself."""
    try:
        return json.loads(text)
    except ValueError:
        return text


def same_value(a, b):
    if isinstance(a, bool) or isinstance(b, bool):
        return a is b
    if isinstance(a, (int, float)) and isinstance(b, (int, float)):
        return float(a) == float(b)
    return a == b


def render_mismatches(dataset_json, render_set):
    """The render_set assignments that the dataset described by `dataset_json` (its parsed
    dataset.json) was not rendered with, as "key: rendered with X, the experiment asks Y"."""
    options = dataset_json.get("generator", {}).get("options", {})
    mismatches = []
    for assignment in render_set:
        key, _, text = assignment.partition("=")
        try:
            value = dotted.get(options, key)
        except dotted.Missing:
            value = None
        if value is None or not same_value(value, parse_value(text)):
            rendered = "no such option" if value is None else json.dumps(value)
            mismatches.append(f"{key}: rendered with {rendered}, the experiment asks {text}")
    return mismatches


def run_is_current(run_json, slam_set, vocab_path):
    """Whether the run described by `run_json` (its parsed run.json) finished ("status": "ok";
    an interrupted run says "running", a failed one "failed") and was made with exactly these
    slam overrides and vocabulary (from its recorded command line)."""
    if run_json.get("status") != "ok":
        return False
    words = str(run_json.get("command_line", "")).split()
    sets = [words[i + 1] for i in range(len(words) - 1) if words[i] == "--set"]
    vocabs = [words[i + 1] for i in range(len(words) - 1) if words[i] == "--vocab"]
    return sets == list(slam_set) and vocabs == ([vocab_path] if vocab_path else [])


def made_by_older_build(run_json_path, slam_binary):
    """Whether the slam executable was built after the run was made: its defaults may have changed
    since, and the run's figures then describe the old code, whatever the overrides say."""
    return os.path.getmtime(slam_binary) > os.path.getmtime(run_json_path)


def run(command, what):
    print("+ " + " ".join(command), flush=True)
    start = time.monotonic()
    result = subprocess.run(command)
    if result.returncode != 0:
        print(f"experiment.py: {what} failed (exit {result.returncode})", file=sys.stderr)
        sys.exit(2 if result.returncode == 2 else 1)
    return time.monotonic() - start


def find(metrics, *names):
    """First value found under any of the dotted names (the eval schema may nest differently)."""
    for name in names:
        value = metrics
        for part in name.split("."):
            if isinstance(value, dict) and part in value:
                value = value[part]
            else:
                value = None
                break
        if value is not None:
            return value
    return None


def read_tum_positions(path):
    positions = []
    with open(path) as f:
        for line in f:
            fields = line.split()
            if not fields or fields[0].startswith("#"):
                continue
            positions.append(tuple(float(x) for x in fields[1:4]))
    return positions


def path_and_final_error(reference_file, estimate_file):
    """Path length of the reference over the estimated frames, and the end-point distance."""
    ref, est = read_tum_positions(reference_file), read_tum_positions(estimate_file)
    n = min(len(ref), len(est))
    path = sum(sum((a - b) ** 2 for a, b in zip(ref[i], ref[i - 1])) ** 0.5 for i in range(1, n))
    final = sum((a - b) ** 2 for a, b in zip(ref[n - 1], est[n - 1])) ** 0.5 if n else float("nan")
    return path, final


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("experiment", help="experiment JSON (scenes/experiments/*.json)")
    parser.add_argument("--build", default=os.environ.get("LOOPBENCH_BUILD", os.path.join(REPO, "build")),
                        help="build folder holding sim/, slam/, eval/ executables")
    parser.add_argument("--root", default=None, help="output root (default BUILD/experiments)")
    parser.add_argument("--set", action="append", default=[], help="extra slam override key=value")
    parser.add_argument("--force-slam", action="store_true", help="rerun slam and eval even if outputs exist")
    args = parser.parse_args()

    spec = load_experiment(args.experiment)
    root = args.root or os.path.join(args.build, "experiments")
    out = os.path.join(root, spec["name"])
    dataset, run_dir, eval_dir = (os.path.join(out, x) for x in ("dataset", "run", "eval"))
    tools = {name: os.path.join(args.build, folder, name)
             for name, folder in (("loopbench-sim", "sim"), ("loopbench-slam", "slam"), ("loopbench-eval", "eval"))}
    for name, path in tools.items():
        if not os.access(path, os.X_OK):
            fail(f"{path}: {name} not built (build it, or pass --build)")
    os.makedirs(out, exist_ok=True)
    timings = {}

    if not os.path.exists(os.path.join(dataset, "dataset.json")):
        command = [tools["loopbench-sim"], "render", "--scene", os.path.join(REPO, spec["scene"]),
                   "--trajectory", os.path.join(REPO, spec["trajectory"]), "--out", dataset]
        if os.path.isdir(dataset):
            command.append("--resume")
        for assignment in spec.get("render_set", []):
            command += ["--set", assignment]
        if "render_frames" in spec:
            command += ["--frames", str(int(spec["render_frames"]))]
        timings["render_s"] = run(command, "render")
    else:
        mismatches = render_mismatches(read_json_or_fail(os.path.join(dataset, "dataset.json")),
                                       spec.get("render_set", []))
        if mismatches:
            fail(f"{os.path.join(dataset, 'dataset.json')}: {mismatches[0]} (remove the dataset folder to render "
                 f"it again, or pass another --root)")
        print(f"dataset {dataset} exists; not rendering")

    vocab_path = os.path.join(REPO, spec["slam_vocab"]) if "slam_vocab" in spec else None
    slam_set = spec.get("slam_set", []) + args.set

    def slam(run_folder, sets, vocab, what):
        """Runs slam into run_folder unless a current run is there (run_is_current, and made by
        this build of loopbench-slam or a later one)."""
        run_json = os.path.join(run_folder, "run.json")
        current = os.path.exists(run_json) and run_is_current(read_json_or_fail(run_json), sets, vocab)
        if os.path.exists(run_json) and not current:
            print(f"run {run_folder} did not finish or was made with other slam options; running slam again")
        elif current and made_by_older_build(run_json, tools["loopbench-slam"]):
            print(f"run {run_folder} is older than {tools['loopbench-slam']}; running slam again")
            current = False
        if args.force_slam or not current:
            command = [tools["loopbench-slam"], "run", dataset, "--out", run_folder]
            for assignment in sets:
                command += ["--set", assignment]
            if vocab:
                command += ["--vocab", vocab]
            timings[what + "_s"] = run(command, what)

    slam(run_dir, slam_set, vocab_path, "slam")
    # The drift is the odometry's, before any loop closing: with voting on, the online trajectory
    # jumps at every closing. So the drift figures come from a second run with the loop stages off
    # (ROOT/<name>/run_vo), unless the experiment already turns voting off.
    voting_off = "loop.vote_enabled=false" in slam_set and not vocab_path
    vo_dir = run_dir if voting_off else os.path.join(out, "run_vo")
    if not voting_off:
        slam(vo_dir, slam_set + ["loop.vote_enabled=false"], None, "slam_vo")
    eval_spec = spec.get("eval", {})
    command = [tools["loopbench-eval"], "traj", "--ref", os.path.join(dataset, "groundtruth.txt"),
               "--est", os.path.join(vo_dir, "trajectory.txt"), "--format", "tum",
               "--align", eval_spec.get("align", "se3"), "--segments-m", eval_spec.get("segments_m", "1,2,4,8,16"),
               "--out", eval_dir]
    timings["eval_s"] = run(command, "eval")
    # The loop stage: trajectory_closed.txt and loops.json through `loopbench-eval run` (plots of
    # the trajectory before and after closing, PR curves) into ROOT/<name>/eval_run.
    eval_run_dir = os.path.join(out, "eval_run")
    run_metrics = None
    if os.path.exists(os.path.join(run_dir, "loops.json")):
        command = [tools["loopbench-eval"], "run", "--dataset", dataset, "--run", run_dir, "--out", eval_run_dir]
        timings["eval_run_s"] = run(command, "eval run")
        with open(os.path.join(eval_run_dir, "metrics.json")) as f:
            run_metrics = json.load(f)

    with open(os.path.join(eval_dir, "metrics.json")) as f:
        metrics = json.load(f)
    with open(os.path.join(run_dir, "run.json")) as f:
        run_info = json.load(f)
    path_m, final_m = path_and_final_error(os.path.join(dataset, "groundtruth.txt"),
                                           os.path.join(vo_dir, "trajectory.txt"))
    headline = {
        "experiment": spec["name"],
        "frames": run_info.get("num_frames"),
        "keyframes": run_info.get("keyframes"),
        "tracking_lost_frames": find(run_info, "tracking_lost.frames"),
        "frontend_ms_per_frame": find(run_info, "timings.frontend_total.mean_ms_per_frame"),
        # The drift figures below are the odometry's alone (run_vo, loop stages off).
        "drift_run": os.path.relpath(vo_dir, out),
        "path_length_m": path_m,
        # Unaligned: the run's world is the first ground-truth pose, so this is the drift at the end.
        "final_position_error_m": final_m,
        "final_position_error_pct": 100 * final_m / path_m if path_m > 0 else None,
        "ate_rmse_m": find(metrics, "ate.rmse_m"),
        "kitti_drift_pct": find(metrics, "kitti.trans_pct"),
        "kitti_rot_deg_per_m": find(metrics, "kitti.rot_deg_per_m"),
        "kitti_per_length": [{k: x.get(k) for k in ("length_m", "trans_pct", "rot_deg_per_m")}
                             for x in find(metrics, "kitti.per_length") or []],
    }
    if run_metrics is not None:
        headline.update({
            "online_ate_rmse_m": find(run_metrics, "trajectory.se3.ate.rmse_m"),
            "closed_ate_rmse_m": find(run_metrics, "trajectory_closed.se3.ate.rmse_m"),
            "closings": find(run_info, "loops.closings"),
            "relocalizations": find(run_info, "loops.relocalizations"),
            "loop_precision": find(run_metrics, "loops.vote.precision"),
            "loop_recall": find(run_metrics, "loops.vote.recall"),
            # Over every voting candidate ranked by its inlier count, accepted or not ...
            "loop_recall_at_100_precision": find(run_metrics, "loops.vote.recall_at_100_precision"),
            # ... and over the accepted loops only (ranked likewise), the closing issue's figure.
            "accepted_loop_recall_at_100_precision": find(run_metrics, "loops.all.recall_at_100_precision"),
            # Accepted loops that are loops and whose pose is within eval's tolerances (1 m, 10 deg)
            # over those with a pose: precision counts frames, this counts the constraints closed on.
            "loop_precision_with_pose": find(run_metrics, "loops.vote.loop_pose.precision_with_pose"),
            # Recall over the frames the appearance pass queried (eval's loops_over_query_frames, from
            # the run's appearance_frames.txt): one keyframe per frame_step frames, so side by side
            # the detectors compare on these frames.
            "loop_recall_over_appearance_frames": find(run_metrics, "loops_over_query_frames.detectors.vote.recall"),
        })
        if find(run_metrics, "loops.sequence") is not None:
            headline.update({
                "sequence_precision": find(run_metrics, "loops.sequence.precision"),
                "sequence_recall": find(run_metrics, "loops.sequence.recall"),
                "sequence_precision_with_pose": find(run_metrics, "loops.sequence.loop_pose.precision_with_pose"),
                "sequence_recall_over_appearance_frames": find(run_metrics, "loops_over_query_frames.detectors.sequence.recall"),
                "appearance_loop_edges": find(run_info, "loops.appearance.loop_edges"),
            })
    headline.update({k: round(v, 3) for k, v in timings.items()})
    print(json.dumps(headline, indent=2))
    with open(os.path.join(out, "headline.json"), "w") as f:
        json.dump(headline, f, indent=2)
    limit = spec.get("targets", {}).get("kitti_drift_pct_max")
    if limit is not None and headline["kitti_drift_pct"] is not None and headline["kitti_drift_pct"] > limit:
        print(f"target missed: drift {headline['kitti_drift_pct']:.3f} % > {limit} %")
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
