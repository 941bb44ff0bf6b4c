"""scripts/sweep.py: run a sweep (render the datasets it needs once, then every unfinished run
through a backend), then write the results table, plots and report.md."""
import argparse
import os
import sys

from .backends import BACKENDS, Task, make_backend
from .backends.slurm import SlurmError
from .errors import EXIT_INPUT, InputError
from .execute import execute_run, is_finished, read_status
from .json_fields import write_json_atomic
from .plan import make_plan
from .progress import Progress
from .report import write_report
from .results import aggregate, collect, write_table
from .sweep_file import load_sweep

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
SWEEP_SCRIPT = os.path.join(ROOT, "scripts", "sweep.py")

USAGE = """sweep.py SWEEP.json --out DIR [-j N] [--data DIR] [--build DIR] [--root DIR] [--force] [--report-only] [--no-plots]
                [--backend local|slurm] [--no-wait] [--partition P] [--time T] [--mem M] [--cpus-per-task N]
                [--array-limit N] [--sbatch-arg ARG]...
       sweep.py exec RUN_FOLDER [--force]     (one run; what every backend executes)"""


def parse_args(argv):
    p = argparse.ArgumentParser(prog="sweep.py", usage=USAGE, description=__doc__)
    p.add_argument("sweep", help="sweep file (JSON), see scripts/README.md")
    p.add_argument("--out", required=True, help="sweep folder: runs/, results.csv/json, plots/, report.md")
    p.add_argument("-j", "--jobs", type=int, default=1, help="runs at once (local backend)")
    p.add_argument("--data", help="folder of the rendered datasets (default OUT/datasets); shared between sweeps")
    p.add_argument("--build", help="build folder holding the tools (default ROOT/build)")
    p.add_argument("--root", help="project root for scene names and {root} (default: this checkout)")
    p.add_argument("--backend", choices=BACKENDS, default="local",
                   help="local: a process pool here; slurm: one job array through sbatch (see README)")
    slurm = p.add_argument_group("slurm backend")
    slurm.add_argument("--wait", dest="wait", action="store_true", default=True,
                       help="wait for the jobs and collect them (default)")
    slurm.add_argument("--no-wait", dest="wait", action="store_false",
                       help="submit and return; the same command again collects what has finished")
    slurm.add_argument("--partition", help="sbatch --partition")
    slurm.add_argument("--time", help="sbatch --time, per task (e.g. 30:00)")
    slurm.add_argument("--mem", help="sbatch --mem, per task (e.g. 4G)")
    slurm.add_argument("--cpus-per-task", type=int, help="sbatch --cpus-per-task")
    slurm.add_argument("--array-limit", type=int, help="at most N array tasks at once (sbatch --array=...%%N)")
    slurm.add_argument("--sbatch-arg", action="append", default=[], metavar="ARG",
                       help="one more sbatch option as it is, e.g. --sbatch-arg=--account=lab (repeatable)")
    p.add_argument("--force", action="store_true", help="rerun finished runs too")
    p.add_argument("--report-only", action="store_true", help="run nothing; rewrite table, plots and report")
    p.add_argument("--no-plots", action="store_true", help="table and report only (no matplotlib)")
    args = p.parse_args(argv)
    if args.jobs < 1:
        p.error("-j must be >= 1")
    if args.array_limit is not None and args.array_limit < 1:
        p.error("--array-limit must be >= 1")
    if args.cpus_per_task is not None and args.cpus_per_task < 1:
        p.error("--cpus-per-task must be >= 1")
    return args


def exec_main(argv):
    p = argparse.ArgumentParser(prog="sweep.py exec", description="Runs one prepared run folder.")
    p.add_argument("folder")
    p.add_argument("--force", action="store_true")
    args = p.parse_args(argv)
    state = execute_run(args.folder, force=args.force)
    if state == "failed":
        # Into the runner's log (runner.log, or the Slurm job's log): why, without opening the folder.
        status = read_status(args.folder) or {}
        print("sweep.py exec: %s failed: %s" % (args.folder, status.get("message", "")), file=sys.stderr)
        for line in status.get("log_tail") or []:
            print("  | %s" % line, file=sys.stderr)
    return 1 if state == "failed" else 0


def _record_crash(run, code, task):
    """The runner itself died (not a step): record it so the run is not mistaken for finished."""
    status = read_status(run.folder) or {}
    if status.get("status") in ("ok", "failed") and status.get("plan_sha") == run.sha():
        return
    message = "sweep.py exec ended with code %s; see %s" % (code, task.log)
    if task.job_id is not None:
        message = "slurm job %s ended %s before sweep.py exec finished; see %s" % (
            task.job_id, getattr(task, "slurm_state", None), task.log)
    write_json_atomic(os.path.join(run.folder, "status.json"), {
        "schema": "loopbench.sweep_status/1", "id": run.id, "plan_sha": run.sha(), "status": "failed",
        "failed_step": "runner", "exit_code": code,
        "message": message,
        "metrics": {m["name"]: None for m in run.metrics}})


