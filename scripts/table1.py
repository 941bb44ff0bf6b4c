#!/usr/bin/python3
"""Seed 000 Table I, measured: the corner matcher (§III) against the SIFT baseline on 20
keyframe/revisit pairs of rendered office, corridor and lobby datasets, scored against the
depth-based ground-truth correspondence of DESIGN.md, plus accuracy and correct-match count
against view change (PNG).

  scripts/table1.py --build build --work /tmp/table1 [--pairs 20] [--set loop.corner.theta_deg=8] [--matcher-seeds 0,1,2,3]
                    [--diagnose]      (per pair: visible and repeatable corners, right NCC candidates)
  scripts/table1.py --build build --work /tmp/table1 --methods corner --metrics-out RUN/metrics.json \
      --out RUN --no-plot --set loop.corner.theta_deg=10      (one sweep point, see sweeps/corner_theta_ncc.json)

Renders each dataset at 320x240 when missing (loopbench-sim render), picks pairs from different
passes (time apart >= 5 s, path apart >= 2 m) with ground-truth overlap in [0.3, 0.8] and a view
change of >= 15 deg yaw or >= 1.3x scale, runs `loopbench-slam match` for both methods and scores
every match. Python: numpy, OpenCV, matplotlib only.
"""
import argparse
import json
import math
import os
import re
import struct
import subprocess
import sys
import warnings
import zlib

import numpy as np

SCENES = ("office", "corridor", "lobby")
EPSILONS_PX = (1.0, 2.0, 3.0, 5.0)
METHODS = ("corner", "sift", "sift-ransac")
# Extra variant for the orientation comparison: the corner matcher with SIFT's dominant orientation.
VARIANTS = {"corner-siftori": ("corner", ["loop.corner.orientation=sift"])}


# ---- dataset -----------------------------------------------------------------------------------
class Dataset:
    def __init__(self, folder):
        self.folder = folder
        with open(os.path.join(folder, "dataset.json")) as f:
            info = json.load(f)
        rig = info["rig"]
        self.width, self.height = int(rig["width"]), int(rig["height"])
        self.k = np.array([[rig["fx"], 0, rig["cx"]], [0, rig["fy"], rig["cy"]], [0, 0, 1]], float)
        self.num_frames = int(info["num_frames"])
        rows = np.loadtxt(os.path.join(folder, "groundtruth.txt"), comments="#")
        self.times_s = rows[:, 0]
        self.world_from_cam = [pose_matrix(r[1:4], r[4:8]) for r in rows]
        steps = np.linalg.norm(np.diff(rows[:, 1:4], axis=0), axis=1)
        self.path_m = np.concatenate([[0.0], np.cumsum(steps)])
        self._depth = {}

    def left(self, i):
        return os.path.join(self.folder, "left", "%06d.png" % i)

    def forget_depths(self):
        """Drops the cached depth maps (a long pass over many frames would hold them all)."""
        self._depth.clear()

    def depth(self, i):
        if i not in self._depth:
            d = read_depth_exr(os.path.join(self.folder, "depth", "%06d.exr" % i)).astype(np.float64)
            d[~np.isfinite(d)] = np.nan
            self._depth[i] = d
        return self._depth[i]


