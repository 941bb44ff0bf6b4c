#!/usr/bin/python3
"""The slurm backend against a real single-node Slurm on loopback (slurm_cluster.py).

  test_slurm_sweep.py BUILD_DIR [--keep]

Runs a small real sweep (test_box, 20 frames at 320x240, three keyframe thresholds of which one,
-1, is rejected by loopbench-slam) through the local backend and through the slurm backend, and
checks: the results tables are equal (status and every metric to the last digit); the bad cell
failed with its Slurm job id and log recorded while the others completed; the render ran as its
own job that the run array waited on; re-running resubmits only the failed and missing runs;
--no-wait returns with the runs submitted, and a later call collects them without resubmitting;
a failed render cancels the runs waiting on it instead of leaving them pending forever; the
daemons listen on 127.0.0.1 only, and none is left running at the end.
Exit 0 pass, 1 fail, 77 skip (Slurm cannot be installed or run here).
"""
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", "..", ".."))
SWEEP = os.path.join(ROOT, "scripts", "sweep.py")
sys.path.insert(0, HERE)
from slurm_cluster import Skip, SlurmCluster, stray_slurm_processes  # noqa: E402

EXIT_SKIP = 77
BAD = -1  # odometry.keyframe.min_inliers must be >= 0: loopbench-slam exits 2 naming the key


def sweep_file(folder, name="slurm_test", width=320):
    smoke = os.path.join(ROOT, "scripts", "sweeps", "test_box_smoke.json")
    with open(smoke) as f:
        sweep = json.load(f)
    sweep["name"] = name
    sweep["datasets"][0]["frames"] = 20
    sweep["datasets"][0]["set"]["rig.width"] = width
    sweep["grid"] = {"odometry.keyframe.min_inliers": [60, 120, BAD]}
    path = os.path.join(folder, name + ".json")
    with open(path, "w") as f:
        json.dump(sweep, f, indent=1)
    return path


