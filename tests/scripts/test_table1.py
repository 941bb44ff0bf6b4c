"""table1.py's ground-truth correspondence (the Python twin of eval's CorrespondenceOracle) on
analytic scenes: exact transfers of a plane, occluded points stay hidden, and points on a wall
seen so obliquely that one pixel spans more depth than the tolerance stay visible."""
import os
import sys
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
import table1  # noqa: E402

W, H, F = 64, 48, 32.0
K = np.array([[F, 0, (W - 1) / 2], [0, F, (H - 1) / 2], [0, 0, 1]])


def rays():
    ys, xs = np.mgrid[0:H, 0:W]
    return np.stack([(xs - K[0, 2]) / F, (ys - K[1, 2]) / F, np.ones_like(xs, float)], axis=-1)


def pose(t):
    m = np.eye(4)
    m[:3, 3] = t
    return m


def plane_depth(world_from_cam, plane_axis, plane_value, occluder=None):
    """z-depth of the world plane x[plane_axis] = plane_value seen from a camera that only translates."""
    r = rays()
    origin = world_from_cam[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = (plane_value - origin[plane_axis]) / r[..., plane_axis]
    depth[~(depth > 0)] = np.inf
    if occluder is not None:
        x, y, w, h = occluder
        depth[y:y + h, x:x + w] = 2.0
    return depth.astype(np.float32)


class FakeDataset:
    def __init__(self, depths, poses):
        self.k, self._depths, self.world_from_cam = K, depths, poses

    def depth(self, i):
        return self._depths[i].astype(np.float64)


def analytic(world_from_cam_i, world_from_cam_j, u, depth_i):
    z = depth_i[u[:, 1].astype(int), u[:, 0].astype(int)].astype(float)
    p = np.c_[(u[:, 0] - K[0, 2]) / F * z, (u[:, 1] - K[1, 2]) / F * z, z]
    q = p + world_from_cam_i[:3, 3] - world_from_cam_j[:3, 3]
    return np.c_[K[0, 0] * q[:, 0] / q[:, 2] + K[0, 2], K[1, 1] * q[:, 1] / q[:, 2] + K[1, 2]]


class Table1OracleTest(unittest.TestCase):
    def grid(self, x0, x1):
        ys, xs = np.mgrid[2:H - 2:2, x0:x1]
        return np.c_[xs.ravel(), ys.ravel()].astype(float)

    def test_plane_transfers_exactly_and_occluders_hide(self):
        pi, pj = pose([0, 0, 0]), pose([0.3, -0.1, 0.4])
        ds = FakeDataset([plane_depth(pi, 2, 5.0), plane_depth(pj, 2, 5.0)], [pi, pj])
        u = self.grid(4, W - 4)
        truth = table1.project_truth(ds, 0, 1, u)
        expected = analytic(pi, pj, u, ds.depth(0))
        inside = (expected[:, 0] >= 0) & (expected[:, 0] <= W - 1) & (expected[:, 1] >= 0) & (expected[:, 1] <= H - 1)
        self.assertGreater(inside.sum(), 200)
        np.testing.assert_allclose(truth[inside], expected[inside], atol=1e-6)
        # An occluder at 2 m in front of the plane in frame j hides what lies fully behind it.
        occluded = FakeDataset([plane_depth(pi, 2, 5.0), plane_depth(pj, 2, 5.0, occluder=(20, 10, 16, 16))], [pi, pj])
        truth = table1.project_truth(occluded, 0, 1, u)
        behind = inside & (expected[:, 0] > 21) & (expected[:, 0] < 34) & (expected[:, 1] > 11) & (expected[:, 1] < 24)
        self.assertGreater(behind.sum(), 10)
        self.assertTrue(np.isnan(truth[behind]).all())

    def test_oblique_wall_stays_visible(self):
        # The wall x = 1 seen nearly edge-on: next to the image centre a pixel spans metres of depth.
        pi, pj = pose([0, 0, 0]), pose([0, 0.1, 0.7])
        ds = FakeDataset([plane_depth(pi, 0, 1.0), plane_depth(pj, 0, 1.0)], [pi, pj])
        u = self.grid(36, 60)
        expected = analytic(pi, pj, u, ds.depth(0))
        inside = (expected[:, 0] >= 0) & (expected[:, 0] <= W - 2) & (expected[:, 1] >= 0) & (expected[:, 1] <= H - 1)
        self.assertGreater(inside.sum(), 100)
        depth_j = ds.depth(1)
        ex, ey = expected[inside, 0].astype(int), expected[inside, 1].astype(int)
        step = np.abs(depth_j[ey, ex + 1] - depth_j[ey, ex])
        z = depth_j[ey, ex]
        self.assertGreater((step > table1.depth_tolerance(z)).sum(), 20)  # the case does occur
        truth = table1.project_truth(ds, 0, 1, u)
        np.testing.assert_allclose(truth[inside], expected[inside], atol=1e-6)

class DiagnoseTest(unittest.TestCase):
    """The stages of diagnose() on a plane seen from two poses, where every transfer is exact."""

    def test_counts_visible_repeatable_corners_and_right_candidates(self):
        pi, pj = pose([0, 0, 0]), pose([0.3, -0.1, 0.4])
        ds = FakeDataset([plane_depth(pi, 2, 5.0), plane_depth(pj, 2, 5.0)], [pi, pj])
        corners_a = np.array([[10, 10], [20, 12], [30, 20], [40, 30], [50, 36], [62.5, 24]], float)
        truth = analytic(pi, pj, corners_a, ds.depth(0))
        inside = (truth[:, 0] >= 0) & (truth[:, 0] <= W - 1) & (truth[:, 1] >= 0) & (truth[:, 1] <= H - 1)
        self.assertEqual(inside.sum(), 5)  # the last corner's image leaves frame j
        # Corners of j: at the true images of the first three (one 1.5 px off, within 2 px), one
        # 3 px off the fourth's, and two elsewhere.
        corners_b = np.vstack([truth[0], truth[1] + [1.5, 0], truth[2], truth[3] + [0, 3], [5, 40], [60, 5]])
        initial = np.array([np.r_[corners_a[0], truth[0]], np.r_[corners_a[1], truth[1] + [1.5, 0]],
                            np.r_[corners_a[2], [5, 40]], np.r_[corners_a[3], truth[3] + [0, 3]]])
        d = table1.diagnose(ds, 0, 1, corners_a, corners_b, initial)
        self.assertEqual(d, {"corners_a": 6, "corners_b": 6, "visible": 5, "repeatable": 3, "initial": 4,
                             "initial_right": 2})
        # A tolerance of 3 px takes the fourth corner and its candidate too.
        d3 = table1.diagnose(ds, 0, 1, corners_a, corners_b, initial, eps_px=3.0)
        self.assertEqual((d3["repeatable"], d3["initial_right"]), (4, 3))

    def test_empty_inputs_count_zero(self):
        pi, pj = pose([0, 0, 0]), pose([0.3, -0.1, 0.4])
        ds = FakeDataset([plane_depth(pi, 2, 5.0), plane_depth(pj, 2, 5.0)], [pi, pj])
        d = table1.diagnose(ds, 0, 1, np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 4)))
        self.assertEqual(d, {"corners_a": 0, "corners_b": 0, "visible": 0, "repeatable": 0, "initial": 0,
                             "initial_right": 0})

    def test_reads_the_corners_file(self):
        import tempfile
        with tempfile.TemporaryDirectory() as folder:
            path = os.path.join(folder, "corners.csv")
            with open(path, "w") as f:
                f.write("image,x,y\na,1.000,2.500\nb,3.000,4.000\na,5.250,6.000\n")
            a, b = table1.read_corners_csv(path)
        np.testing.assert_array_equal(a, [[1, 2.5], [5.25, 6]])
        np.testing.assert_array_equal(b, [[3, 4]])