def read_depth_exr(path):
    """The float channel "Z" of a single-part scanline OpenEXR file (NONE, ZIPS or ZIP
    compression), which OpenCV's reader does not expose."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:4] != b"\x76\x2f\x31\x01":
        sys.exit("%s: not an OpenEXR file" % path)
    pos, header = 8, {}
    while data[pos] != 0:
        end = data.index(b"\0", pos)
        name = data[pos:end].decode()
        end2 = data.index(b"\0", end + 1)
        size = struct.unpack_from("<i", data, end2 + 1)[0]
        header[name] = data[end2 + 5:end2 + 5 + size]
        pos = end2 + 5 + size
    pos += 1
    channels, c = [], header["channels"]
    k = 0
    while c[k] != 0:
        end = c.index(b"\0", k)
        channels.append((c[k:end].decode(), struct.unpack_from("<i", c, end + 1)[0]))
        k = end + 17
    xmin, ymin, xmax, ymax = struct.unpack("<4i", header["dataWindow"])
    width, height = xmax - xmin + 1, ymax - ymin + 1
    compression = header["compression"][0]
    lines = {0: 1, 2: 1, 3: 16}.get(compression)
    if lines is None or any(t != 2 for _, t in channels):
        sys.exit("%s: unsupported EXR (compression %d or non-float channels)" % (path, compression))
    names = sorted(n for n, _ in channels)
    chunks = (height + lines - 1) // lines
    offsets = struct.unpack_from("<%dQ" % chunks, data, pos)
    out = np.empty((height, width), np.float32)
    z = names.index("Z")
    for off in offsets:
        y, size = struct.unpack_from("<ii", data, off)
        raw = data[off + 8:off + 8 + size]
        n_lines = min(lines, ymax + 1 - y)
        expected = n_lines * width * 4 * len(names)
        if compression != 0 and size < expected:
            t = np.frombuffer(zlib.decompress(raw), np.uint8).astype(np.int64)
            t[1:] -= 128
            t = (np.cumsum(t) & 0xFF).astype(np.uint8)
            half = (len(t) + 1) // 2
            raw = np.empty(len(t), np.uint8)
            raw[0::2], raw[1::2] = t[:half], t[half:]
            raw = raw.tobytes()
        block = np.frombuffer(raw, "<f4").reshape(n_lines, len(names), width)
        out[y - ymin:y - ymin + n_lines] = block[:, z, :]
    return out


def pose_matrix(t, q):
    x, y, z, w = q
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3], m[:3, 3] = r, t
    return m


# ---- ground truth (DESIGN.md "Ground-truth correspondence") -------------------------------------
def depth_tolerance(z):
    return 0.01 * z + 0.01


def neighbour_depths(depth, u):
    """The 4 depths around sub-pixel u (N x 2) as an M x 4 array (d00, d10, d01, d11) for the M
    points inside the image, with those points' mask and their position within the cell."""
    h, w = depth.shape
    x, y = u[:, 0], u[:, 1]
    inside = (x >= 0) & (y >= 0) & (x <= w - 1) & (y <= h - 1)
    xi, yi = x[inside], y[inside]
    x0 = np.clip(np.floor(xi).astype(int), 0, w - 1)
    y0 = np.clip(np.floor(yi).astype(int), 0, h - 1)
    x1, y1 = np.minimum(x0 + 1, w - 1), np.minimum(y0 + 1, h - 1)
    corners = np.stack([depth[y0, x0], depth[y0, x1], depth[y1, x0], depth[y1, x1]], axis=1)
    return inside, corners, xi - x0, yi - y0


def lookup_depth(depth, u):
    """Bilinear depth at sub-pixel u (N x 2), without interpolating across depth edges: where the
    four neighbours disagree by more than the tolerance, the nearest pixel's depth is used.
    NaN outside the image or where there is no surface."""
    h, w = depth.shape
    out = np.full(len(u), np.nan)
    inside, corners, fx, fy = neighbour_depths(depth, u)
    if not inside.any():
        return out
    xi, yi = u[inside, 0], u[inside, 1]
    d00, d10, d01, d11 = corners.T
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN neighbourhoods (no surface) stay NaN
        spread = np.nanmax(corners, axis=1) - np.nanmin(corners, axis=1)
        bilinear = (d00 * (1 - fx) * (1 - fy) + d10 * fx * (1 - fy) + d01 * (1 - fx) * fy + d11 * fx * fy)
        nearest = depth[np.clip(np.rint(yi).astype(int), 0, h - 1), np.clip(np.rint(xi).astype(int), 0, w - 1)]
        smooth = np.isfinite(corners).all(axis=1) & (spread <= depth_tolerance(np.nanmin(corners, axis=1)))
    value = np.where(smooth, bilinear, nearest)
    value[~np.isfinite(value)] = np.nan
    out[inside] = value
    return out


