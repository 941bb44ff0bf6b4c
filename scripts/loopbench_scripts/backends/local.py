"""The local backend: a pool of at most `jobs` child processes on this machine."""
import concurrent.futures
import os
import subprocess


class LocalBackend:
    name = "local"

    def __init__(self, jobs):
        self.jobs = max(1, int(jobs))

    @staticmethod
    def _run_one(task):
        os.makedirs(os.path.dirname(os.path.abspath(task.log)), exist_ok=True)
        with open(task.log, "w", encoding="utf-8") as log:
            try:
                return subprocess.run(task.argv, stdout=log, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                      check=False).returncode
            except OSError as e:
                log.write("cannot start %s: %s\n" % (task.argv[0], e))
                return None

    def run(self, tasks, on_done):
        codes = {}
        if not tasks:
            return codes
        # Threads only wait on child processes; the work itself is in the children.
        with concurrent.futures.ThreadPoolExecutor(max_workers=self.jobs) as pool:
            futures = {pool.submit(self._run_one, t): t for t in tasks}
            for future in concurrent.futures.as_completed(futures):
                task = futures[future]
                codes[task.name] = future.result()
                on_done(task, codes[task.name])
        return codes

    def run_sweep(self, renders, runs, on_render_done, on_run_done):
        """Renders first, then the runs: both to completion."""
        return self.run(renders, on_render_done), self.run(runs, on_run_done), []