class SeedSpreadTest(unittest.TestCase):
    def test_totals_per_seed_and_range(self):
        sift = [5, 0, 10]
        per_seed = {1: [(6, 6), (0, 0), (12, 13)], 0: [(4, 4), (3, 3), (20, 20)]}
        rows, spread = table1.seed_spread(per_seed, sift)
        self.assertEqual([r["seed"] for r in rows], [0, 1])
        self.assertEqual(rows[0]["correct_2px"], 27)
        self.assertEqual(rows[0]["pairs_beating_sift"], 2)  # 4 < 5, 3 > 0, 20 > 10
        self.assertEqual(rows[1]["pairs_beating_sift"], 2)  # 6 > 5, 0 = 0 is not more, 12 > 10
        self.assertAlmostEqual(rows[1]["accuracy_2px"], 18 / 19)
        self.assertEqual(spread["correct_2px"], [18, 27])
        self.assertEqual(spread["pairs_beating_sift"], [2, 2])
        self.assertAlmostEqual(spread["accuracy_2px"][0], 18 / 19)

    def test_a_seed_with_other_pairs_is_an_error(self):
        with self.assertRaises(ValueError):
            table1.seed_spread({0: [(1, 1)]}, [1, 2])


if __name__ == "__main__":
    unittest.main()