class Test:
    def __init__(self, build, work, env):
        self.build = build
        self.work = work
        self.env = env
        self.sweep = sweep_file(work)
        self.failures = []
        self.timings_s = {}

    def check(self, ok, what):
        print("%s %s" % ("ok  " if ok else "FAIL", what), flush=True)
        if not ok:
            self.failures.append(what)
        return ok

    def run_sweep(self, out, *extra, timing=None, sweep=None):
        argv = [sys.executable, SWEEP, sweep or self.sweep, "--out", os.path.join(self.work, out), "--build", self.build,
                "--no-plots"] + list(extra)
        start = time.monotonic()
        r = subprocess.run(argv, capture_output=True, text=True, env=self.env, check=False)
        if timing:
            self.timings_s[timing] = round(time.monotonic() - start, 2)
        print("$ sweep.py ... --out %s %s -> %d\n%s%s" % (out, " ".join(extra), r.returncode, r.stdout, r.stderr), flush=True)
        return r

    def table(self, out):
        with open(os.path.join(self.work, out, "results.csv")) as f:
            return list(csv.DictReader(f))

    @staticmethod
    def comparable(rows):
        # total_s is a wall time and message names the folder; everything else must match exactly.
        return [{k: v for k, v in r.items() if k not in ("total_s", "message")} for r in rows]

    def status(self, out, row):
        with open(os.path.join(self.work, out, "runs", row["run"], "status.json")) as f:
            return json.load(f)

    def records(self, out):
        with open(os.path.join(self.work, out, "slurm", "jobs.json")) as f:
            return json.load(f)

    def same_as_local(self, out, what):
        local, slurm = self.comparable(self.table("local")), self.comparable(self.table(out))
        same = self.check(local == slurm, "%s: results table equals the local backend's" % what)
        if not same:
            print("local: %s\nslurm: %s" % (local, slurm))

    def run(self, cluster):
        r = self.run_sweep("local", "-j", "2", timing="local_sweep")
        self.check(r.returncode == 1, "local sweep exits 1 (the bad cell failed)")
        rows = self.table("local")
        self.check([x["status"] for x in rows] == ["ok", "ok", "failed"], "local: two runs ok, the bad cell failed")
        self.check(all(x["ate_rmse_m"] for x in rows[:2]), "local: the ok runs have metrics")

        # 1. The whole sweep through Slurm: a render job, then the runs as one array after it.
        r = self.run_sweep("slurm", "--backend", "slurm", "--time", "5", "--array-limit", "2", timing="slurm_sweep")
        self.check(r.returncode == 1, "slurm sweep exits 1 (the bad cell failed)")
        m_render = re.search(r"submitted renders as array job (\d+) \(1 task\)", r.stdout)
        m_runs = re.search(r"submitted runs as array job (\d+) \(3 tasks, after job (\d+)\)", r.stdout)
        self.check(m_render is not None, "slurm: the dataset is rendered by one job")
        self.check(m_runs is not None and m_render is not None and m_runs.group(2) == m_render.group(1),
                   "slurm: the 3 runs are one array submitted with afterok on the render job")
        self.same_as_local("slurm", "slurm")
        rows = self.table("slurm")
        bad = self.status("slurm", rows[2])
        job = (bad.get("slurm") or {}).get("job_id", "")
        log = (bad.get("slurm") or {}).get("log", "")
        self.check(bool(re.fullmatch(r"\d+_2", job)) and m_runs is not None and job.startswith(m_runs.group(1) + "_"),
                   "slurm: the failed run records its Slurm job id (%s)" % job)
        self.check(bad.get("slurm", {}).get("state") == "FAILED", "slurm: the failed run records Slurm's state FAILED")
        log_text = open(log).read() if os.path.isfile(log) else ""
        self.check("failed" in log_text and "min_inliers" in log_text,
                   "slurm: the failed task's Slurm log (%s) says why" % log)
        self.check(job in rows[2]["message"] and log in rows[2]["message"], "slurm: the results table names job and log")
        first = {x["run"]: self.status("slurm", x).get("started") for x in rows}

        # 2. Re-running resubmits only the failed and the missing runs.
        os.remove(os.path.join(self.work, "slurm", "runs", rows[1]["run"], "status.json"))
        r = self.run_sweep("slurm", "--backend", "slurm", "--time", "5", timing="slurm_resubmit")
        m = re.search(r"submitted runs as array job (\d+) \((\d+) tasks?", r.stdout)
        self.check(m is not None and m.group(2) == "2" and "submitted renders" not in r.stdout,
                   "resubmit: one array of 2 tasks (the failed and the missing run), no render")
        recs = self.records("slurm")["runs"]
        if m is not None:
            self.check({n for n, rec in recs.items() if rec["job"] == m.group(1)} == {rows[1]["run"], rows[2]["run"]},
                       "resubmit: the new array holds exactly the missing and the failed run")
        self.check(self.status("slurm", rows[0]).get("started") == first[rows[0]["run"]],
                   "resubmit: the finished run was not run again")
        self.same_as_local("slurm", "resubmit")

        # 3. --no-wait returns at once; a second call collects without submitting again. The
        # array is held so that it cannot finish between the two calls.
        os.remove(os.path.join(self.work, "slurm", "runs", rows[0]["run"], "status.json"))
        r = self.run_sweep("slurm", "--backend", "slurm", "--no-wait", "--sbatch-arg=--hold", timing="slurm_no_wait")
        m = re.search(r"submitted runs as array job (\d+) \(2 tasks", r.stdout)
        self.check(r.returncode == 0 and m is not None, "no-wait: exits 0 with the missing and failed runs submitted")
        states = [x["status"] for x in self.table("slurm")]
        self.check(states == ["submitted", "ok", "submitted"], "no-wait: the table shows them as submitted (%s)" % states)
        r = self.run_sweep("slurm", "--backend", "slurm", "--report-only")
        self.check([x["status"] for x in self.table("slurm")] == ["submitted", "ok", "submitted"],
                   "report-only: still submitted while held")
        if m is not None:
            subprocess.run(["scontrol", "release", m.group(1)], env=self.env, check=False)
        r = self.run_sweep("slurm", "--backend", "slurm", timing="slurm_collect")
        self.check("submitted runs" not in r.stdout and "2 task(s) of an earlier submission still in Slurm" in r.stdout,
                   "collect: the second call waits on the submitted tasks instead of submitting them again")
        self.check(r.returncode == 1, "collect: exits 1 (the bad cell failed again)")
        self.same_as_local("slurm", "collect")

        # 4. A render that fails: Slurm cancels the run array waiting on it (no job left pending
        # forever on a dependency that can never be met), and the sweep says so.
        no_render = sweep_file(self.work, "slurm_no_render", width=0)  # loopbench-sim rejects rig.width 0
        r = self.run_sweep("no_render", "--backend", "slurm", timing="slurm_failed_render", sweep=no_render)
        self.check(r.returncode == 1 and "failed to render" in r.stderr, "failed render: the sweep ends, exit 1, says so")
        rows = self.table("no_render")
        states = [(self.status("no_render", x).get("slurm") or {}).get("state") for x in rows]
        self.check([x["status"] for x in rows] == ["failed"] * 3 and states == ["CANCELLED"] * 3,
                   "failed render: the dependent runs are recorded failed, CANCELLED by Slurm (%s)" % states)

        listening = cluster.listening()
        if listening is not None:
            self.check(listening and all(addr.startswith("127.0.0.1:") for _, addr in listening),
                       "the daemons listen on 127.0.0.1 only (%s)" % listening)


