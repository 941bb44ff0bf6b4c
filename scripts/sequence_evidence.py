#!/usr/bin/python3
"""Why the appearance detector (seed 001) accepted or rejected each sequence, pair by pair.

A significant Smith-Waterman sequence is accepted only when the loop geometry confirms enough of
its pairs (loop.appearance.min_verified_pairs and min_verified_fraction over the pairs tried), it
is no look-alike of a stronger sequence, and it is not ruled out transitively. A sequence that
misses the fraction by a pair or two takes all of its pairs with it, so the recall moves by more
than the tuning does (the lobby's sequence 530-845 against 0-245 confirms 51 of 106 pairs at one
noise seed and passes at another), unless a third pass closes enough of its pairs
(loop.appearance.triangle_min_pairs). This prints each sequence's verdict and the geometry's
verdict on each of its pairs in order:

  scripts/sequence_evidence.py APPEARANCE_OUT [--eval EVAL_OUT] [--all]

APPEARANCE_OUT is the --out folder of `loopbench-slam appearance` (its sequences.json,
appearance_candidates.json and config.json). A pair is drawn as
  C  confirms its sequence (verified with the geometry's own counts)
  v  verified with the lower counts of a confirmed sequence only (confirmed_min_*)
  g  verified on a second try from a neighbouring pair's pose (loop.appearance.neighbour_guided_pairs)
  n  a temporal neighbour (near_revisit_s, min_time_apart_s): counts neither way
  .  tried and not verified
  _  not tried (verify_step)
and, below, A for each pair that was accepted as a loop, T for each confirming pair that a third
pass closed (loop.appearance.triangle_min_pairs: a sequence under the fraction is accepted when
enough of its pairs are), and J for each accepted pair un-accepted because its pose jumps from
every accepted neighbour of its sequence (loop.appearance.pose_jump_rows), I for each one un-accepted
because its island of the sequence lacks evidence of its own (loop.appearance.island_gap_pairs). --all also lists the sequences that are not significant (they have no geometry). --eval EVAL_OUT (the
--out folder of `loopbench-eval loops`) adds why each missed ground-truth revisit frame was
missed, split by the view change to its easiest partner, and after each sequence's verdict the
pose errors of its verified pairs against the ground truth (candidates.csv): whether a rejected
sequence was a true revisit, or an accepted one a look-alike aligned one period off. Bad input: one line naming the file,
exit 2.
"""
import argparse
import collections
import csv
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from loopbench_scripts.errors import EXIT_INPUT, InputError  # noqa: E402
from loopbench_scripts.json_fields import Fields, read_json  # noqa: E402


def take(record, path, place, key, kind):
    """record[key], checked to be of `kind` (json_fields' kinds); the record's other keys are left alone."""
    return Fields(record, place, path).take(key, kind, required=True)


def load(folder):
    """(sequences, candidates by sequence index, min_verified_pairs, min_verified_fraction)."""
    seq_path = os.path.join(folder, "sequences.json")
    cand_path = os.path.join(folder, "appearance_candidates.json")
    config_path = os.path.join(folder, "config.json")
    sequences = take(read_json(seq_path), seq_path, "", "sequences", "list")
    candidates = take(read_json(cand_path), cand_path, "", "candidates", "list")
    config = read_json(config_path)
    appearance = take(take(config, config_path, "", "loop", "object"), config_path, "loop", "appearance", "object")
    min_pairs = take(appearance, config_path, "loop.appearance", "min_verified_pairs", "integer")
    min_fraction = take(appearance, config_path, "loop.appearance", "min_verified_fraction", "number")
    for k, s in enumerate(sequences):
        for key, kind in (("first", "list"), ("last", "list"), ("p_value", "number"), ("look_alike", "bool")):
            take(s, seq_path, "sequences[%d]" % k, key, kind)
        for key in ("first", "last"):
            if len(s[key]) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) for v in s[key]):
                raise InputError(seq_path, "sequences[%d].%s" % (k, key), "expected [query row frame, match frame]")
    by_sequence = collections.defaultdict(list)
    for k, c in enumerate(candidates):
        place = "candidates[%d]" % k
        index = take(c, cand_path, place, "sequence", "integer")
        take(c, cand_path, place, "query_frame", "integer")
        take(c, cand_path, place, "match_frame", "integer")
        if not 0 <= index < len(sequences):
            raise InputError(cand_path, place + ".sequence",
                             "candidate of sequence %d; expected 0-%d (sequences.json)" % (index, len(sequences) - 1))
        for key in ("verified", "confirms", "accepted", "near_neighbour", "extension", "significant", "look_alike"):
            take(c, cand_path, place, key, "bool")
        # Flags written since the third-pass test (loop.appearance.triangle_min_pairs), the pose-jump
        # test (pose_jump_rows), the island test (island_gap_pairs) and the neighbour-guided retries
        # (neighbour_guided_pairs): absent in older outputs.
        for key in ("triangle", "pose_jump", "unconfirmed_island", "neighbour_guided"):
            c[key] = Fields(c, place, cand_path).take(key, "bool", default=False)
        take(c, cand_path, place, "message", "string")
        by_sequence[index].append(c)
    return sequences, by_sequence, min_pairs, min_fraction


