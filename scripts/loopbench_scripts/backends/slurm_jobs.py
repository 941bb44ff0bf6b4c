"""The pure parts of the slurm backend: the job array's batch script and sbatch command line, the
parsing of sbatch/squeue/sacct output, and which tasks still need submitting. No process is run
here, so tests/scripts/test_slurm_backend.py checks all of it without Slurm."""
import re
import shlex

# Job states in which a task may still run (squeue's long names). Anything else has ended.
ACTIVE_STATES = {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED", "REQUEUED", "REQUEUE_HOLD",
                 "REQUEUE_FED", "RESIZING", "SIGNALING", "STAGE_OUT", "RESV_DEL_HOLD", "STOPPED"}
PENDING_STATES = {"PENDING", "REQUEUED", "REQUEUE_HOLD", "REQUEUE_FED", "SUSPENDED", "RESV_DEL_HOLD", "STOPPED"}

# squeue's format: one line per array element (-r), finished jobs too (-t all) while the
# controller still remembers them (MinJobAge, 300 s by default).
SQUEUE_FORMAT = "%i|%T|%r"
SACCT_FIELDS = "JobID,State,ExitCode"


class SlurmOptions:
    def __init__(self, partition=None, time=None, mem=None, cpus_per_task=None, array_limit=None,
                 sbatch_args=(), job_name="loopbench"):
        self.partition = partition          # --partition; None = the cluster's default
        self.time = time                    # --time per task (Slurm's formats: MM, HH:MM:SS, D-HH)
        self.mem = mem                      # --mem per task (e.g. 4G)
        self.cpus_per_task = cpus_per_task  # --cpus-per-task
        self.array_limit = array_limit      # %N: at most N tasks of the array at once; None = no limit
        self.sbatch_args = list(sbatch_args)  # passed to sbatch as they are (e.g. --account=x)
        self.job_name = job_name

    def check(self):
        if self.array_limit is not None and self.array_limit < 1:
            raise ValueError("--array-limit must be >= 1")
        if self.cpus_per_task is not None and self.cpus_per_task < 1:
            raise ValueError("--cpus-per-task must be >= 1")


def array_script(title, argvs):
    """A POSIX sh batch script whose array task i execs argvs[i] unchanged."""
    lines = ["#!/bin/sh",
             "# %s: %d task(s), one Slurm job array. Task i runs command line i below as it is," % (title, len(argvs)),
             "# the same command line the local backend runs.",
             'case "$SLURM_ARRAY_TASK_ID" in']
    for i, argv in enumerate(argvs):
        lines.append("%d) exec %s ;;" % (i, " ".join(shlex.quote(a) for a in argv)))
    lines += ['*) echo "loopbench: no task $SLURM_ARRAY_TASK_ID in this array" >&2; exit 3 ;;', "esac"]
    return "\n".join(lines) + "\n"


def array_spec(count, limit=None):
    """0-(count-1), with %limit when the limit is below the count."""
    if count < 1:
        raise ValueError("an array needs at least one task")
    spec = "0-%d" % (count - 1)
    if limit is not None and limit < count:
        spec += "%%%d" % limit
    return spec


def sbatch_argv(options, script, count, log_pattern, job_name, after=(), workdir=None):
    """The sbatch command line for one array of `count` tasks, after the jobs in `after` succeeded."""
    argv = ["sbatch", "--parsable", "--job-name=%s" % job_name, "--array=%s" % array_spec(count, options.array_limit),
            "--output=%s" % log_pattern, "--open-mode=append"]
    if workdir:
        argv.append("--chdir=%s" % workdir)
    if options.partition:
        argv.append("--partition=%s" % options.partition)
    if options.time:
        argv.append("--time=%s" % options.time)
    if options.mem:
        argv.append("--mem=%s" % options.mem)
    if options.cpus_per_task:
        argv.append("--cpus-per-task=%d" % options.cpus_per_task)
    if after:
        # A failed render cancels the runs waiting for it instead of leaving them pending forever.
        argv += ["--dependency=afterok:%s" % ":".join(str(j) for j in after), "--kill-on-invalid-dep=yes"]
    argv += options.sbatch_args
    argv.append(script)
    return argv


