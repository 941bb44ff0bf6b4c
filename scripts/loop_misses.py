#!/usr/bin/python3
"""Which ground-truth revisits a run missed, and whether they had anything to match.

DESIGN.md calls two frames a loop when 30 % of a grid over the query's image is visible in the
other frame. Bare walls, floor and ceiling count as much as a bookshelf, so some revisits share
only surfaces without a corner. For every ground-truth query frame of an eval run (its
gt_queries.csv), this counts the query's Harris corners that the ground truth (depth transfer, as
eval's oracle) places visibly in its best partner, the "shared corners", and splits the recall of
accepted loops by that count:

  scripts/loop_misses.py --dataset DATASET --eval EVAL_OUT [--out DIR] [--min-shared 30] [--step 1]

EVAL_OUT is the --out folder of `loopbench-eval loops` (or `run`). Writes DIR/shared_corners.csv
(frame,best_match_frame,best_overlap,shared_corners,accepted) and DIR/recall_by_shared_corners.png
(DIR defaults to EVAL_OUT), and prints the table. Bad input: one line naming the file, exit 2.
"""
import argparse
import csv
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import table1  # noqa: E402  (the dataset reader and the Python twin of eval's oracle)

# Corner detector settings: the corner matcher's defaults (slam/loop/corner_matcher_options.h).
HARRIS = dict(maxCorners=1000, qualityLevel=0.001, minDistance=4, blockSize=3, useHarrisDetector=True, k=0.04)
BINS = [0, 10, 30, 100]  # shared-corner bins: [0, 10), [10, 30), [30, 100), [100, inf)


def fail(message):
    print("loop_misses.py: " + message, file=sys.stderr)
    sys.exit(2)