def letter(c):
    if not c["message"]:
        return "_"
    if c["near_neighbour"]:
        return "n"
    if c["confirms"]:
        return "C"
    if c["verified"] and c["neighbour_guided"]:
        return "g"
    if c["verified"]:
        return "v"
    return "."


def verdict(sequence, pairs, min_pairs, min_fraction):
    """One line: why the sequence's pairs were or were not accepted, and the counts behind it."""
    own = [c for c in pairs if not c["extension"]]
    if not any(c["significant"] for c in own):
        return "not significant", 0, 0
    tried = [c for c in own if c["message"] and not c["near_neighbour"]]
    confirming = sum(c["confirms"] for c in own)
    if any(c["accepted"] for c in pairs):
        closed = sum(c["triangle"] for c in own)
        if closed and confirming < min_fraction * len(tried):
            return "accepted: %d pairs closed by a third pass (under min_verified_fraction %.2f)" % (
                closed, min_fraction), confirming, len(tried)
        return "accepted", confirming, len(tried)
    if sequence["look_alike"]:
        return "look-alike", confirming, len(tried)
    if confirming < min_pairs:
        return "fewer than %d confirming pairs" % min_pairs, confirming, len(tried)
    if confirming < min_fraction * len(tried):
        return "under min_verified_fraction %.2f" % min_fraction, confirming, len(tried)
    return "rejected otherwise (transitive look-alike)", confirming, len(tried)


def miss_reason(candidates):
    """Why a missed revisit frame's candidates (all of its sequences') gave no accepted loop."""
    if not candidates:
        return "no candidate"
    if any(c["pose_jump"] for c in candidates):
        return "verified, pose jumps from its neighbours'"
    if any(c["unconfirmed_island"] for c in candidates):
        return "verified, in an island of its sequence without evidence of its own"
    if any(c["verified"] and not c["accepted"] for c in candidates):
        return "verified, sequence not accepted"
    significant = [c for c in candidates if c["significant"]]
    if not significant:
        return "not significant"
    if all(c["look_alike"] for c in significant):
        return "look-alike"
    messages = collections.Counter(c["message"].split(";")[0].split("(")[0].strip() or "not tried" for c in significant)
    return "unverified: " + messages.most_common(1)[0][0]


def read_eval_csv(path):
    """The rows of one of loopbench-eval loops' CSV files as dicts; InputError when unreadable."""
    try:
        with open(path, newline="") as f:
            return list(csv.DictReader(f))
    except OSError as e:
        raise InputError(path, "", "cannot read: %s; expected loopbench-eval loops' %s" % (e.strerror, os.path.basename(path)))


def read_gt_queries(path):
    rows = read_eval_csv(path)
    for n, row in enumerate(rows, start=2):
        try:
            row["frame"] = int(row["frame"])
            row["accepted"] = int(row["accepted"])
            row.setdefault("view_change", "all")
        except (KeyError, TypeError, ValueError):
            raise InputError(path, "line %d" % n, "expected integer frame and accepted columns")
    return rows


def read_pose_errors(path):
    """(query_frame, match_frame) -> pose_error_m of every candidate with a pose in loopbench-eval
    loops' candidates.csv (the query camera's distance from where the ground truth puts it). An
    older eval's file without the column gives none."""
    errors = {}
    for n, row in enumerate(read_eval_csv(path), start=2):
        text = row.get("pose_error_m") or ""
        if not text:
            continue
        try:
            errors[(int(row["query_frame"]), int(row["match_frame"]))] = float(text)
        except (KeyError, TypeError, ValueError):
            raise InputError(path, "line %d" % n, "expected integer query_frame, match_frame and a number pose_error_m")
    return errors


