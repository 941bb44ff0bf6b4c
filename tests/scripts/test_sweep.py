"""The sweep runner end to end with a fake tool: run folders, failures recorded, resumption,
results table, plots and report; bad sweep files exit 2 with one line."""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
SWEEP = os.path.join(ROOT, "scripts", "sweep.py")
FAKE = os.path.join(HERE, "fake_tool.py")


def fake_sweep(calls, a_values=(1, 2, 99)):
    return {
        "name": "fake",
        "description": "the runner's test sweep",
        "datasets": [{"scene": "box", "seeds": [0, 1], "frames": 3, "set": {"rig.width": 64}}],
        "render": ["{python}", FAKE, "render", "--out", "{dataset}", "--seed", "{seed}", "{frames_args}",
                   "{dataset_sets}", "--calls", calls],
        "config": {"model": {"a": 0, "b": 0, "keep": "me"}},
        "grid": {"model.a": list(a_values), "model.b": [3, 5]},
        "steps": [{"name": "run", "command": ["{python}", FAKE, "run", "{dataset}", "--out", "{run}/eval",
                                              "--config", "{config}", "{sets}", "--calls", calls]}],
        "metrics": {"score": {"file": "{run}/eval/metrics.json", "key": "score.value", "better": "higher"},
                    "cost_s": {"file": "{run}/eval/metrics.json", "key": "cost_s", "better": "lower"},
                    "absent": {"file": "{run}/eval/metrics.json", "key": "no.such.key"}},
        "pr_curve": {"file": "{run}/eval/metrics.json", "key": "pr"},
        "tradeoff": ["score", "cost_s"],
    }


class SweepRunnerTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="loopbench_sweep_test_")
        self.calls = os.path.join(self.tmp, "calls.txt")
        self.out = os.path.join(self.tmp, "out")
        self.sweep_file = os.path.join(self.tmp, "fake.json")
        self.write_sweep(fake_sweep(self.calls))

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def write_sweep(self, sweep):
        with open(self.sweep_file, "w") as f:
            json.dump(sweep, f)

    def run_sweep(self, *extra, plots=False):
        env = dict(os.environ, CI="1")
        extra = list(extra) + ([] if plots else ["--no-plots"])
        return subprocess.run([sys.executable, SWEEP, self.sweep_file, "--out", self.out, "--root", self.tmp] + list(extra),
                              capture_output=True, text=True, env=env, check=False)

    def read_calls(self):
        with open(self.calls) as f:
            return [line.split() for line in f]

    def read_table(self):
        with open(os.path.join(self.out, "results.csv")) as f:
            return list(csv.DictReader(f))

    def test_full_sweep_records_runs_failures_and_results(self):
        r = self.run_sweep("-j", "2", plots=True)
        self.assertEqual(r.returncode, 1, r.stderr)  # the a = 99 runs failed on purpose
        calls = self.read_calls()
        self.assertEqual(sum(c[0] == "render" for c in calls), 2)  # one per dataset, shared by 6 settings
        self.assertEqual(sum(c[0] == "run" for c in calls), 12)

        rows = self.read_table()
        self.assertEqual(len(rows), 12)
        self.assertEqual(list(rows[0])[:9], ["run", "dataset", "seed", "model.a", "model.b", "status", "total_s",
                                             "score", "cost_s"])
        for row in rows:
            a, b, seed = int(row["model.a"]), int(row["model.b"]), int(row["seed"])
            if a == 99:
                self.assertEqual(row["status"], "failed")
                self.assertEqual(row["score"], "")
                self.assertIn("step run exited with code 3", row["message"])
            else:
                self.assertEqual(row["status"], "ok")
                self.assertEqual(float(row["score"]), 10 * a + b + seed)
                self.assertEqual(float(row["cost_s"]), a * b)
                self.assertEqual(row["absent"], "")  # a missing key is empty, never 0
        self.assertEqual(rows[0]["run"].split("__")[0], "a=1_b=3")

        ok_run = os.path.join(self.out, "runs", rows[0]["run"])
        with open(os.path.join(ok_run, "config.json")) as f:
            self.assertEqual(json.load(f), {"model": {"a": 1, "b": 3, "keep": "me"}})
        with open(os.path.join(ok_run, "status.json")) as f:
            status = json.load(f)
        self.assertEqual(status["status"], "ok")
        self.assertIn("run", status["timings_s"])
        self.assertIn("--set", status["commands"][0])
        self.assertIn("model.a=1", status["commands"][0])
        self.assertEqual(status["metrics"]["score"], 13)
        self.assertTrue(any("no.such.key" in p for p in status["metric_problems"]))
        self.assertEqual(status["pr_curve"], {"precision": [1.0, 0.51], "recall": [0.0, 0.8]})
        with open(os.path.join(ok_run, "command.sh")) as f:
            self.assertIn("model.b=3", f.read())

        failed = [row for row in rows if row["status"] == "failed"][0]
        with open(os.path.join(self.out, "runs", failed["run"], "status.json")) as f:
            status = json.load(f)
        self.assertEqual((status["failed_step"], status["exit_code"]), ("run", 3))
        self.assertIn("refused on purpose", "\n".join(status["log_tail"]))
        self.assertIn("sweep: run %s failed" % failed["run"], r.stderr)

        with open(os.path.join(self.out, "results.json")) as f:
            table = json.load(f)
        self.assertEqual(len(table["rows"]), 12)
        self.assertEqual(table["metrics"]["cost_s"]["better"], "lower")

        plots = os.listdir(os.path.join(self.out, "plots"))
        for name in ("score_vs_model.a.png", "score_vs_model.b.png", "cost_s_vs_model.a.png",
                     "tradeoff_score_cost_s.png"):
            self.assertIn(name, plots)
        self.assertEqual(sum(p.startswith("pr_") for p in plots), 2)
        with open(os.path.join(self.out, "plots", "score_vs_model.a.png"), "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")

        with open(os.path.join(self.out, "report.md")) as f:
            report = f.read()
        # score is best (higher) at a = 2, b = 5: mean of 25 and 26; cost best (lower) at a = 1, b = 3.
        self.assertIn("| score | higher | 25.5 | model.a=2, model.b=5 |", report)
        self.assertIn("| cost_s | lower | 3 | model.a=1, model.b=3 |", report)
        self.assertIn("| absent | higher | – | no run gave this metric |", report)
        self.assertIn("12 runs (6 settings x 2 datasets): 8 ok, 4 failed", report)

    def test_rerun_skips_finished_runs_and_retries_failed_ones(self):
        self.run_sweep()
        first = len(self.read_calls())
        r = self.run_sweep()
        self.assertEqual(r.returncode, 1)
        again = self.read_calls()[first:]
        self.assertEqual(len(again), 4)  # only the four failed runs, no render
        self.assertTrue(all(c[0] == "run" and "a=99" in c[1] for c in again))
        self.assertIn("8 ok (8 already finished), 4 failed", r.stdout)

        # A lost status (an interrupted run) reruns just that run.
        rows = self.read_table()
        os.remove(os.path.join(self.out, "runs", rows[0]["run"], "status.json"))
        self.write_sweep(fake_sweep(self.calls, a_values=(1, 2)))
        before = len(self.read_calls())
        r = self.run_sweep()
        self.assertEqual(r.returncode, 0, r.stderr)
        again = self.read_calls()[before:]
        self.assertEqual([c[1] for c in again], [os.path.join(self.out, "runs", rows[0]["run"], "eval")])
        self.assertEqual(len(self.read_table()), 8)

    def test_changed_plan_reruns_and_force_reruns_all(self):
        self.write_sweep(fake_sweep(self.calls, a_values=(1,)))
        self.run_sweep()
        sweep = fake_sweep(self.calls, a_values=(1,))
        sweep["config"]["model"]["keep"] = "changed"  # the effective config changed: not finished
        self.write_sweep(sweep)
        before = len(self.read_calls())
        self.run_sweep()
        self.assertEqual(len(self.read_calls()) - before, 4)
        before = len(self.read_calls())
        self.run_sweep("--force")
        self.assertEqual(len(self.read_calls()) - before, 4)

    def test_render_failure_fails_its_runs_and_the_sweep_goes_on(self):
        sweep = fake_sweep(self.calls, a_values=(1,))
        sweep["render"] = ["{python}", "-c", "import sys; sys.exit(4)"]
        self.write_sweep(sweep)
        r = self.run_sweep()
        self.assertEqual(r.returncode, 1)
        self.assertIn("failed to render (code 4)", r.stderr)
        rows = self.read_table()
        self.assertEqual([row["status"] for row in rows], ["failed"] * 4)
        self.assertIn("is not complete", rows[0]["message"])

    def test_missing_executable_is_a_failed_run(self):
        sweep = fake_sweep(self.calls, a_values=(1,))
        sweep["steps"] = [{"name": "slam", "command": ["/nonexistent/loopbench-slam", "run", "{dataset}"]}]
        self.write_sweep(sweep)
        r = self.run_sweep()
        self.assertEqual(r.returncode, 1)
        self.assertIn("step slam cannot start", self.read_table()[0]["message"])

    def test_report_only_runs_nothing(self):
        r = self.run_sweep("--report-only")
        self.assertEqual(r.returncode, 1)
        self.assertFalse(os.path.exists(self.calls))
        self.assertEqual({row["status"] for row in self.read_table()}, {"missing"})


class SweepFileErrorTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="loopbench_sweep_bad_")
        self.file = os.path.join(self.tmp, "bad.json")

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def expect_error(self, text, *fragments):
        with open(self.file, "w") as f:
            f.write(text)
        r = subprocess.run([sys.executable, SWEEP, self.file, "--out", os.path.join(self.tmp, "out")],
                           capture_output=True, text=True, check=False)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        self.assertIn(self.file, r.stderr)
        for fragment in fragments:
            self.assertIn(fragment, r.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "out", "runs")))

    def sweep(self, **changes):
        s = fake_sweep("/dev/null")
        s.update(changes)
        return json.dumps(s)

    def test_malformed_json(self):
        self.expect_error('{"name": "x",\n "grid": {,}}', "line 2 column", "malformed JSON")

    def test_unknown_top_level_key(self):
        self.expect_error(self.sweep(gird={"a": [1]}), "gird: unknown key")

    def test_unknown_metric_key(self):
        self.expect_error(self.sweep(metrics={"m": {"file": "x", "key": "a", "bettter": "lower"}}),
                          "metrics.m.bettter: unknown key")

    def test_empty_grid(self):
        self.expect_error(self.sweep(grid={}), "grid: empty grid")

    def test_empty_value_list(self):
        self.expect_error(self.sweep(grid={"loop.corner.theta_deg": []}), "grid.loop.corner.theta_deg: empty list")

    def test_bad_direction(self):
        self.expect_error(self.sweep(metrics={"m": {"file": "x", "key": "a", "better": "up"}}),
                          "metrics.m.better", "higher")

    def test_unknown_placeholder(self):
        self.expect_error(self.sweep(steps=[{"name": "s", "command": ["tool", "{datset}"]}]),
                          "steps[0].command[1]", "unknown placeholder {datset}")

    def test_wrong_type(self):
        self.expect_error(self.sweep(datasets=[{"scene": "box", "frames": "ten"}]), "datasets[0].frames", "integer")


class ShippedSweepsTest(unittest.TestCase):
    def test_every_shipped_sweep_file_loads(self):
        sys.path.insert(0, os.path.join(ROOT, "scripts"))
        from loopbench_scripts.sweep_file import load_sweep
        folder = os.path.join(ROOT, "scripts", "sweeps")
        names = sorted(n for n in os.listdir(folder) if n.endswith(".json"))
        self.assertIn("voting_vs_drift.json", names)
        for name in names:
            with self.subTest(sweep=name):
                sweep = load_sweep(os.path.join(folder, name))  # InputError naming the key when malformed
                self.assertEqual(sweep.name + ".json", name)
                self.assertTrue(sweep.metrics)


if __name__ == "__main__":
    unittest.main()
