"""The slurm backend: the renders as one job array, the runs as one job array that starts only
after every render succeeded (--dependency=afterok), through sbatch, squeue, sacct and scancel
only. Each array task execs the task's command line unchanged, so results equal the local
backend's. Assumes the sweep folder, the datasets and the build are on a filesystem that the
compute nodes see at the same paths.

Submissions are recorded in OUT/slurm/jobs.json (task name -> array job, index, log), so a second
call does not submit a task whose job is still pending or running: it waits on it (or, with
--no-wait, just reports it), and submits only what never ran or has ended without success."""
import datetime
import os
import subprocess
import sys
import time

from ..json_fields import write_json_atomic
from ..progress import StateCounts
from . import slurm_jobs as jobs

RECORDS_SCHEMA = "loopbench.slurm_jobs/1"


def _now():
    return datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")


class SlurmError(RuntimeError):
    """A Slurm tool refused (sbatch rejected an option, no controller answers)."""


class SlurmBackend:
    name = "slurm"

    def __init__(self, options, state_dir, wait=True, poll_s=(0.5, 5.0), stream=None):
        options.check()
        self.options = options
        self.dir = state_dir
        self.wait = wait
        self.poll_s = poll_s            # (first, longest) pause between two squeue calls
        self.stream = stream or sys.stdout
        self.records_path = os.path.join(state_dir, "jobs.json")
        self._accounting = None
        self.submitted = []             # [(array job id, kind, task count)] of this call

    # --- the Slurm tools ---------------------------------------------------------------------
    @staticmethod
    def _tool(argv):
        try:
            return subprocess.run(argv, capture_output=True, text=True, stdin=subprocess.DEVNULL, check=False)
        except OSError as e:
            raise SlurmError("cannot run %s: %s (is Slurm installed on this machine?)" % (argv[0], e))

    def squeue(self, job_ids):
        """{(job, index): state} for the jobs the controller still remembers; None when squeue failed."""
        if not job_ids:
            return {}
        r = self._tool(["squeue", "-h", "-r", "-t", "all", "--jobs=%s" % ",".join(sorted(job_ids)),
                        "-o", jobs.SQUEUE_FORMAT])
        if r.returncode != 0:
            # Every listed job forgotten (MinJobAge passed) reads as an invalid id: nothing active.
            return {} if "Invalid job id" in r.stderr else None
        return jobs.parse_squeue(r.stdout)

    def sacct(self, job_ids):
        """{(job, index): (state, exit code)} where accounting exists, else {}."""
        if self._accounting is False or not job_ids:
            return {}
        r = self._tool(["sacct", "-n", "-P", "-X", "--jobs=%s" % ",".join(sorted(job_ids)), "-o", jobs.SACCT_FIELDS])
        self._accounting = r.returncode == 0
        return jobs.parse_sacct(r.stdout) if self._accounting else {}

    # --- records ---------------------------------------------------------------------------------
    def _load(self):
        from ..execute import read_json_or_none
        data = read_json_or_none(self.records_path) or {}
        return {"renders": dict(data.get("renders") or {}), "runs": dict(data.get("runs") or {})}

    def _save(self, records):
        write_json_atomic(self.records_path, dict(schema=RECORDS_SCHEMA, **records))

    def _submit(self, kind, tasks, records, after):
        os.makedirs(os.path.join(self.dir, "logs"), exist_ok=True)
        stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S-%f")
        script = os.path.join(self.dir, "%s-%s.sh" % (kind, stamp))
        with open(script, "w", encoding="utf-8") as f:
            f.write(jobs.array_script("loopbench %s of %s" % (kind, self.options.job_name), [t.argv for t in tasks]))
        os.chmod(script, 0o755)
        pattern = os.path.join(self.dir, "logs", "%s_%%A_%%a.log" % kind)
        argv = jobs.sbatch_argv(self.options, script, len(tasks), pattern, "%s-%s" % (self.options.job_name, kind),
                                after=after, workdir=self.dir)
        r = self._tool(argv)
        if r.returncode != 0:
            raise SlurmError("sbatch refused the %s array: %s" % (kind, (r.stderr or r.stdout).strip()))
        job = jobs.parse_sbatch(r.stdout)
        for i, task in enumerate(tasks):
            records[kind][task.name] = {"job": job, "index": i, "job_id": "%s_%d" % (job, i),
                                        "log": pattern.replace("%A", job).replace("%a", str(i)),
                                        "script": script, "argv": task.argv, "submitted": _now()}
        self.submitted.append((job, kind, len(tasks)))
        return job

    def still_active(self, names):
        """The names among `names` whose recorded job is still pending or running."""
        records = self._load()["runs"]
        known = {records[n]["job"] for n in names if n in records}
        states = self.squeue(known) or {}
        return [n for n in names if n in records
                and states.get((records[n]["job"], records[n]["index"])) in jobs.ACTIVE_STATES]

    # --- the backend interface -------------------------------------------------------------------
    def run(self, tasks, on_done):
        return self.run_sweep([], tasks, None, on_done)[1]

    def run_sweep(self, renders, tasks, on_render_done, on_done):
        """Submits what is not already in Slurm; waits for all of it unless --no-wait.
        Returns (render codes, run codes, names still in Slurm); codes as the local backend's."""
        records = self._load()
        known = {r["job"] for kind in records.values() for r in kind.values()}
        states = self.squeue(known) if known else {}
        if states is None:
            raise SlurmError("squeue failed; is the Slurm controller reachable?")
        adopt_r, submit_r = jobs.split_submitted(renders, records["renders"], states)
        adopt, submit = jobs.split_submitted(tasks, records["runs"], states)
        after = sorted({records["renders"][t.name]["job"] for t in adopt_r})
        if submit_r:
            after.append(self._submit("renders", submit_r, records, []))
            self._save(records)
        if submit:
            self._submit("runs", submit, records, after)
        self._save(records)
        for job, kind, count in self.submitted:
            self.stream.write("slurm: submitted %s as array job %s (%d task%s%s)\n" % (
                kind, job, count, "" if count == 1 else "s", ", after job %s" % ":".join(after) if kind == "runs" and after else ""))
        if adopt_r or adopt:
            self.stream.write("slurm: %d task(s) of an earlier submission still in Slurm, not submitted again\n"
                              % (len(adopt_r) + len(adopt)))
        self.stream.flush()

        watch = {}
        for kind, group, callback in (("renders", renders, on_render_done), ("runs", tasks, on_done)):
            for task in group:
                rec = records[kind][task.name]
                task.log, task.job_id = rec["log"], rec["job_id"]
                watch[(rec["job"], rec["index"])] = (kind, task, callback)
        if not self.wait:
            return {}, {}, [t.name for _, t, _ in watch.values()]
        return self._wait(watch)

    def _wait(self, watch):
        codes = {"renders": {}, "runs": {}}
        ended = {}
        job_ids = {job for job, _ in watch}
        display = StateCounts("slurm")
        pause, last = self.poll_s[0], None
        try:
            while len(ended) < len(watch):
                states = self.squeue(job_ids)
                if states is not None:
                    finished = [k for k in watch if k not in ended and states.get(k) not in jobs.ACTIVE_STATES]
                    accounted = self.sacct({job for job, _ in finished}) if finished else {}
                    for key in finished:
                        kind, task, callback = watch[key]
                        state = states.get(key) or (accounted.get(key) or ("UNKNOWN",))[0]
                        task.slurm_state = state
                        code = jobs.exit_code(state, (accounted.get(key) or (None, None))[1])
                        codes[kind][task.name] = code
                        ended[key] = code == 0
                        if callback is not None:
                            callback(task, code)
                    counts = jobs.count_states(list(watch), states, ended)
                    display.show(counts)
                    pause = self.poll_s[0] if counts != last else min(pause * 2, self.poll_s[1])
                    last = counts
                if len(ended) < len(watch):
                    time.sleep(pause)
        except KeyboardInterrupt:
            display.finish()
            sys.stderr.write("\nslurm: interrupted; the jobs keep running (rerun the sweep to collect, "
                             "`scancel %s` to stop them)\n" % " ".join(sorted(job_ids)))
            raise
        display.finish()
        return codes["renders"], codes["runs"], []
