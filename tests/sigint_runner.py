"""Run ``sizer.cli.main`` and say on stderr when the work has begun (for the SIGINT tests).

``python tests/sigint_runner.py ARGS...`` behaves as ``sizer ARGS...`` but writes
``sigint-runner: working`` to stderr (once per process, workers included) when the first
IPOPT or CVODES solve starts, so a test can send SIGINT while a solve runs instead of
guessing a delay. ``SIGINT_RUNNER_SLOW=module:function`` (e.g. ``sizer.analysis:analyze``, or
``module:Class.method``)
says so when that function is first called and repeats it for 30 s, for commands without a
solver call.
"""

import os
import sys
import time

import casadi

_said = {}


def _working():
    if _said.get(os.getpid()):
        return
    _said[os.getpid()] = True
    sys.__stderr__.write("sigint-runner: working\n")
    sys.__stderr__.flush()


_call = casadi.Function.__call__


def _call_and_say(self, *args, **kwargs):
    if self.class_name() in ("IpoptInterface", "CvodesInterface"):
        _working()
    return _call(self, *args, **kwargs)


casadi.Function.__call__ = _call_and_say

_slow = os.environ.get("SIGINT_RUNNER_SLOW")
if _slow:
    # "module:function": say so when it is first called, then repeat it for 30 s (real work
    # to interrupt, for commands without a solver call)
    import importlib

    # "module:function" or "module:Class.method"
    _module_name, _name = _slow.split(":")
    _owner = importlib.import_module(_module_name)
    *_path, _name = _name.split(".")
    for _part in _path:
        _owner = getattr(_owner, _part)
    _original = getattr(_owner, _name)

    def _repeated(*args, **kwargs):
        _working()
        end = time.perf_counter() + 30.0
        result = _original(*args, **kwargs)
        while time.perf_counter() < end:
            result = _original(*args, **kwargs)
        return result

    setattr(_owner, _name, _repeated)

from sizer.cli import main  # noqa: E402

if __name__ == "__main__":      # not when a spawned worker (a Dask LocalCluster's) imports it as __mp_main__
    raise SystemExit(main(sys.argv[1:]))
