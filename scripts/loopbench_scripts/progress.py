"""A one-line progress display on a terminal; silent when stderr is not a tty or CI is set."""
import os
import sys
import time


def progress_enabled(stream=None):
    stream = stream or sys.stderr
    return stream.isatty() and "CI" not in os.environ


class Progress:
    def __init__(self, what, total, enabled=None, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = progress_enabled(self.stream) if enabled is None else enabled
        self.what = what
        self.total = total
        self.done = 0
        self.failed = 0
        self.start = time.monotonic()

    def step(self, failed=False, label=""):
        self.done += 1
        self.failed += int(failed)
        if not self.enabled:
            return
        elapsed = time.monotonic() - self.start
        left = elapsed / self.done * (self.total - self.done)
        line = "\r%s %d/%d  failed %d  %.0f s elapsed, ~%.0f s left  %s" % (
            self.what, self.done, self.total, self.failed, elapsed, left, label[:50])
        self.stream.write(line.ljust(110)[:110])
        self.stream.flush()

    def finish(self):
        if self.enabled and self.total:
            self.stream.write("\n")
            self.stream.flush()


class StateCounts:
    """One line of task counts by state (a cluster backend's view), redrawn when it changes;
    silent off a terminal or under CI, as Progress is."""

    def __init__(self, what, enabled=None, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = progress_enabled(self.stream) if enabled is None else enabled
        self.what = what
        self.start = time.monotonic()
        self.shown = False

    def show(self, counts):
        if not self.enabled:
            return
        line = "\r%s: pending %d  running %d  done %d  failed %d  %.0f s" % (
            self.what, counts["pending"], counts["running"], counts["done"], counts["failed"],
            time.monotonic() - self.start)
        self.stream.write(line.ljust(80)[:80])
        self.stream.flush()
        self.shown = True

    def finish(self):
        if self.enabled and self.shown:
            self.stream.write("\n")
            self.stream.flush()
            self.shown = False
