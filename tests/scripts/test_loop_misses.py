"""loop_misses.py: shared corners through the ground-truth transfer (a plane seen from two poses,
an occluder hides what lies behind it), the recall split by shared corners, and one-line errors
on a malformed gt_queries.csv."""
import os
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "..", "scripts")
sys.path.insert(0, SCRIPTS)
sys.path.insert(0, HERE)
import loop_misses  # noqa: E402
import table1  # noqa: E402
from test_table1 import FakeDataset, plane_depth, pose, W, H  # noqa: E402


class SharedCornersTest(unittest.TestCase):
    def test_counts_what_the_transfer_keeps_visible(self):
        pi, pj = pose([0, 0, 0]), pose([0.2, 0, 0.3])
        corners = np.array([[x, y] for x in range(8, W - 8, 6) for y in range(8, H - 8, 6)], float)
        ds = FakeDataset([plane_depth(pi, 2, 5.0), plane_depth(pj, 2, 5.0)], [pi, pj])
        all_visible = loop_misses.shared_corners(corners, lambda u: table1.project_truth(ds, 0, 1, u))
        self.assertEqual(all_visible, len(corners))  # a small move in front of one plane
        hidden = FakeDataset([plane_depth(pi, 2, 5.0), plane_depth(pj, 2, 5.0, occluder=(0, 0, W // 2, H))], [pi, pj])
        some = loop_misses.shared_corners(corners, lambda u: table1.project_truth(hidden, 0, 1, u))
        self.assertGreater(some, 0)
        self.assertLess(some, len(corners) * 3 // 4)
        self.assertEqual(loop_misses.shared_corners(np.zeros((0, 2)), lambda u: u), 0)

    def test_summary_bins_and_rich_recall(self):
        rows = [{"shared_corners": c, "accepted": a} for c, a in
                [(0, False), (9, False), (10, True), (29, False), (30, True), (99, True), (100, True), (500, False)]]
        table, recall_rich, n_rich = loop_misses.summarise(rows, 30)
        self.assertEqual(table, [("0-9", 2, 0), ("10-29", 2, 1), ("30-99", 2, 2), ("100+", 2, 1)])
        self.assertEqual(n_rich, 4)
        self.assertAlmostEqual(recall_rich, 0.75)
        self.assertIsNone(loop_misses.summarise(rows, 1000)[1])


class BadInputTest(unittest.TestCase):
    def run_script(self, gt_csv_text):
        with tempfile.TemporaryDirectory() as tmp:
            dataset = os.path.join(tmp, "ds")
            os.makedirs(dataset)
            with open(os.path.join(dataset, "dataset.json"), "w") as f:
                f.write("{}")
            if gt_csv_text is not None:
                with open(os.path.join(tmp, "gt_queries.csv"), "w") as f:
                    f.write(gt_csv_text)
            r = subprocess.run([sys.executable, os.path.join(SCRIPTS, "loop_misses.py"), "--dataset", dataset,
                                "--eval", tmp], capture_output=True, text=True)
            return r, sorted(os.listdir(tmp))

    def test_one_line_exit_2_and_no_output(self):
        for text, expected in [(None, "cannot read"), ("frame,x\n", "line 1: expected a header starting"),
                               ("frame,best_match_frame,best_overlap,partners,detected,accepted\n5,2,0.4,1\n", "line 2"),
                               ("frame,best_match_frame,best_overlap,partners,detected,accepted\n", "no ground-truth")]:
            r, files = self.run_script(text)
            self.assertEqual(r.returncode, 2, r.stderr)
            self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
            self.assertIn("gt_queries.csv", r.stderr)
            self.assertIn(expected, r.stderr)
            self.assertNotIn("shared_corners.csv", files)


if __name__ == "__main__":
    unittest.main()
