"""A progress bar that shows only for runs longer than a second (issue 15).

``lincov run`` passes :class:`DelayedProgress` as the ``progress`` callback of
``lincov.run``: the bar (rich, on stderr, transient) starts the first time it
is called after ``delay`` seconds, so a short run prints nothing.  ``clock``
is injectable (a test drives it instead of waiting).
"""
from __future__ import annotations

import sys
import time


class DelayedProgress:
    def __init__(self, title: str, console=None, delay: float = 1.0, clock=time.monotonic):
        from rich.console import Console

        self.title = title
        self.console = console if console is not None else Console(file=sys.stderr)
        self.delay = delay
        self.clock = clock
        self.start = clock()
        self.bar = None
        self.task = None
        self.fraction = 0.0

    def __call__(self, fraction: float) -> None:
        self.fraction = max(0.0, min(1.0, float(fraction)))
        if self.bar is None and self.clock() - self.start >= self.delay:
            from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

            # markup off: a mission name ("[x]") is shown as written
            self.bar = Progress(TextColumn("{task.description}", markup=False), BarColumn(),
                                TextColumn("{task.percentage:>3.0f}%"), TimeElapsedColumn(), TimeRemainingColumn(),
                                console=self.console, transient=True)
            self.bar.start()
            self.task = self.bar.add_task(self.title, total=1.0)
        if self.bar is not None:
            self.bar.update(self.task, completed=self.fraction)


    @property
    def shown(self) -> bool:
        return self.bar is not None

    def stop(self) -> None:
        """Take the bar off the terminal (before a message); calls after it show nothing."""
        if self.bar is not None:
            self.bar.stop()
        self.delay = float("inf")
        self.bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
