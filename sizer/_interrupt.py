"""Ctrl-C: one interrupt ends a run promptly, with exit 130, and changes no output file.

CasADi catches a KeyboardInterrupt raised while IPOPT (or CVODES) runs, prints
``WARNING("KeyboardInterruptException")`` and returns as if the solve had merely
failed, so the run would go on. The SIGINT handler installed here records the
interrupt before it raises it; every solver call is followed by :func:`check`, which
raises it again once the aborted solve has returned. The output stager
(:mod:`sizer.reports._atomic`) renames nothing into place once an interrupt is
recorded. Worker processes ignore SIGINT (:func:`worker_init`): the parent receives
it and terminates them, so they print no traceback.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading

_state = {"interrupted": False, "deferred": 0}

#: CasADi's line on stderr when it swallows a KeyboardInterrupt: ``CasADi - <time>
#: WARNING("KeyboardInterruptException" or the exception's text)``; dropped once interrupted
CASADI_WARNING = ("CasADi - ", "WARNING(")


def interrupted() -> bool:
    """True once a Ctrl-C (SIGINT) has been received under :func:`sigint_guard`."""
    return _state["interrupted"]


def check() -> None:
    """Raise KeyboardInterrupt if an interrupt was received (call after every solver call)."""
    if _state["interrupted"]:
        raise KeyboardInterrupt


#: retry delay [s] of an interrupt that arrived inside a garbage-collection callback
GC_RETRY_S = 0.02


def _in_gc_callback(frame) -> bool:
    """Whether ``frame`` runs inside Dask's garbage-collection callback (distributed/gc.py): Python
    ignores an exception raised there (it prints "Exception ignored in ..." with a traceback)."""
    while frame is not None:
        name = frame.f_code.co_filename.replace("\\", "/")
        if name.endswith("distributed/gc.py"):
            return True
        frame = frame.f_back
    return False


def _handler(signum, frame):
    _state["interrupted"] = True
    if _state["deferred"]:
        return
    if _in_gc_callback(frame):      # raised here it would be lost: deliver it again just after
        threading.Timer(GC_RETRY_S, signal.raise_signal, (signal.SIGINT,)).start()
        return
    raise KeyboardInterrupt


class _DropCasadiWarning:
    """A stderr proxy that drops CasADi's warning about the interrupt it swallowed (the
    command reports the interrupt itself, in one line) and passes everything else through.

    CasADi writes its line in pieces, so a line that starts with ``CasADi - `` is held
    until its newline and then dropped or passed on whole.
    """

    def __init__(self, stream):
        self._stream = stream
        self._line = ""

    def write(self, text):
        if not self._line and not text.startswith(CASADI_WARNING[0]):
            return self._stream.write(text)
        self._line += text
        if "\n" in self._line:
            line, self._line = self._line, ""
            if not (_state["interrupted"] and all(part in line for part in CASADI_WARNING)):
                self._stream.write(line)
        return len(text)

    def release(self):
        """Pass on a held partial line (when the guard ends)."""
        if self._line:
            self._stream.write(self._line)
            self._line = ""

    def __getattr__(self, name):
        return getattr(self._stream, name)


@contextlib.contextmanager
def sigint_guard():
    """Install the recording SIGINT handler for the duration of a command.

    Outside the main thread (where Python cannot install handlers) this does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    _state["interrupted"] = False
    previous = signal.signal(signal.SIGINT, _handler)
    stderr = sys.stderr
    sys.stderr = _DropCasadiWarning(stderr)
    try:
        yield
    finally:
        if isinstance(sys.stderr, _DropCasadiWarning):
            sys.stderr.release()
            sys.stderr = stderr
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def deferred():
    """Record an interrupt without raising it (while output files are renamed into place)."""
    _state["deferred"] += 1
    try:
        yield
    finally:
        _state["deferred"] -= 1


def worker_init() -> None:
    """Pool initializer: a worker leaves Ctrl-C to its parent, which terminates it."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    _state["interrupted"] = False