def neighbour_depth_range(depth, u):
    """Min and max of the finite depths of the 4 neighbours of sub-pixel u (N x 2); NaN outside the
    image or without a finite neighbour (eval's CorrespondenceOracle::WithinNeighbourDepths)."""
    lowest, highest = np.full(len(u), np.nan), np.full(len(u), np.nan)
    inside, corners, _, _ = neighbour_depths(depth, u)
    if not inside.any():
        return lowest, highest
    corners = np.where(corners > 0, corners, np.nan)
    with np.errstate(invalid="ignore"), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        lowest[inside], highest[inside] = np.nanmin(corners, axis=1), np.nanmax(corners, axis=1)
    return lowest, highest


def project_truth(ds, i, j, u):
    """u' in frame j of the pixels u (N x 2) of frame i, NaN where u is not visible in j."""
    z = lookup_depth(ds.depth(i), u)
    kinv = np.linalg.inv(ds.k)
    rays = (kinv @ np.column_stack([u, np.ones(len(u))]).T).T
    point_i = rays * z[:, None]
    j_from_i = np.linalg.inv(ds.world_from_cam[j]) @ ds.world_from_cam[i]
    point_j = (j_from_i[:3, :3] @ point_i.T).T + j_from_i[:3, 3]
    out = np.full((len(u), 2), np.nan)
    front = np.isfinite(z) & (point_j[:, 2] > 1e-6)
    if not front.any():
        return out
    pix = (ds.k @ point_j[front].T).T
    pix = pix[:, :2] / pix[:, 2:3]
    zj = lookup_depth(ds.depth(j), pix)
    z = point_j[front, 2]
    lowest, highest = neighbour_depth_range(ds.depth(j), pix)
    with np.errstate(invalid="ignore"):
        visible = np.isfinite(zj) & (np.abs(z - zj) <= depth_tolerance(z))
        # As eval's oracle: also visible within the neighbours' depth range (edges, oblique walls).
        visible |= np.isfinite(lowest) & (z >= lowest - depth_tolerance(z)) & (z <= highest + depth_tolerance(z))
    idx = np.flatnonzero(front)[visible]
    out[idx] = pix[visible]
    return out