def pose_summary(pairs, pose_errors):
    """The pose errors of a sequence's verified pairs: '  poses: median 0.12 m, 3 of 40 > 1 m', or ''.
    A look-alike flag or a rejection says nothing of whether the sequence is true; its poses do."""
    errors = sorted(pose_errors[(c["query_frame"], c["match_frame"])] for c in pairs
                    if c["verified"] and (c["query_frame"], c["match_frame"]) in pose_errors)
    if not errors:
        return ""
    median = errors[(len(errors) - 1) // 2]  # the lower middle value, as eval's median
    return "  poses: median %.2f m, %d of %d > 1 m" % (median, sum(e > 1.0 for e in errors), len(errors))


def print_sequences(sequences, by_sequence, min_pairs, min_fraction, everything, pose_errors=None):
    print("seq  query frames  match frames  p-value   confirms/tried  verdict")
    for index, sequence in enumerate(sequences):
        pairs = by_sequence.get(index, [])
        why, confirming, tried = verdict(sequence, pairs, min_pairs, min_fraction)
        if why == "not significant" and not everything:
            continue
        (q0, m0), (q1, m1) = sequence["first"], sequence["last"]
        counts = "%d/%d" % (confirming, tried) if tried else "-"
        poses = pose_summary(pairs, pose_errors) if pose_errors else ""
        print("%3d  %5d-%-6d  %5d-%-6d  %.1e  %14s  %s%s" % (index, q0, q1, m0, m1, sequence["p_value"], counts, why,
                                                           poses))
        for label, part in (("", [c for c in pairs if not c["extension"]]),
                            ("extension: ", [c for c in pairs if c["extension"]])):
            pattern = "".join(letter(c) for c in part)
            if not pattern.strip("_"):
                continue
            print("     " + label + pattern)
            if any(c["accepted"] for c in part):
                print("     " + " " * len(label) + "".join("A" if c["accepted"] else " " for c in part).rstrip())
            if any(c["triangle"] for c in part):
                print("     " + " " * len(label) + "".join("T" if c["triangle"] else " " for c in part).rstrip())
            if any(c["pose_jump"] for c in part):
                print("     " + " " * len(label) + "".join("J" if c["pose_jump"] else " " for c in part).rstrip())
            if any(c["unconfirmed_island"] for c in part):
                print("     " + " " * len(label) + "".join("I" if c["unconfirmed_island"] else " " for c in part).rstrip())


def print_misses(queries, by_sequence):
    by_query = collections.defaultdict(list)
    for pairs in by_sequence.values():
        for c in pairs:
            by_query[c["query_frame"]].append(c)
    missed = collections.Counter()
    for row in queries:
        if not row["accepted"]:
            missed[(miss_reason(by_query.get(row["frame"], [])), row["view_change"])] += 1
    hits = sum(row["accepted"] for row in queries)
    print("\nrevisit frames: %d, accepted loops at %d; missed ones by reason and view change:" % (len(queries), hits))
    for (reason, view), count in sorted(missed.items(), key=lambda kv: (-kv[1], kv[0])):
        print("  %4d  %-9s  %s" % (count, view, reason))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("appearance_out")
    parser.add_argument("--eval", dest="eval_out", help="loopbench-eval loops --out folder: why revisits were missed")
    parser.add_argument("--all", action="store_true", help="also the sequences that are not significant")
    args = parser.parse_args()
    # Every input is read before anything is printed: bad input leaves no partial table.
    try:
        sequences, by_sequence, min_pairs, min_fraction = load(args.appearance_out)
        queries = read_gt_queries(os.path.join(args.eval_out, "gt_queries.csv")) if args.eval_out else None
        pose_errors = read_pose_errors(os.path.join(args.eval_out, "candidates.csv")) if args.eval_out else None
    except InputError as e:
        print("sequence_evidence.py: %s" % e, file=sys.stderr)
        return EXIT_INPUT
    print_sequences(sequences, by_sequence, min_pairs, min_fraction, args.all, pose_errors)
    if queries is not None:
        print_misses(queries, by_sequence)
    return 0


if __name__ == "__main__":
    sys.exit(main())