def _record_job(run, task):
    """A failed run that a scheduler ran: its job id, end state and log go into status.json."""
    status = read_status(run.folder) or {}
    if status.get("status") != "failed" or status.get("plan_sha") != run.sha():
        return
    state = getattr(task, "slurm_state", None)
    status["slurm"] = {"job_id": task.job_id, "state": state, "log": task.log}
    message = status.get("message", "").split(" (slurm job ")[0]
    if task.job_id not in message:
        message += " (slurm job %s, %s; log %s)" % (task.job_id, state, task.log)
    status["message"] = message
    write_json_atomic(os.path.join(run.folder, "status.json"), status)


def _make_backend(args, sweep, out):
    if args.backend != "slurm":
        return make_backend(args.backend, args.jobs)
    from .backends.slurm_jobs import SlurmOptions
    options = SlurmOptions(partition=args.partition, time=args.time, mem=args.mem, cpus_per_task=args.cpus_per_task,
                           array_limit=args.array_limit, sbatch_args=args.sbatch_arg, job_name="lb-%s" % sweep.name)
    return make_backend("slurm", args.jobs, options, os.path.join(out, "slurm"), wait=args.wait)


def run_sweep(args, command):
    sweep = load_sweep(args.sweep)
    root = os.path.abspath(args.root or ROOT)
    out = os.path.abspath(args.out)
    build = os.path.abspath(args.build or os.path.join(root, "build"))
    data = os.path.abspath(args.data or os.path.join(out, "datasets"))
    datasets, runs = make_plan(sweep, out, data, root, build, sys.executable)
    os.makedirs(out, exist_ok=True)
    for run in runs:
        run.write()
    backend = _make_backend(args, sweep, out)
    messages = []
    skipped = 0
    active = []
    if not args.report_only:
        pending = [r for r in runs if args.force or not is_finished(r.folder)]
        skipped = len(runs) - len(pending)
        needed = {r.dataset.name for r in pending}
        renders = [d for d in datasets if d.name in needed and not d.complete()]
        # The slurm backend shows its own pending/running/done/failed line.
        own_progress = None if backend.name == "local" else False
        render_progress = Progress("render", len(renders), enabled=own_progress)
        progress = Progress("runs", len(pending), enabled=own_progress)
        by_name = {r.id: r for r in pending}

        def rendered(task, code):
            render_progress.step(code != 0, task.name)
            if render_progress.done == render_progress.total:
                render_progress.finish()

        def done(task, code):
            run = by_name[task.name]
            if code not in (0, 1):
                _record_crash(run, code, task)  # a step's failure is code 1 with its status written
            state = (read_status(run.folder) or {}).get("status")
            if state not in ("ok", "failed"):
                _record_crash(run, code, task)
            if task.job_id is not None:
                _record_job(run, task)
            progress.step(state != "ok", task.name)

        exec_argv = [sys.executable, SWEEP_SCRIPT, "exec"]
        render_tasks = [Task(d.name, d.render_argv(sweep.render), d.log) for d in renders]
        run_tasks = [Task(r.id, exec_argv + [r.folder] + (["--force"] if args.force else []),
                          os.path.join(r.folder, "runner.log")) for r in pending]
        render_codes, _, active = backend.run_sweep(render_tasks, run_tasks, rendered, done)
        progress.finish()
        for d, task in zip(renders, render_tasks):
            if d.name not in active and (render_codes.get(d.name) != 0 or not d.complete()):
                messages.append("dataset %s failed to render (code %s); see %s" % (d.name, render_codes.get(d.name), task.log))
    elif backend.name == "slurm":
        active = backend.still_active([r.id for r in runs if not is_finished(r.folder)])

    rows = collect(runs, active=set(active))
    csv_path = write_table(rows, sweep, out)
    aggregates = aggregate(rows, [m.name for m in sweep.metrics])
    plots = []
    if not args.no_plots:
        from .plots import plot_all  # matplotlib is slow to import; `exec` never needs it
        plots = plot_all(sweep, aggregates, rows, out)
    report = write_report(sweep, rows, aggregates, plots, command, out)
    queued = [r for r in rows if r["status"] == "submitted"]
    failed = [r for r in rows if r["status"] not in ("ok", "submitted")]
    for m in messages:
        print("sweep: %s" % m, file=sys.stderr)
    for r in failed:
        print("sweep: run %s %s: %s" % (r["run"], r["status"], r["message"] or "not run"), file=sys.stderr)
    print("sweep %s: %d runs, %d ok (%d already finished), %d failed%s; table %s; report %s" % (
        sweep.name, len(rows), len(rows) - len(failed) - len(queued), skipped, len(failed),
        ", %d still in Slurm (run the same command again to collect them)" % len(queued) if queued else "",
        csv_path, report))
    return 1 if failed else 0


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    try:
        if argv and argv[0] == "exec":
            return exec_main(argv[1:])
        args = parse_args(argv)
        return run_sweep(args, ["scripts/sweep.py"] + argv)
    except InputError as e:
        print("sweep.py: %s" % e, file=sys.stderr)
        return EXIT_INPUT
    except SlurmError as e:
        print("sweep.py: slurm: %s" % e, file=sys.stderr)
        return 1