def overlap_and_scale(ds, i, j, step_px=8):
    ys, xs = np.mgrid[step_px // 2:ds.height:step_px, step_px // 2:ds.width:step_px]
    u = np.column_stack([xs.ravel(), ys.ravel()]).astype(float)
    valid = np.isfinite(ds.depth(i)[ys.ravel(), xs.ravel()])
    if valid.sum() == 0:
        return 0.0, 1.0
    u = u[valid]
    v = project_truth(ds, i, j, u)
    seen = np.isfinite(v[:, 0])
    overlap = seen.sum() / len(u)
    if seen.sum() < 10:
        return overlap, 1.0
    # Scale change: ratio of the depths of the same surface points in the two views.
    zi = lookup_depth(ds.depth(i), u[seen])
    zj = lookup_depth(ds.depth(j), v[seen])
    return overlap, float(np.nanmedian(zi / zj))


def view_angle_deg(ds, i, j):
    """Angle between the optical axes (for a ground robot this is the yaw change)."""
    zi, zj = ds.world_from_cam[i][:3, 2], ds.world_from_cam[j][:3, 2]
    return math.degrees(math.acos(max(-1.0, min(1.0, float(zi @ zj)))))


# ---- pairs -------------------------------------------------------------------------------------
def candidate_pairs(ds, stride, min_time_s=5.0, min_path_m=2.0):
    frames = list(range(0, ds.num_frames, stride))
    out = []
    for a_index, i in enumerate(frames):
        for j in frames[a_index + 1:]:
            if ds.times_s[j] - ds.times_s[i] < min_time_s or ds.path_m[j] - ds.path_m[i] < min_path_m:
                continue
            # Cheap pre-filter: cameras close together and looking roughly the same way.
            if np.linalg.norm(ds.world_from_cam[i][:3, 3] - ds.world_from_cam[j][:3, 3]) > 2.5:
                continue
            if view_angle_deg(ds, i, j) > 65:
                continue
            out.append((i, j))
    return out


def describe_pairs(ds, pairs):
    rows = []
    for i, j in pairs:
        overlap, scale = overlap_and_scale(ds, i, j)
        rows.append({"i": i, "j": j, "overlap": overlap, "scale": scale, "yaw_deg": view_angle_deg(ds, i, j)})
    return rows


def pick_table_pairs(rows, count, rng):
    good = [r for r in rows if 0.3 <= r["overlap"] <= 0.8 and (r["yaw_deg"] >= 15 or max(r["scale"], 1 / r["scale"]) >= 1.3)]
    if len(good) <= count:
        return good
    picked = rng.choice(len(good), size=count, replace=False)
    return [good[k] for k in sorted(picked)]


# ---- running the matchers ----------------------------------------------------------------------
def run_match(tools, method, image_a, image_b, out_csv, overrides, repeat, outputs=()):
    """outputs: more of match's output options (--initial FILE, --corners FILE, ...)."""
    method, extra = VARIANTS.get(method, (method, []))
    cmd = [os.path.join(tools, "slam", "loopbench-slam"), "match", image_a, image_b, "--method", method,
           "--out", out_csv, "--repeat", str(repeat)] + list(outputs)
    for o in list(overrides) + extra:
        cmd += ["--set", o]
    text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    ms = float(re.search(r"matching time: ([0-9.]+) ms", text).group(1))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # a CSV with no matches is a header only
        data = np.loadtxt(out_csv, delimiter=",", skiprows=1, usecols=(0, 1, 2, 3), ndmin=2)
    return data.reshape(-1, 4), ms


def seed_spread(per_seed, sift_correct):
    """The corner matcher's Table I totals per matcher seed, and their range: per_seed maps a seed
    to (correct, matches) per pair at 2 px, sift_correct is SIFT's correct count per pair (the same
    pairs, in the same order). The triples are drawn at random, so which pairs a run matches
    depends on the seed; one seed's totals alone overstate what the matcher settles."""
    rows = []
    for seed in sorted(per_seed):
        pairs = per_seed[seed]
        if len(pairs) != len(sift_correct):
            raise ValueError("seed %d: %d pairs, SIFT has %d" % (seed, len(pairs), len(sift_correct)))
        correct = sum(c for c, _ in pairs)
        matches = sum(n for _, n in pairs)
        rows.append({"seed": seed, "correct_2px": correct, "matches": matches,
                     "accuracy_2px": correct / matches if matches else 0.0,
                     "pairs_beating_sift": sum(1 for (c, _), s in zip(pairs, sift_correct) if c > s)})
    spread = {k: [min(r[k] for r in rows), max(r[k] for r in rows)]
              for k in ("correct_2px", "accuracy_2px", "pairs_beating_sift")} if rows else {}
    return rows, spread


def score(ds, i, j, matches):
    if len(matches) == 0:
        return np.zeros(0)
    truth = project_truth(ds, i, j, matches[:, :2])
    error = np.linalg.norm(truth - matches[:, 2:4], axis=1)
    error[~np.isfinite(error)] = np.inf
    return error


def diagnose(ds, i, j, corners_a, corners_b, initial, eps_px=2.0):
    """Where the corner matcher's pair (i, j) is lost, stage by stage: image i's corners whose
    true image lies in j ("visible"), those with a corner of j within eps_px of it ("repeatable":
    the most any corner-to-corner match can get right), and step 1's NCC candidates within eps_px
    of the truth (the triples' raw material). corners_*: N x 2, initial: M x 4 (xa, ya, xb, yb)."""
    corners_a = np.asarray(corners_a, float).reshape(-1, 2)
    corners_b = np.asarray(corners_b, float).reshape(-1, 2)
    truth = project_truth(ds, i, j, corners_a) if len(corners_a) else np.zeros((0, 2))
    visible = np.isfinite(truth[:, 0])
    repeatable = 0
    if visible.any() and len(corners_b):
        gap = np.linalg.norm(truth[visible][:, None, :] - corners_b[None, :, :], axis=2).min(axis=1)
        repeatable = int((gap <= eps_px).sum())
    initial = np.asarray(initial, float).reshape(-1, 4)
    return {"corners_a": len(corners_a), "corners_b": len(corners_b), "visible": int(visible.sum()),
            "repeatable": repeatable, "initial": len(initial),
            "initial_right": int((score(ds, i, j, initial) <= eps_px).sum())}


def read_corners_csv(path):
    """loopbench-slam match --corners: image,x,y rows -> (corners of a, corners of b)."""
    a, b = [], []
    with open(path) as f:
        next(f)
        for line in f:
            name, x, y = line.strip().split(",")
            (a if name == "a" else b).append((float(x), float(y)))
    return np.array(a).reshape(-1, 2), np.array(b).reshape(-1, 2)


def diagnosis_stem(out_dir, scene, r):
    """Where the corner matcher's run on a pair leaves its corners and step 1's candidates (--diagnose)."""
    return os.path.join(out_dir, "%s_%06d_%06d_diagnosis" % (scene, r["i"], r["j"]))


def diagnosis_outputs(out_dir, scene, r):
    stem = diagnosis_stem(out_dir, scene, r)
    return ["--initial", stem + "_initial.csv", "--corners", stem + "_corners.csv"]


def run_diagnosis(table_rows, out_dir, results):
    """diagnose() on every Table I pair, from the corners and step 1's candidates that the Table I
    run of the corner matcher wrote (diagnosis_outputs)."""
    rows = []
    print("\ndiagnosis of the corner matcher (eps 2 px): corners of i whose true image is in j (visible), with a "
          "corner of j there (repeatable); step 1's NCC candidates that are right; the final correct matches")
    print("%-9s %5s %5s %11s %8s %11s %15s %9s" % ("scene", "i", "j", "corners i/j", "visible", "repeatable",
                                                   "initial right", "correct"))
    for scene, ds, r in table_rows:
        stem = diagnosis_stem(out_dir, scene, r)
        corners_a, corners_b = read_corners_csv(stem + "_corners.csv")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)  # no candidates: a header only
            initial = np.loadtxt(stem + "_initial.csv", delimiter=",", skiprows=1, usecols=(0, 1, 2, 3), ndmin=2)
        d = diagnose(ds, r["i"], r["j"], corners_a, corners_b, initial)
        d.update({"scene": scene, "i": r["i"], "j": r["j"], "yaw_deg": r["yaw_deg"], "scale": r["scale"],
                  "correct_2px": int((results[(scene, r["i"], r["j"])]["corner"]["errors"] <= 2).sum())})
        ds.forget_depths()
        rows.append(d)
        print("%-9s %5d %5d %5d/%5d %8d %11d %8d/%6d %9d" % (scene, r["i"], r["j"], d["corners_a"], d["corners_b"],
                                                            d["visible"], d["repeatable"], d["initial_right"],
                                                            d["initial"], d["correct_2px"]), flush=True)
    return rows


