"""experiment.py's reuse rules: an existing dataset must have been rendered with the experiment's
render overrides (a stale one is an error, never silently used), and a run is reused only when
its command line had exactly the experiment's slam overrides and vocabulary and it is newer
than the slam executable."""
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
from experiment import REPO, load_experiment, made_by_older_build, render_mismatches, run_is_current  # noqa: E402

DATASET_JSON = {"generator": {"options": {"rig": {"width": 320, "height": 240, "hfov_deg": 66.0},
                                          "render": {"samples_per_pixel": 1, "shadows": True}}}}


class ReuseTest(unittest.TestCase):
    def test_a_dataset_rendered_with_every_override_is_reused(self):
        self.assertEqual(render_mismatches(DATASET_JSON, ["rig.width=320", "rig.hfov_deg=66", "render.shadows=true"]),
                         [])

    def test_a_dataset_rendered_otherwise_is_named_with_the_option(self):
        mismatches = render_mismatches(DATASET_JSON, ["rig.width=320", "render.samples_per_pixel=4"])
        self.assertEqual(mismatches, ["render.samples_per_pixel: rendered with 1, the experiment asks 4"])
        self.assertEqual(render_mismatches(DATASET_JSON, ["render.shadows=false"]),
                         ["render.shadows: rendered with true, the experiment asks false"])
        self.assertEqual(render_mismatches({}, ["rig.width=320"]),
                         ["rig.width: rendered with no such option, the experiment asks 320"])

    def test_a_run_is_current_only_with_the_same_overrides_and_vocabulary(self):
        run_json = {"status": "ok", "command_line": "loopbench-slam run /d --out /r --set a.b=1 --set c=2 --vocab /v.vocab"}
        self.assertTrue(run_is_current(run_json, ["a.b=1", "c=2"], "/v.vocab"))
        self.assertFalse(run_is_current(run_json, ["a.b=1", "c=3"], "/v.vocab"))
        self.assertFalse(run_is_current(run_json, ["a.b=1"], "/v.vocab"))
        self.assertFalse(run_is_current(run_json, ["a.b=1", "c=2"], None))
        self.assertTrue(run_is_current({"status": "ok", "command_line": "loopbench-slam run /d --out /r"}, [], None))

    def test_an_interrupted_or_failed_run_is_never_current(self):
        line = "loopbench-slam run DS --out R --set a.b=1"
        self.assertTrue(run_is_current({"status": "ok", "command_line": line}, ["a.b=1"], None))
        for status in ("running", "failed", None):
            self.assertFalse(run_is_current({"status": status, "command_line": line}, ["a.b=1"], None), status)

    def test_a_run_made_before_the_slam_binary_was_built_is_stale(self):
        with tempfile.TemporaryDirectory() as folder:
            run_json = os.path.join(folder, "run.json")
            binary = os.path.join(folder, "loopbench-slam")
            for path in (run_json, binary):
                with open(path, "w") as f:
                    f.write("{}")
            os.utime(run_json, (1000, 1000))
            os.utime(binary, (2000, 2000))
            self.assertTrue(made_by_older_build(run_json, binary))
            os.utime(run_json, (3000, 3000))
            self.assertFalse(made_by_older_build(run_json, binary))


class ShippedExperimentsTest(unittest.TestCase):
    def test_every_shipped_experiment_loads_and_names_existing_files(self):
        folder = os.path.join(REPO, "scenes", "experiments")
        names = sorted(n for n in os.listdir(folder) if n.endswith(".json"))
        self.assertIn("office_5laps.json", names)
        self.assertIn("twin_corridors.json", names)
        for name in names:
            with self.subTest(experiment=name):
                spec = load_experiment(os.path.join(folder, name))  # exits 2 on an unknown key
                self.assertEqual(spec["name"] + ".json", name)
                for key in ("scene", "trajectory"):
                    self.assertTrue(os.path.isfile(os.path.join(REPO, spec[key])), f"{name}: {key} {spec[key]}")
                for assignment in spec.get("render_set", []) + spec.get("slam_set", []):
                    self.assertRegex(assignment, r"^[a-z_]+(\.[a-z0-9_]+)+=.+$")


if __name__ == "__main__":
    unittest.main()