def parse_sbatch(stdout):
    """The job id from `sbatch --parsable` ("123" or "123;cluster")."""
    text = stdout.strip().splitlines()[-1] if stdout.strip() else ""
    job = text.split(";")[0].strip()
    if not job.isdigit():
        raise ValueError("sbatch printed %r, expected a job id" % stdout.strip())
    return job


def expand_job_id(text):
    """"12_3" -> [("12", 3)]; "12_[0-3,7%2]" -> [("12", 0) .. ("12", 3), ("12", 7)]; "12" -> [("12", None)]."""
    text = text.strip()
    m = re.fullmatch(r"(\d+)_(\d+)(?:\(\d+\))?", text)
    if m:
        return [(m.group(1), int(m.group(2)))]
    m = re.fullmatch(r"(\d+)_\[([0-9,\-]+)(?:%\d+)?\]", text)
    if m:
        out = []
        for part in m.group(2).split(","):
            lo, _, hi = part.partition("-")
            out += [(m.group(1), i) for i in range(int(lo), int(hi or lo) + 1)]
        return out
    m = re.fullmatch(r"(\d+)(?:\.\S+)?", text)
    if m:
        return [(m.group(1), None)]
    return []


def parse_squeue(stdout):
    """{(job, index): state} from `squeue -h -r -t all -o SQUEUE_FORMAT`; unknown lines are skipped."""
    states = {}
    for line in stdout.splitlines():
        parts = line.strip().split("|")
        if len(parts) < 2:
            continue
        for key in expand_job_id(parts[0]):
            states[key] = parts[1].strip().upper()
    return states


def parse_sacct(stdout):
    """{(job, index): (state, exit code or None)} from `sacct -n -P -X -o SACCT_FIELDS`.
    A state reads "CANCELLED by 0"; ExitCode reads "code:signal" (a signal gives None)."""
    out = {}
    for line in stdout.splitlines():
        parts = line.strip().split("|")
        if len(parts) < 3:
            continue
        state = parts[1].split()[0].upper() if parts[1].strip() else ""
        code = None
        m = re.fullmatch(r"(\d+):(\d+)", parts[2].strip())
        if m and m.group(2) == "0":
            code = int(m.group(1))
        for key in expand_job_id(parts[0]):
            out[key] = (state, code)
    return out


def exit_code(state, sacct_code=None):
    """The task's exit code as the local backend reports it: a number when it ran to its end,
    None when Slurm ended it (time limit, memory, cancelled, node failure)."""
    if sacct_code is not None and state in ("COMPLETED", "FAILED"):
        return sacct_code
    if state == "COMPLETED":
        return 0
    if state == "FAILED":
        return 1  # without accounting the exact code is unknown; the run folder says the rest
    return None


def split_submitted(tasks, records, states):
    """(adopt, submit): tasks whose recorded job is still active in Slurm are waited on, not
    submitted again; every other task (never submitted, ended, or forgotten by Slurm) is submitted."""
    adopt, submit = [], []
    for task in tasks:
        rec = records.get(task.name)
        key = (rec["job"], rec["index"]) if rec else None
        if key is not None and states.get(key) in ACTIVE_STATES:
            adopt.append(task)
        else:
            submit.append(task)
    return adopt, submit


def count_states(keys, states, ended):
    """{pending, running, done, failed} over the tasks `keys`; `ended` maps a key to True (ok) or
    False (failed) once its end was seen."""
    counts = {"pending": 0, "running": 0, "done": 0, "failed": 0}
    for key in keys:
        if key in ended:
            counts["done" if ended[key] else "failed"] += 1
        elif key not in states or states[key] in PENDING_STATES:
            counts["pending"] += 1
        else:
            counts["running"] += 1
    return counts