def main(argv):
    if len(argv) < 1:
        print("usage: test_slurm_sweep.py BUILD_DIR [--keep]", file=sys.stderr)
        return 2
    build = os.path.abspath(argv[0])
    keep = "--keep" in argv
    for tool in ("sim/loopbench-sim", "slam/loopbench-slam", "eval/loopbench-eval"):
        if not os.access(os.path.join(build, tool), os.X_OK):
            print("FAIL: %s is not built" % os.path.join(build, tool))
            return 1
    cluster = SlurmCluster(keep=keep)
    try:
        cluster.start()
    except Skip as e:
        cluster.stop()
        print("SKIP: %s" % e)
        return EXIT_SKIP
    except BaseException:
        print("cluster files kept in %s" % cluster.dir)
        cluster.keep = True
        cluster.stop()
        raise
    print("slurm cluster in %s: install %.1f s, start %.1f s" % (cluster.dir, cluster.timings_s["install"],
                                                              cluster.timings_s["start"]), flush=True)
    work = tempfile.mkdtemp(prefix="loopbench_slurm_sweep_")
    os.chmod(work, 0o755)
    env = dict(cluster.env, CI="1", MPLBACKEND="Agg", PYTHONDONTWRITEBYTECODE="1")
    test = Test(build, work, env)
    try:
        test.run(cluster)
    except Exception as e:  # noqa: BLE001 -- report, then still stop the daemons
        test.failures.append("crashed: %r" % e)
        import traceback
        traceback.print_exc()
    finally:
        if test.failures:
            cluster.keep = True
        still = cluster.stop()
    test.check(not still, "the daemons we started are stopped (%s)" % still)
    stray = stray_slurm_processes()
    test.check(not stray, "no Slurm or munge process is left running (%s)" % stray)
    print("timings_s: %s" % json.dumps(dict(cluster.timings_s, **test.timings_s)))
    if test.failures:
        print("FAILED: %d check(s); files kept in %s and %s" % (len(test.failures), work, cluster.dir))
        return 1
    if not keep:
        shutil.rmtree(work, ignore_errors=True)
    print("PASSED")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
