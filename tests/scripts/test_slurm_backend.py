"""The slurm backend's pure parts, without Slurm: the array script and sbatch command line, the
parsing of sbatch/squeue/sacct output, and which tasks are submitted again. The last test drives
SlurmBackend with stand-in sbatch/squeue/sacct on PATH. The real thing: tests/scripts/slurm/."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "scripts"))
from loopbench_scripts.backends import Task  # noqa: E402
from loopbench_scripts.backends import slurm_jobs as jobs  # noqa: E402
from loopbench_scripts.backends.slurm import SlurmBackend  # noqa: E402


class ArrayScriptTest(unittest.TestCase):
    def run_task(self, script, index):
        with tempfile.NamedTemporaryFile("w", suffix=".sh", delete=False) as f:
            f.write(script)
        try:
            return subprocess.run(["sh", f.name], capture_output=True, text=True,
                                  env=dict(os.environ, SLURM_ARRAY_TASK_ID=str(index)), check=False)
        finally:
            os.remove(f.name)

    def test_each_task_execs_its_command_line_unchanged(self):
        echo = [sys.executable, "-c", "import json, sys; print(json.dumps(sys.argv[1:]))"]
        argvs = [echo + ["plain"], echo + ["a b", "it's", "x=$HOME", "`id`", "min_inliers=-1__box", ""]]
        script = jobs.array_script("test", argvs)
        for i, argv in enumerate(argvs):
            r = self.run_task(script, i)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertEqual(json.loads(r.stdout), argv[3:])

    def test_an_index_outside_the_array_fails(self):
        r = self.run_task(jobs.array_script("test", [["true"]]), 5)
        self.assertEqual(r.returncode, 3)
        self.assertIn("no task 5", r.stderr)

    def test_array_spec(self):
        self.assertEqual(jobs.array_spec(1), "0-0")
        self.assertEqual(jobs.array_spec(3), "0-2")
        self.assertEqual(jobs.array_spec(5, 2), "0-4%2")
        self.assertEqual(jobs.array_spec(2, 5), "0-1")  # a limit above the count says nothing
        with self.assertRaises(ValueError):
            jobs.array_spec(0)

    def test_sbatch_argv_passes_options_through(self):
        options = jobs.SlurmOptions(partition="gpu", time="30:00", mem="4G", cpus_per_task=2, array_limit=3,
                                    sbatch_args=["--account=lab", "--qos=low"])
        argv = jobs.sbatch_argv(options, "/s/runs.sh", 10, "/s/logs/runs_%A_%a.log", "lb-x-runs", after=["7", "9"],
                                workdir="/s")
        self.assertEqual(argv, ["sbatch", "--parsable", "--job-name=lb-x-runs", "--array=0-9%3",
                                "--output=/s/logs/runs_%A_%a.log", "--open-mode=append", "--chdir=/s",
                                "--partition=gpu", "--time=30:00", "--mem=4G", "--cpus-per-task=2",
                                "--dependency=afterok:7:9", "--kill-on-invalid-dep=yes",
                                "--account=lab", "--qos=low", "/s/runs.sh"])

    def test_sbatch_argv_minimal(self):
        argv = jobs.sbatch_argv(jobs.SlurmOptions(), "r.sh", 2, "l_%A_%a", "n")
        self.assertEqual(argv, ["sbatch", "--parsable", "--job-name=n", "--array=0-1", "--output=l_%A_%a",
                                "--open-mode=append", "r.sh"])
        with self.assertRaises(ValueError):
            jobs.SlurmOptions(array_limit=0).check()


class ParseTest(unittest.TestCase):
    def test_sbatch(self):
        self.assertEqual(jobs.parse_sbatch("123\n"), "123")
        self.assertEqual(jobs.parse_sbatch("123;cluster\n"), "123")
        for bad in ("", "sbatch: error: Batch job submission failed\n", "12a"):
            with self.assertRaises(ValueError):
                jobs.parse_sbatch(bad)

    def test_job_ids(self):
        self.assertEqual(jobs.expand_job_id("12_3"), [("12", 3)])
        self.assertEqual(jobs.expand_job_id("12_[0-2,7%2]"), [("12", 0), ("12", 1), ("12", 2), ("12", 7)])
        self.assertEqual(jobs.expand_job_id("12_[4]"), [("12", 4)])
        self.assertEqual(jobs.expand_job_id("13"), [("13", None)])
        self.assertEqual(jobs.expand_job_id("13.batch"), [("13", None)])
        self.assertEqual(jobs.expand_job_id("JOBID"), [])

    def test_squeue(self):
        out = ("12_[3-5%2]|PENDING|JobArrayTaskLimit\n12_0|RUNNING|None\n12_1|COMPLETED|None\n"
               "12_2|FAILED|NonZeroExitCode\n13|PENDING|Dependency\ngarbage\n")
        states = jobs.parse_squeue(out)
        self.assertEqual(states, {("12", 3): "PENDING", ("12", 4): "PENDING", ("12", 5): "PENDING",
                                  ("12", 0): "RUNNING", ("12", 1): "COMPLETED", ("12", 2): "FAILED",
                                  ("13", None): "PENDING"})

    def test_sacct(self):
        out = "12_0|COMPLETED|0:0\n12_1|FAILED|1:0\n12_2|CANCELLED by 0|0:15\n12_[3-4]|PENDING|0:0\n12_5|TIMEOUT|0:0\n"
        acct = jobs.parse_sacct(out)
        self.assertEqual(acct[("12", 0)], ("COMPLETED", 0))
        self.assertEqual(acct[("12", 1)], ("FAILED", 1))
        self.assertEqual(acct[("12", 2)], ("CANCELLED", None))  # killed by signal 15: no exit code
        self.assertEqual(acct[("12", 4)], ("PENDING", 0))
        self.assertEqual(jobs.exit_code(*acct[("12", 1)]), 1)
        self.assertIsNone(jobs.exit_code(*acct[("12", 5)]))  # Slurm ended it: not the task's own code

    def test_exit_code_without_accounting(self):
        self.assertEqual(jobs.exit_code("COMPLETED"), 0)
        self.assertEqual(jobs.exit_code("FAILED"), 1)
        for state in ("CANCELLED", "TIMEOUT", "OUT_OF_MEMORY", "NODE_FAIL", "UNKNOWN"):
            self.assertIsNone(jobs.exit_code(state))
        self.assertEqual(jobs.exit_code("FAILED", 2), 2)


class ResubmitTest(unittest.TestCase):
    def test_only_tasks_not_active_in_slurm_are_submitted(self):
        tasks = [Task(n, ["x", n], "l") for n in ("queued", "running", "done", "failed", "forgotten", "new")]
        records = {n: {"job": "12", "index": i} for i, n in enumerate(["queued", "running", "done", "failed", "forgotten"])}
        states = {("12", 0): "PENDING", ("12", 1): "RUNNING", ("12", 2): "COMPLETED", ("12", 3): "FAILED"}
        adopt, submit = jobs.split_submitted(tasks, records, states)
        self.assertEqual([t.name for t in adopt], ["queued", "running"])
        self.assertEqual([t.name for t in submit], ["done", "failed", "forgotten", "new"])

    def test_counts(self):
        keys = [("1", i) for i in range(6)]
        states = {("1", 0): "PENDING", ("1", 1): "RUNNING", ("1", 2): "COMPLETING", ("1", 3): "COMPLETED"}
        ended = {("1", 3): True, ("1", 4): False}
        self.assertEqual(jobs.count_states(keys, states, ended), {"pending": 2, "running": 2, "done": 1, "failed": 1})


class StateCountsTest(unittest.TestCase):
    def test_line_on_a_terminal_and_nothing_otherwise(self):
        import io
        from loopbench_scripts.progress import StateCounts
        counts = {"pending": 3, "running": 2, "done": 1, "failed": 0}
        shown, quiet = io.StringIO(), io.StringIO()
        StateCounts("slurm", enabled=True, stream=shown).show(counts)
        StateCounts("slurm", enabled=False, stream=quiet).show(counts)
        self.assertIn("slurm: pending 3  running 2  done 1  failed 0", shown.getvalue())
        self.assertEqual(quiet.getvalue(), "")


FAKE_TOOL = r'''#!%(python)s
# A stand-in for sbatch / squeue / sacct: logs its argv; squeue prints the first section of
# FAKE_DIR/squeue.txt (sections end with "====") and drops it, keeping the last one.
import json, os, sys
d = os.environ["FAKE_DIR"]
tool = os.path.basename(sys.argv[0])
with open(os.path.join(d, "calls.jsonl"), "a") as f:
    f.write(json.dumps([tool] + sys.argv[1:]) + "\n")
if tool == "sbatch":
    n = int(open(os.path.join(d, "next_job")).read())
    open(os.path.join(d, "next_job"), "w").write(str(n + 1))
    print(n)
elif tool == "squeue":
    sections = open(os.path.join(d, "squeue.txt")).read().split("====\n")
    sys.stdout.write(sections[0])
    if len(sections) > 1:
        open(os.path.join(d, "squeue.txt"), "w").write("====\n".join(sections[1:]))
else:
    sys.stderr.write("Slurm accounting storage is disabled\n")
    sys.exit(1)
'''


class FakeSlurmTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="loopbench_fake_slurm_")
        bin_dir = os.path.join(self.tmp, "bin")
        os.mkdir(bin_dir)
        for tool in ("sbatch", "squeue", "sacct"):
            path = os.path.join(bin_dir, tool)
            with open(path, "w") as f:
                f.write(FAKE_TOOL % {"python": sys.executable})
            os.chmod(path, 0o755)
        with open(os.path.join(self.tmp, "next_job"), "w") as f:
            f.write("40")
        self.set_squeue("")
        self.saved = dict(os.environ)
        os.environ.update(PATH=bin_dir + os.pathsep + os.environ["PATH"], FAKE_DIR=self.tmp, CI="1")

    def tearDown(self):
        os.environ.clear()
        os.environ.update(self.saved)
        shutil.rmtree(self.tmp)

    def set_squeue(self, text):
        with open(os.path.join(self.tmp, "squeue.txt"), "w") as f:
            f.write(text)

    def calls(self, tool):
        with open(os.path.join(self.tmp, "calls.jsonl")) as f:
            return [c[1:] for c in map(json.loads, f) if c[0] == tool]

    def backend(self, wait):
        import io
        return SlurmBackend(jobs.SlurmOptions(array_limit=2), os.path.join(self.tmp, "state"), wait=wait,
                            poll_s=(0.01, 0.01), stream=io.StringIO())

    def test_submit_then_collect_without_resubmitting(self):
        renders = [Task("ds", ["render", "ds"], "ds.log")]
        runs = [Task("r%d" % i, ["exec", "r%d" % i], "l") for i in range(3)]
        _, _, active = self.backend(wait=False).run_sweep(renders, runs, None, None)
        self.assertEqual(sorted(active), ["ds", "r0", "r1", "r2"])
        sbatch = self.calls("sbatch")
        self.assertEqual(len(sbatch), 2)
        self.assertIn("--array=0-0", sbatch[0])
        self.assertIn("--array=0-2%2", sbatch[1])
        self.assertIn("--dependency=afterok:40", sbatch[1])  # the runs wait for the render job
        self.assertEqual(runs[2].job_id, "41_2")
        self.assertTrue(runs[2].log.endswith("runs_41_2.log"))

        # A second call: r0 is still running, r1 done, r2 failed, the render done. Only r2 and a
        # new run r3 go to sbatch (job 42); r0 is waited on. squeue answers call by call.
        self.set_squeue("40_0|COMPLETED|None\n41_0|RUNNING|None\n41_1|COMPLETED|None\n41_2|FAILED|NonZeroExitCode\n"
                        "====\n41_0|RUNNING|None\n42_0|RUNNING|None\n42_1|PENDING|None\n"
                        "====\n41_0|COMPLETED|None\n42_0|COMPLETED|None\n42_1|FAILED|NonZeroExitCode\n")
        runs2 = [Task("r0", ["exec", "r0"], "l"), Task("r2", ["exec", "r2"], "l"), Task("r3", ["exec", "r3"], "l")]
        ended = []
        _, codes, active = self.backend(wait=True).run_sweep(
            [], runs2, None, lambda task, code: ended.append((task.name, task.job_id, code)))
        sbatch = self.calls("sbatch")
        self.assertEqual(len(sbatch), 3)
        self.assertIn("--array=0-1", sbatch[2])
        self.assertFalse(any(a.startswith("--dependency") for a in sbatch[2]))
        script = sbatch[2][-1]
        with open(script) as f:
            text = f.read()
        self.assertIn("0) exec exec r2 ;;", text)
        self.assertIn("1) exec exec r3 ;;", text)
        self.assertEqual(active, [])
        self.assertEqual(codes, {"r0": 0, "r2": 0, "r3": 1})
        self.assertEqual(sorted(ended), [("r0", "41_0", 0), ("r2", "42_0", 0), ("r3", "42_1", 1)])


if __name__ == "__main__":
    unittest.main()