def ensure_dataset(build, work, scene, width, height):
    folder = os.path.join(work, scene)
    if os.path.exists(os.path.join(folder, "dataset.json")):
        return folder
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    cmd = [os.path.join(build, "sim", "loopbench-sim"), "render", "--scene", os.path.join(src, "scenes", scene + ".json"),
           "--trajectory", os.path.join(src, "scenes", "trajectories", scene + ".json"), "--out", folder,
           "--set", "rig.width=%d" % width, "--set", "rig.height=%d" % height]
    print("rendering:", " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)
    return folder


def select_pairs(args, rng):
    """The Table I pairs and the view-change pairs, cached in WORK/pairs-*.json so sweep points do
    not recompute overlaps (the selection depends only on the datasets and these arguments)."""
    scenes = [s for s in args.scenes.split(",") if s]
    key = "pairs-%s-n%d-v%d-s%d-seed%d.json" % ("_".join(scenes), args.pairs, args.sweep_pairs, args.stride, args.seed)
    cache = os.path.join(args.work, key)
    datasets = {scene: Dataset(ensure_dataset(args.build, args.work, scene, args.width, args.height)) for scene in scenes}
    if os.path.exists(cache):
        with open(cache) as f:
            saved = json.load(f)
        return ([(s, datasets[s], r) for s, r in saved["table"]], [(s, datasets[s], r) for s, r in saved["sweep"]])
    table_rows, sweep_rows = [], []
    per_scene = [args.pairs // len(scenes) + (1 if k < args.pairs % len(scenes) else 0) for k in range(len(scenes))]
    for scene, count in zip(scenes, per_scene):
        ds = datasets[scene]
        rows = describe_pairs(ds, candidate_pairs(ds, args.stride))
        for r in pick_table_pairs(rows, count, rng):
            table_rows.append((scene, ds, r))
        usable = [r for r in rows if r["overlap"] >= 0.3]
        if usable:
            take = rng.choice(len(usable), size=min(len(usable), args.sweep_pairs // len(scenes)), replace=False)
            sweep_rows += [(scene, ds, usable[k]) for k in sorted(take)]
        print("%s: %d candidate pairs, %d in the Table I band" % (scene, len(rows), sum(1 for t in table_rows if t[0] == scene)), flush=True)
    tmp = cache + ".%d.tmp" % os.getpid()
    with open(tmp, "w") as f:
        json.dump({"table": [(s, r) for s, _, r in table_rows], "sweep": [(s, r) for s, _, r in sweep_rows]}, f, indent=1)
    os.replace(tmp, cache)
    return table_rows, sweep_rows


def run_bench(args, table_rows):
    """Corner matcher and SIFT on the same pairs in one process (loopbench-slam match-bench)."""
    cmd = [os.path.join(args.build, "slam", "loopbench-slam"), "match-bench", "--repeat", str(args.repeat)]
    for _, ds, r in table_rows:
        cmd += [ds.left(r["i"]), ds.left(r["j"])]
    for o in args.overrides:
        cmd += ["--set", o]
    text = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    m = re.search(r"mean per pair: corner ([0-9.]+) ms, sift ([0-9.]+) ms; time ratio corner/sift = ([0-9.]+)", text)
    return {"corner_ms": float(m.group(1)), "sift_ms": float(m.group(2)), "ratio": float(m.group(3))}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--build", default="build", help="build folder holding sim/loopbench-sim and slam/loopbench-slam")
    parser.add_argument("--work", default="/tmp/loopbench_table1", help="datasets (WORK/<scene>/) and the pair cache")
    parser.add_argument("--out", help="matches CSVs, table1.json and the plot (default: WORK)")
    parser.add_argument("--pairs", type=int, default=20)
    parser.add_argument("--sweep-pairs", type=int, default=60, help="pairs for the view-change plots")
    parser.add_argument("--stride", type=int, default=10, help="frame stride when listing candidate pairs")
    parser.add_argument("--repeat", type=int, default=3, help="timing runs per pair (median)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--width", type=int, default=320)
    parser.add_argument("--height", type=int, default=240)
    parser.add_argument("--scenes", default=",".join(SCENES), help="comma-separated scene names")
    parser.add_argument("--methods", default=",".join(METHODS),
                        help="comma-separated: corner, sift, sift-ransac, corner-siftori (orientation 'sift')")
    parser.add_argument("--set", dest="overrides", action="append", default=[], help="matcher override, repeatable")
    parser.add_argument("--metrics-out", help="write a flat metrics JSON (sweep point): accuracy_2px, correct_2px, ...")
    parser.add_argument("--no-plot", action="store_true", help="skip the view-change plot (and its extra pairs)")
    parser.add_argument("--no-bench", action="store_true", help="skip the one-process timing of corner vs SIFT")
    parser.add_argument("--diagnose", action="store_true",
                        help="per pair, where the corner matcher loses it: visible and repeatable corners, right NCC "
                             "candidates (table1.json: diagnosis; the Table I run writes them)")
    parser.add_argument("--matcher-seeds", default="",
                        help="comma-separated loop.corner.seed values: the corner matcher's totals per seed and their range")
    args = parser.parse_args()
    # String-level, so WORK given as DATA/office/.. (the sweep) stays DATA even when office is a symlink.
    args.work = os.path.normpath(args.work)
    out_dir = args.out or args.work
    os.makedirs(args.work, exist_ok=True)
    os.makedirs(out_dir, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    methods = [m for m in args.methods.split(",") if m]
    for m in methods:
        if m not in METHODS and m not in VARIANTS:
            sys.exit("--methods: unknown method %r" % m)

    table_rows, sweep_rows = select_pairs(args, rng)
    results = {}

    def evaluate(scene, ds, r, diagnose=False):
        key = (scene, r["i"], r["j"])
        if key in results:
            return results[key]
        out = {}
        for method in methods:
            csv = os.path.join(out_dir, "%s_%06d_%06d_%s.csv" % (scene, r["i"], r["j"], method))
            outputs = diagnosis_outputs(out_dir, scene, r) if diagnose and method == "corner" else ()
            matches, ms = run_match(args.build, method, ds.left(r["i"]), ds.left(r["j"]), csv, args.overrides,
                                    args.repeat, outputs)
            out[method] = {"errors": score(ds, r["i"], r["j"], matches), "ms": ms}
        results[key] = out
        return out

    print("\nTable I (seed 000), %d pairs at %dx%d; correct = within eps px of the depth-based truth" % (len(table_rows), args.width, args.height))
    print("%-9s %5s %5s %6s %6s  %s" % ("scene", "i", "j", "yaw", "scale", "  ".join("%-22s" % m for m in methods)))
    per_pair_wins = 0
    for scene, ds, r in table_rows:
        out = evaluate(scene, ds, r, diagnose=args.diagnose)
        cells = []
        for m in methods:
            e = out[m]["errors"]
            cells.append("%4d/%4d %5.1f%% %5.0fms" % ((e <= 2).sum(), len(e), 100 * (e <= 2).mean() if len(e) else 0, out[m]["ms"]))
        if "corner" in out and "sift" in out:
            per_pair_wins += (out["corner"]["errors"] <= 2).sum() > (out["sift"]["errors"] <= 2).sum()
        print("%-9s %5d %5d %5.1f° %5.2fx  %s" % (scene, r["i"], r["j"], r["yaw_deg"], r["scale"], "  ".join(cells)), flush=True)

    summary = {"pairs": len(table_rows), "resolution": [args.width, args.height], "overrides": args.overrides,
               "scenes": sorted({s for s, _, _ in table_rows}), "methods": {}}
    print("\n%-15s %6s %18s %14s %16s" % ("method", "eps", "correct/matches", "correct", "mean time/pair"))
    for m in methods:
        errors = np.concatenate([results[(s, r["i"], r["j"])][m]["errors"] for s, _, r in table_rows]) if table_rows else np.zeros(0)
        ms = np.mean([results[(s, r["i"], r["j"])][m]["ms"] for s, _, r in table_rows]) if table_rows else float("nan")
        summary["methods"][m] = {"matches": int(len(errors)), "mean_ms": float(ms), "by_eps": {}}
        for eps in EPSILONS_PX:
            correct = int((errors <= eps).sum())
            rate = correct / len(errors) if len(errors) else 0.0
            summary["methods"][m]["by_eps"][str(eps)] = {"correct": correct, "rate": rate}
            print("%-15s %6.1f %17.2f%% %14d %13.1f ms" % (m, eps, 100 * rate, correct, ms))
    if "corner" in methods and "sift" in methods:
        summary["corner_more_correct_than_sift_pairs"] = int(per_pair_wins)
        print("\npairs where corner has more correct matches than SIFT (eps 2 px): %d / %d" % (per_pair_wins, len(table_rows)))
        if not args.no_bench and table_rows:
            bench = run_bench(args, table_rows)
            summary["bench_one_process"] = bench
            print("one process (match-bench, median of %d): corner %.2f ms, sift %.2f ms per pair; ratio %.3f"
                  % (args.repeat, bench["corner_ms"], bench["sift_ms"], bench["ratio"]))
    if args.diagnose and "corner" in methods:
        summary["diagnosis"] = run_diagnosis(table_rows, out_dir, results)
    seeds = [int(x) for x in args.matcher_seeds.split(",") if x.strip()]
    if seeds and "corner" in methods and "sift" in methods:
        sift_correct = [int((results[(sc, r["i"], r["j"])]["sift"]["errors"] <= 2).sum()) for sc, _, r in table_rows]
        per_seed = {}
        for seed in seeds:
            pairs = []
            for scene, ds, r in table_rows:
                csv = os.path.join(out_dir, "%s_%06d_%06d_corner_seed%d.csv" % (scene, r["i"], r["j"], seed))
                matches, _ = run_match(args.build, "corner", ds.left(r["i"]), ds.left(r["j"]), csv,
                                       list(args.overrides) + ["loop.corner.seed=%d" % seed], 1)
                e = score(ds, r["i"], r["j"], matches)
                pairs.append((int((e <= 2).sum()), len(e)))
            per_seed[seed] = pairs
        rows, spread = seed_spread(per_seed, sift_correct)
        print("\ncorner matcher by seed (loop.corner.seed), eps 2 px:")
        for row in rows:
            print("  seed %-4d %5d correct of %5d (%.2f%%), more than SIFT on %d / %d pairs"
                  % (row["seed"], row["correct_2px"], row["matches"], 100 * row["accuracy_2px"], row["pairs_beating_sift"],
                     len(table_rows)))
        print("  range: %d-%d correct, %.2f-%.2f%%, %d-%d pairs" % (
            spread["correct_2px"][0], spread["correct_2px"][1], 100 * spread["accuracy_2px"][0],
            100 * spread["accuracy_2px"][1], spread["pairs_beating_sift"][0], spread["pairs_beating_sift"][1]))
        summary["corner_by_seed"] = rows
        summary["corner_seed_range"] = spread
    with open(os.path.join(out_dir, "table1.json"), "w") as f:
        json.dump(summary, f, indent=1)

    if args.metrics_out:
        first = summary["methods"][methods[0]]
        metrics = {"method": methods[0], "pairs": len(table_rows), "overrides": args.overrides,
                   "accuracy_2px": first["by_eps"]["2.0"]["rate"], "correct_2px": first["by_eps"]["2.0"]["correct"],
                   "correct_per_pair_2px": first["by_eps"]["2.0"]["correct"] / max(1, len(table_rows)),
                   "matches": first["matches"], "mean_ms_per_pair": first["mean_ms"],
                   "by_eps": first["by_eps"]}
        tmp = args.metrics_out + ".tmp"
        with open(tmp, "w") as f:
            json.dump(metrics, f, indent=1)
        os.replace(tmp, args.metrics_out)

    if not args.no_plot:
        plot_sweep(args, out_dir, methods, [(s, ds, r, evaluate(s, ds, r)) for s, ds, r in sweep_rows])


def plot_sweep(args, out_dir, methods, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if not rows:
        return
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    colours = {"corner": "tab:blue", "sift": "tab:orange", "sift-ransac": "tab:green", "corner-siftori": "tab:purple"}
    for m in methods:
        colour = colours[m]
        yaw = np.array([r["yaw_deg"] for _, _, r, _ in rows])
        scale = np.array([r["scale"] for _, _, r, _ in rows])
        acc = np.array([100 * (o[m]["errors"] <= 2).mean() if len(o[m]["errors"]) else np.nan for *_, o in rows])
        cnt = np.array([(o[m]["errors"] <= 2).sum() for *_, o in rows])
        axes[0, 0].scatter(yaw, acc, s=14, c=colour, label=m)
        axes[1, 0].scatter(yaw, cnt, s=14, c=colour, label=m)
        axes[0, 1].scatter(scale, acc, s=14, c=colour, label=m)
        axes[1, 1].scatter(scale, cnt, s=14, c=colour, label=m)
    for ax in axes[:, 0]:
        ax.set_xlim(0, 60)
        ax.set_xlabel("view change: angle between optical axes (deg)")
    for ax in axes[:, 1]:
        ax.set_xscale("log")
        ax.set_xlim(0.5, 2)
        ax.set_xlabel("scale change (median depth ratio)")
    for ax in axes[0]:
        ax.set_ylabel("correct / matches at 2 px (%)")
        ax.set_ylim(0, 101)
    for ax in axes[1]:
        ax.set_ylabel("correct matches at 2 px")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
        ax.legend()
    fig.suptitle("Corner matcher (seed 000 §III) vs SIFT on %d rendered pairs (overlap >= 0.3)" % len(rows))
    fig.tight_layout()
    out = os.path.join(out_dir, "matching_vs_view_change.png")
    fig.savefig(out, dpi=110)
    print("plot:", out)


if __name__ == "__main__":
    main()
