"""Progress of a long command on stderr (never on stdout, so ``--json`` stays clean).

Three modes:

- a bar on a terminal (or with ``SIZER_PROGRESS=1``): it moves within an item (a sizing's
  starts and branches, a trade's case) and shows the time left, estimated from the rate after
  the first finished item (the first builds the NLPs; in a sweep it is the only cold point);
- one line per finished item (a case, a sweep point, a chunk of samples) when stderr is not a
  terminal, or with ``SIZER_PROGRESS=lines``;
- nothing with ``--quiet`` or ``SIZER_PROGRESS=0``.

The bar appears only once a job has run for a second.
"""

from __future__ import annotations

import os
import sys
import time

MODES = ("bar", "lines", "off")


def progress_mode(stream, quiet: bool = False) -> str:
    """"bar", "lines" or "off" for ``stream`` (see the module docstring)."""
    env = os.environ.get("SIZER_PROGRESS", "").strip().lower()
    if quiet or env == "0":
        return "off"
    if env in ("1", "bar"):
        return "bar"
    if env == "lines":
        return "lines"
    return "bar" if hasattr(stream, "isatty") and stream.isatty() else "lines"


class Progress:
    """``progress(done, total, item=None, finished=None)``: ``done`` may be fractional (items under
    way); ``item`` names an item that has just finished (its line in the "lines" mode), numbered
    ``finished`` where the items under way would otherwise round the count up."""

    def __init__(self, label: str, stream=None, quiet: bool = False):
        self.stream = stream or sys.stderr
        self.mode = progress_mode(self.stream, quiet)
        self.enabled = self.mode != "off"
        self.label = label
        self.start = time.perf_counter()
        self.shown = False
        self._time = time.perf_counter
        self._first = None          # (elapsed, done) when the first item had finished

    def _eta(self, elapsed: float, done: float, total: int) -> float:
        """Seconds left at the rate since the first finished item (the first is not typical:
        it builds the NLPs, and in a sweep it is the one cold point); before that, at the rate
        so far."""
        if done <= 0:
            return 0.0
        if self._first is None and done >= 1:
            self._first = (elapsed, done)
        if self._first is not None and done > self._first[1]:
            t0, d0 = self._first
            rate = (elapsed - t0) / (done - d0)
        else:
            rate = elapsed / done
        return rate * (total - done)

    def __call__(self, done: float, total: int, item: str | None = None, finished: int | None = None) -> None:
        if not self.enabled:
            return
        elapsed = self._time() - self.start
        if self.mode == "lines":
            if item is not None:
                count = int(done) if finished is None else finished
                self.stream.write(f"{self.label}: {count}/{total} {item} ({elapsed:.1f} s)\n")
                self.stream.flush()
            return
        if elapsed < 1.0 and (done < total or not self.shown):
            return
        width = 30
        filled = int(width * min(done, total) / total)
        eta = self._eta(elapsed, done, total)
        self.stream.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] {int(done)}/{total} "
                          f"{elapsed:5.1f} s, {eta:4.1f} s left ")
        self.stream.flush()
        self.shown = True
        if done >= total:
            self.stream.write("\n")
            self.stream.flush()
