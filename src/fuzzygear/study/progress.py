"""Progress of a study: a rich bar on a terminal; plain lines (at most one per 2 s) with
--quiet or when the output is not a terminal; none at all, if asked, for a task that ends
within its first seconds (``after``)."""

import sys
import time


class Progress:
    """done/total, rate and time left. The rate is counted from the first finished batch on,
    once a second one has come: the first carries the workers' start-up (JIT loading) and would
    over-state the time left. ``after``: seconds from the start before the first line or the
    bar (a task that ends sooner shows none)."""

    def __init__(self, total: int, done: int = 0, quiet: bool = False, stream=None,
                 what: str = "evaluations", after: float = 0.0):
        self.total, self.done, self.start_done = total, done, done
        self.what = what
        self.stream = stream or sys.stderr
        self.t0 = time.perf_counter()
        self.last = 0.0
        self.first = None  # (time, done) at the first finished batch
        self.bar = None
        self.after = after
        self.use_bar = not quiet and self.stream.isatty()
        if after <= 0:
            self._start_bar()

    def _start_bar(self):
        if self.use_bar and self.bar is None:
            from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeRemainingColumn
            from rich.progress import Progress as RichProgress

            self.bar = RichProgress(TextColumn(self.what), BarColumn(), MofNCompleteColumn(),
                                    TextColumn("{task.fields[rate]}"), TimeRemainingColumn(),
                                    transient=False)
            self.task = self.bar.add_task("eval", total=self.total, completed=self.done,
                                          rate="")
            self.bar.start()

    def rate(self):
        """Evaluations per second since the first finished batch; None before a second one
        (a rate from the start would include the start-up)."""
        now = time.perf_counter()
        if self.first is not None and self.done > self.first[1] and now > self.first[0]:
            return (self.done - self.first[1]) / (now - self.first[0])
        return None

    def advance(self, n: int):
        self.done += n
        if self.first is None:
            self.first = (time.perf_counter(), self.done)
        r = self.rate()
        if self.after > 0:
            if time.perf_counter() - self.t0 < self.after:
                return
            self.after = 0.0
            self._start_bar()
        if self.bar is not None:
            self.bar.update(self.task, completed=self.done, rate="" if r is None else f"{r:.1f}/s")
            return
        now = time.perf_counter()
        if now - self.last < 2.0 and self.done < self.total:
            return
        self.last = now
        # slow runs (the FE: a minute each) as seconds a run, not "0.0/s"
        speed = "" if r is None or r <= 0 else (f"{r:.1f}/s" if r >= 1 else f"{1 / r:.0f} s a run")
        pace = "" if not speed else f", {speed}, about {(self.total - self.done) / r:.0f} s left"
        self.stream.write(f"{self.what}: {self.done}/{self.total} done "
                          f"({100 * self.done / max(self.total, 1):.0f} %){pace}\n")
        self.stream.flush()

    def close(self):
        if self.bar is not None:
            self.bar.stop()
