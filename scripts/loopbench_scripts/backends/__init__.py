"""How the independent command lines of a sweep are launched. A backend gets a list of Task and
runs each to completion; it never interprets them, so every backend runs exactly the same
command lines (`sweep.py exec RUN_FOLDER`, or a dataset's render command).

Interface: `Backend.run(tasks, on_done) -> {task.name: exit code or None}`, where `on_done(task,
code)` is called once per task as it ends, from the caller's thread; and `Backend.run_sweep(renders,
runs, on_render_done, on_run_done) -> (render codes, run codes, names still running)`, where the
runs may start only once every render succeeded. A backend that only submits (slurm with
--no-wait) returns before the tasks end, naming them; the sweep collects whatever run folders are
finished on the next call. A backend may set `task.log` (where the output went) and `task.job_id`
before calling on_done.
"""


class Task:
    def __init__(self, name, argv, log):
        self.name = name        # unique within one run() call
        self.argv = argv        # the command line, run as is
        self.log = log          # file that receives its stdout and stderr
        self.job_id = None      # the scheduler's id of this task, when a scheduler ran it


def make_backend(name, jobs, slurm_options=None, state_dir=None, wait=True):
    if name == "local":
        from .local import LocalBackend
        return LocalBackend(jobs)
    if name == "slurm":
        from .slurm import SlurmBackend
        return SlurmBackend(slurm_options, state_dir, wait=wait)
    raise ValueError("unknown backend %r" % name)


BACKENDS = ("local", "slurm")
