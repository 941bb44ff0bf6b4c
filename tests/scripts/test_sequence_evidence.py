"""sequence_evidence.py: each sequence's verdict from its pairs (accepted, under the verified
fraction, too few confirming pairs, look-alike, not significant), the pair patterns, the missed
revisit frames by reason, and one-line errors (exit 2) on missing or malformed inputs."""
import csv
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "sequence_evidence.py")


def candidate(sequence, query, match, code, accepted=False, extension=False, significant=True):
    """A pair as the detector writes it; code: C confirms, v verified only, n neighbour, . failed, _ untried."""
    return {"sequence": sequence, "query_frame": query, "match_frame": match, "significant": significant,
            "verified": code in "Cv", "confirms": code == "C", "near_neighbour": code == "n",
            "accepted": accepted, "extension": extension, "look_alike": False,
            "message": {"C": "ok", "v": "ok", "n": "not more than min_time_apart_s apart",
                        ".": "too few essential-matrix inliers (7); stereo fallback: no pose", "_": ""}[code]}


def sequence(first, last, p_value, look_alike=False):
    return {"first": first, "last": last, "p_value": p_value, "look_alike": look_alike, "eta": 1.0,
            "length": 1, "reversed": False, "verified_pairs": 0}


class SequenceEvidenceTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.out = self.tmp.name
        pairs = []
        # 0: accepted (4 of 5 confirm; the failed pair is not accepted), with an extension pair.
        for k, code in enumerate("CC.CC"):
            pairs.append(candidate(0, 100 + 5 * k, 10 + 5 * k, code, accepted=code == "C"))
        pairs.append(candidate(0, 125, 35, "v", accepted=True, extension=True))
        # 1: 3 of 8 tried confirm (0.375 < 0.5); the neighbour and the untried pair do not count.
        for k, code in enumerate("C.C..C.n_."):
            pairs.append(candidate(1, 300 + 5 * k, 200 + 5 * k, code))
        # 2: 2 confirming pairs, fewer than min_verified_pairs (3).
        for k, code in enumerate("CC"):
            pairs.append(candidate(2, 400 + 5 * k, 50 + 5 * k, code))
        # 3: a look-alike, 4 of 4.
        for k, code in enumerate("CCCC"):
            pairs.append(candidate(3, 500 + 5 * k, 250 + 5 * k, code))
        # 4: not significant (no geometry).
        for k in range(3):
            pairs.append(candidate(4, 600 + 5 * k, 60 + 5 * k, "_", significant=False))
        sequences = [sequence([100, 10], [120, 30], 1e-9), sequence([300, 200], [345, 245], 1e-4),
                     sequence([400, 50], [405, 55], 2e-3), sequence([500, 250], [515, 265], 3e-3, look_alike=True),
                     sequence([600, 60], [610, 70], 0.4)]
        self.write("sequences.json", {"sequences": sequences, "frames": 200, "common_mode_removed": 1, "null": {}})
        self.write_candidates(pairs)
        self.write("config.json", {"loop": {"appearance": {"min_verified_pairs": 3, "min_verified_fraction": 0.5}}})
        os.makedirs(os.path.join(self.out, "eval"))
        with open(os.path.join(self.out, "eval", "gt_queries.csv"), "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["frame", "best_match_frame", "best_overlap", "partners", "detected", "accepted",
                             "easiest_match_frame", "easiest_distance_m", "easiest_angle_deg", "view_change"])
            for frame, accepted, view in [(100, 1, "near"), (110, 0, "near"), (300, 0, "moderate"),
                                          (305, 0, "moderate"), (600, 0, "far"), (900, 0, "far")]:
                writer.writerow([frame, 0, 0.5, 1, 0, accepted, 0, 1.0, 10.0, view])
        # Pose errors as eval writes them: sequence 0's verified pairs right (0.1-0.3 m, one 2 m
        # off), the look-alike's all 3-4 m off; the failed pair has no pose (empty fields).
        self.pose_errors = {(100, 10): 0.1, (105, 15): 0.3, (115, 25): 2.0, (120, 30): 0.2, (125, 35): 0.25,
                            (500, 250): 3.0, (505, 255): 3.5, (510, 260): 4.0, (515, 265): 3.2}
        self.write_candidates_csv(self.pose_errors)

    def write_candidates_csv(self, pose_errors, extra_row=None):
        with open(os.path.join(self.out, "eval", "candidates.csv"), "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["query_frame", "match_frame", "detector", "score", "verified", "accepted", "inliers",
                             "correct", "overlap", "pose_error_m", "pose_error_deg", "continuous_view"])
            writer.writerow([110, 20, "sequence", 1, 0, 0, 0, 1, 0.8, "", "", 0])
            for (q, m), error in pose_errors.items():
                writer.writerow([q, m, "sequence", 1, 1, 1, 30, 1, 0.8, "%.4f" % error, "1.0", 0])
            if extra_row:
                writer.writerow(extra_row)

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, name, value):
        with open(os.path.join(self.out, name), "w") as f:
            json.dump(value, f)

    def run_script(self, *args):
        return subprocess.run([sys.executable, SCRIPT, self.out, *args], capture_output=True, text=True)

    def read_candidates(self):
        with open(os.path.join(self.out, "appearance_candidates.json")) as f:
            return json.load(f)["candidates"]

    def write_candidates(self, pairs):
        self.write("appearance_candidates.json", {"candidates": pairs})

    def add_missed_query(self, frame):
        """A ground-truth revisit frame that no accepted loop found."""
        with open(os.path.join(self.out, "eval", "gt_queries.csv"), "a", newline="") as f:
            csv.writer(f).writerow([frame, 0, 0.5, 1, 1, 0, 0, 1.0, 10.0, "near"])

    def unaccept_and_run(self, candidates, flag, missed_frame):
        """The candidates (indices) un-accepted with `flag` set, `missed_frame` a missed revisit; runs
        the script with --eval: the candidates, its result and the line of sequence 0's pattern."""
        pairs = self.read_candidates()
        for k in candidates:
            pairs[k]["accepted"] = False
            pairs[k][flag] = True
        self.write_candidates(pairs)
        self.add_missed_query(missed_frame)
        result = self.run_script("--eval", os.path.join(self.out, "eval"))
        self.assertEqual(result.returncode, 0, result.stderr)
        return pairs, result, result.stdout.splitlines().index("     CC.CC")

    def assert_mistyped_flag_is_an_input_error(self, pairs, candidate, key, value):
        pairs[candidate][key] = value
        self.write_candidates(pairs)
        bad = self.run_script()
        self.assertEqual(bad.returncode, 2)
        self.assertIn(key, bad.stderr)

    def test_verdicts_and_patterns(self):
        result = self.run_script()
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = result.stdout.splitlines()
        verdicts = {int(line.split()[0]): line for line in lines[1:] if line[:3].strip().isdigit()}
        self.assertIn("4/5  accepted", verdicts[0])
        self.assertIn("3/8  under min_verified_fraction 0.50", verdicts[1])
        self.assertIn("fewer than 3 confirming pairs", verdicts[2])
        self.assertIn("look-alike", verdicts[3])
        self.assertNotIn(4, verdicts)  # not significant: only with --all
        self.assertIn("     CC.CC", lines)
        self.assertIn("     AA AA", lines)
        self.assertIn("     extension: v", lines)
        self.assertIn("     C.C..C.n_.", lines)
        everything = self.run_script("--all")
        self.assertIn("not significant", everything.stdout)

    def test_a_sequence_accepted_by_a_third_pass(self):
        # Sequence 1 (3 of 8, under the fraction) with two of its confirming pairs closed by a
        # third pass and its verified pairs accepted (loop.appearance.triangle_min_pairs).
        pairs = self.read_candidates()
        ones = [c for c in pairs if c["sequence"] == 1]
        for c in ones:
            c["accepted"] = c["verified"]
        ones[0]["triangle"] = ones[2]["triangle"] = True
        self.write_candidates(pairs)
        result = self.run_script()
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = result.stdout.splitlines()
        verdict = next(line for line in lines if line.startswith("  1 "))
        self.assertIn("3/8  accepted: 2 pairs closed by a third pass (under min_verified_fraction 0.50)", verdict)
        at = lines.index("     C.C..C.n_.")
        self.assertEqual(lines[at + 1], "     A A  A")
        self.assertEqual(lines[at + 2], "     T T")
        # A mistyped flag is an input error naming it.
        ones[0]["triangle"] = "yes"
        self.write_candidates(pairs)
        bad = self.run_script()
        self.assertEqual(bad.returncode, 2)
        self.assertIn("triangle", bad.stderr)

    def test_a_neighbour_guided_pair(self):
        # Sequence 0's failed pair (frame 110) verified on a second try from its neighbour's pose.
        pairs = self.read_candidates()
        retried = next(c for c in pairs if c["sequence"] == 0 and c["query_frame"] == 110)
        retried.update(verified=True, accepted=True, neighbour_guided=True, message="ok (neighbour-guided)")
        self.write_candidates(pairs)
        result = self.run_script()
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = result.stdout.splitlines()
        self.assertIn("     CCgCC", lines)
        self.assertEqual(lines[lines.index("     CCgCC") + 1], "     AAAAA")
        self.assert_mistyped_flag_is_an_input_error(pairs, pairs.index(retried), "neighbour_guided", 1)

    def test_an_unconfirmed_island(self):
        # Sequence 0's first two pairs un-accepted as an island without evidence of its own
        # (loop.appearance.island_gap_pairs): drawn I, and the missed frame's reason.
        pairs, result, at = self.unaccept_and_run((0, 1), "unconfirmed_island", 105)
        lines = result.stdout.splitlines()
        self.assertEqual(lines[at + 1], "        AA")
        self.assertEqual(lines[at + 2], "     II")
        self.assertIn("verified, in an island of its sequence without evidence of its own",
                      result.stdout.split("missed ones")[1])
        self.assert_mistyped_flag_is_an_input_error(pairs, 0, "unconfirmed_island", "yes")

    def test_a_pose_jump(self):
        # Sequence 0's fourth pair (frame 115) verified but un-accepted: its pose jumps from its
        # neighbours' (loop.appearance.pose_jump_rows). It is drawn J and is the missed frame's reason.
        pairs, result, at = self.unaccept_and_run((3,), "pose_jump", 115)
        lines = result.stdout.splitlines()
        self.assertEqual(lines[at + 1], "     AA  A")
        self.assertEqual(lines[at + 2], "        J")
        self.assertIn("verified, pose jumps from its neighbours'", result.stdout.split("missed ones")[1])
        self.assert_mistyped_flag_is_an_input_error(pairs, 3, "pose_jump", 1)

    def test_missed_revisits_by_reason(self):
        result = self.run_script("--eval", os.path.join(self.out, "eval"))
        self.assertEqual(result.returncode, 0, result.stderr)
        self.assertIn("revisit frames: 6, accepted loops at 1", result.stdout)
        rows = [line.split(None, 2) for line in result.stdout.split("missed ones")[1].splitlines()[1:]]
        table = {(view, reason): int(count) for count, view, reason in rows}
        self.assertEqual(table[("near", "unverified: too few essential-matrix inliers")], 1)  # frame 110
        self.assertEqual(table[("moderate", "verified, sequence not accepted")], 1)  # frame 300
        self.assertEqual(table[("moderate", "unverified: too few essential-matrix inliers")], 1)  # 305
        self.assertEqual(table[("far", "not significant")], 1)  # frame 600
        self.assertEqual(table[("far", "no candidate")], 1)  # frame 900

    def test_pose_errors_of_each_sequence(self):
        result = self.run_script("--eval", os.path.join(self.out, "eval"))
        self.assertEqual(result.returncode, 0, result.stderr)
        lines = {int(line.split()[0]): line for line in result.stdout.splitlines() if line[:3].strip().isdigit()}
        # Sequence 0: its 5 verified pairs (4 own, 1 extension): 0.1, 0.2, 0.25, 0.3, 2.0 -> median 0.25.
        self.assertTrue(lines[0].endswith("accepted  poses: median 0.25 m, 1 of 5 > 1 m"), lines[0])
        self.assertTrue(lines[3].endswith("look-alike  poses: median 3.20 m, 4 of 4 > 1 m"), lines[3])
        self.assertNotIn("poses:", lines[1])  # no pose errors for its pairs
        # Without --eval there are none.
        self.assertNotIn("poses:", self.run_script().stdout)
        # A malformed error names the file and the line; nothing is printed.
        self.write_candidates_csv(self.pose_errors, [130, 40, "sequence", 1, 1, 1, 30, 1, 0.8, "far", "1.0", 0])
        bad = self.run_script("--eval", os.path.join(self.out, "eval"))
        self.assertEqual(bad.returncode, 2)
        self.assertIn("candidates.csv: line 12", bad.stderr)
        self.assertEqual(bad.stdout, "")

    def test_bad_input_is_one_line_and_exit_2(self):
        with open(os.path.join(self.out, "appearance_candidates.json"), "w") as f:
            f.write('{"candidates": [')
        result = self.run_script()
        self.assertEqual(result.returncode, 2)
        self.assertEqual(len(result.stderr.strip().splitlines()), 1)
        self.assertIn("appearance_candidates.json", result.stderr)
        self.assertIn("malformed JSON", result.stderr)
        self.assertEqual(result.stdout, "")
        self.write("appearance_candidates.json", {"candidates": [candidate(9, 1, 0, "C")]})
        result = self.run_script()
        self.assertEqual(result.returncode, 2)
        self.assertIn("sequence 9", result.stderr)
        os.remove(os.path.join(self.out, "config.json"))
        self.write("appearance_candidates.json", {"candidates": []})
        result = self.run_script()
        self.assertEqual(result.returncode, 2)
        self.assertIn("config.json", result.stderr)


if __name__ == "__main__":
    unittest.main()
