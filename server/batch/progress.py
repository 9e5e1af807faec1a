"""A progress bar on stderr: jobs done, failed, and the per-second rate (no dependency)."""

from __future__ import annotations

import sys
import time
from typing import TextIO


class Progress:
    """Redrawn in place on a terminal; one line per step in a log (CI, a pipe)."""

    width = 30

    def __init__(self, total: int, title: str = "", stream: TextIO | None = None) -> None:
        self.total = total
        self.title = title
        self.stream = stream if stream is not None else sys.stderr
        self.done = 0
        self.failed = 0
        self.retried = 0
        self.start = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())

    @property
    def rate(self) -> float:
        """Jobs finished per second since the batch started."""
        elapsed = time.perf_counter() - self.start
        return self.done / elapsed if elapsed > 0 else 0.0

    def line(self, label: str = "") -> str:
        filled = self.width * self.done // max(self.total, 1)
        bar = "#" * filled + "." * (self.width - filled)
        text = f"{self.title}[{bar}] {self.done}/{self.total} done, {self.failed} failed"
        text += f", {self.rate:.1f}/s"
        if self.retried:
            text += f", {self.retried} retried"
        return f"{text} {label}".rstrip()

    def update(self, ok: bool, label: str = "", retried: bool = False) -> None:
        self.done += 1
        self.failed += not ok
        self.retried += retried
        if self.tty:
            self.stream.write("\r" + self.line(f"{label:<30.30}"))
            if self.done == self.total:
                self.stream.write("\n")
        else:
            self.stream.write(self.line(label) + "\n")
        self.stream.flush()