def read_queries(path):
    """Rows of gt_queries.csv as dicts of ints/floats; exits 2 on a missing or malformed file."""
    # The first six columns; later ones (the easiest partner and its view change) are not read.
    expected = ["frame", "best_match_frame", "best_overlap", "partners", "detected", "accepted"]
    try:
        with open(path, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            if header is None or header[:len(expected)] != expected:
                fail("%s: line 1: expected a header starting %s" % (path, ",".join(expected)))
            rows = []
            for n, fields in enumerate(reader, start=2):
                try:
                    if len(fields) != len(header):
                        raise ValueError
                    rows.append({"frame": int(fields[0]), "best_match_frame": int(fields[1]),
                                 "best_overlap": float(fields[2]), "accepted": int(fields[5]) == 1})
                except ValueError:
                    fail("%s: line %d: expected %d fields, the first 6 numeric" % (path, n, len(header)))
    except OSError as e:
        fail("%s: cannot read (%s); run loopbench-eval loops first" % (path, e.strerror))
    if not rows:
        fail("%s: no ground-truth query frames" % path)
    return rows


def shared_corners(corners_px, transfer):
    """How many corners (N x 2) `transfer` (N x 2 -> N x 2, NaN where not visible) places visibly."""
    if len(corners_px) == 0:
        return 0
    return int(np.isfinite(transfer(corners_px)).all(axis=1).sum())


def detect_corners(image_path):
    import cv2
    grey = cv2.imread(image_path, cv2.IMREAD_GRAYSCALE)
    if grey is None:
        fail("%s: cannot read the image" % image_path)
    corners = cv2.goodFeaturesToTrack(grey, **HARRIS)
    return np.zeros((0, 2)) if corners is None else corners.reshape(-1, 2).astype(np.float64)


def bin_label(k):
    lo = BINS[k]
    return "%d+" % lo if k + 1 == len(BINS) else "%d-%d" % (lo, BINS[k + 1] - 1)


def summarise(rows, min_shared):
    """Per shared-corner bin: (label, queries, accepted); and the recall over queries with at least
    min_shared shared corners (None without such queries)."""
    table = []
    for k in range(len(BINS)):
        hi = BINS[k + 1] if k + 1 < len(BINS) else float("inf")
        members = [r for r in rows if BINS[k] <= r["shared_corners"] < hi]
        table.append((bin_label(k), len(members), sum(r["accepted"] for r in members)))
    rich = [r for r in rows if r["shared_corners"] >= min_shared]
    recall_rich = sum(r["accepted"] for r in rich) / len(rich) if rich else None
    return table, recall_rich, len(rich)


def plot(table, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = [t[0] for t in table]
    found = np.array([t[2] for t in table])
    missed = np.array([t[1] - t[2] for t in table])
    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.bar(labels, found, color="tab:green", label="accepted loop")
    ax.bar(labels, missed, bottom=found, color="tab:red", label="missed")
    for x, (_, n, a) in enumerate(table):
        if n:
            ax.text(x, n, "%.0f %%" % (100.0 * a / n), ha="center", va="bottom")
    ax.set_ylim(0, 1.15 * max(1, max(t[1] for t in table)))
    ax.set_xlabel("shared Harris corners with the best ground-truth partner")
    ax.set_ylabel("ground-truth query frames")
    ax.legend()
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=120)
    plt.close(fig)
    os.replace(tmp, path)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--dataset", required=True)
    parser.add_argument("--eval", required=True, help="loopbench-eval loops --out folder (holds gt_queries.csv)")
    parser.add_argument("--out", help="output folder (default: --eval)")
    parser.add_argument("--min-shared", type=int, default=30, help="shared corners for the 'feature-rich' recall")
    parser.add_argument("--step", type=int, default=1, help="every k-th ground-truth query frame")
    args = parser.parse_args()
    if args.step < 1 or args.min_shared < 0:
        fail("--step: expected >= 1, --min-shared: expected >= 0")
    if not os.path.isfile(os.path.join(args.dataset, "dataset.json")):
        fail("%s: no dataset.json (expected a loopbench dataset folder)" % args.dataset)
    queries = read_queries(os.path.join(args.eval, "gt_queries.csv"))[::args.step]
    ds = table1.Dataset(args.dataset)
    out_dir = args.out or args.eval
    os.makedirs(out_dir, exist_ok=True)
    progress = sys.stderr.isatty() and not os.environ.get("CI")
    start = time.time()
    rows = []
    for n, q in enumerate(queries):
        if q["frame"] >= ds.num_frames or q["best_match_frame"] >= ds.num_frames:
            fail("%s: frame %d or %d outside the dataset's %d frames" %
                 (os.path.join(args.eval, "gt_queries.csv"), q["frame"], q["best_match_frame"], ds.num_frames))
        corners = detect_corners(ds.left(q["frame"]))
        count = shared_corners(corners, lambda u: table1.project_truth(ds, q["frame"], q["best_match_frame"], u))
        rows.append(dict(q, shared_corners=count))
        if n % 64 == 63:  # the reader caches every depth map it reads
            ds.forget_depths()
        if progress and (n % 20 == 0 or n + 1 == len(queries)):
            rate = (n + 1) / max(time.time() - start, 1e-9)
            print("\r%d/%d query frames, %.1f/s, %.0f s left   " % (n + 1, len(queries), rate, (len(queries) - n - 1) / rate),
                  end="", file=sys.stderr, flush=True)
    if progress:
        print(file=sys.stderr)

    csv_path = os.path.join(out_dir, "shared_corners.csv")
    with open(csv_path + ".tmp", "w") as f:
        f.write("frame,best_match_frame,best_overlap,shared_corners,accepted\n")
        for r in rows:
            f.write("%d,%d,%.4f,%d,%d\n" % (r["frame"], r["best_match_frame"], r["best_overlap"], r["shared_corners"],
                                            1 if r["accepted"] else 0))
    os.replace(csv_path + ".tmp", csv_path)
    table, recall_rich, n_rich = summarise(rows, args.min_shared)
    total_accepted = sum(r["accepted"] for r in rows)
    print("ground-truth query frames: %d, with an accepted loop: %d (recall %.3f)" %
          (len(rows), total_accepted, total_accepted / len(rows)))
    print("%-16s %8s %9s %7s" % ("shared corners", "queries", "accepted", "recall"))
    for label, n, a in table:
        print("%-16s %8d %9d %7s" % (label, n, a, "%.3f" % (a / n) if n else "-"))
    if recall_rich is None:
        print("no query frame with >= %d shared corners" % args.min_shared)
    else:
        print("recall over the %d query frames with >= %d shared corners: %.3f" % (n_rich, args.min_shared, recall_rich))
    png = os.path.join(out_dir, "recall_by_shared_corners.png")
    plot(table, png)
    print("wrote", csv_path, "and", png)


if __name__ == "__main__":
    main()
