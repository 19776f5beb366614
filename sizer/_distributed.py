"""Where the work of a study runs: in this process, on an embedded Dask LocalCluster, or on an
existing Dask cluster (``--scheduler tcp://HOST:PORT``). The trade and what-if studies
(:mod:`sizer.studies`) and the uncertainty studies (:mod:`sizer.uncertainty`) share these executors.

A study hands an executor a function and a list of work items (chunks of samples, blocks of
what-if points, groups of trade cases); the executor returns the results in the order of the
items, whatever order they finish in, so a study's numbers do not depend on where it ran.
Shared inputs (the evaluator, the layout) are scattered to every worker once. Progress goes to
a callback (the CLI's bar on stderr). Ctrl-C cancels every task of the study on the cluster
and re-raises KeyboardInterrupt (the CLI exits 130 and writes nothing).

Workers need ``sizer`` importable (``pip install`` it on every machine of a remote cluster)
and run one thread each (``--nthreads 1``): the FE batches are numpy-bound and BLAS runs
single-threaded (see :mod:`sizer`).
"""

from __future__ import annotations

import contextlib
import glob
import logging
import os
import signal
import threading
import time
import uuid

from . import _interrupt
from ._counts import check_workers
from .errors import InputError


class SerialExecutor:
    """Everything in this process, in order."""

    kind = "serial"
    workers = 1
    address = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def map(self, fn, items, shared=None, progress=None, meanwhile=None) -> list:
        """``[fn(shared, item) for item in items]``; then ``meanwhile()`` (see DaskExecutor.map)."""
        out = []
        for i, item in enumerate(items):
            out.append(fn(shared, item))
            if progress:
                progress(i + 1, len(items), item="finished")
        if meanwhile is not None:
            meanwhile()
        return out

    def describe(self) -> str:
        return "1 process (serial)"


class DaskExecutor:
    """A Dask cluster: an embedded LocalCluster of ``workers`` processes (one thread each), or
    the existing cluster whose scheduler listens at ``scheduler``."""

    kind = "dask"

    def __init__(self, scheduler: str | None = None, workers: int | None = None, timeout_s: float = 20.0):
        self.check_arguments(scheduler, workers)
        self.scheduler = scheduler
        self.requested_workers = workers
        self.timeout_s = timeout_s
        self.client = None
        self.cluster = None
        self.address = scheduler

    @staticmethod
    def check_arguments(scheduler: str | None = None, workers: int | None = None) -> None:
        """--scheduler and --workers as a command gives them (InputError, exit 2), before anything
        is started: a worker count within the limits of :mod:`sizer._counts`, an address with its
        protocol."""
        if scheduler is not None and workers is not None:
            raise InputError("--workers", "workers", workers, "--workers sizes the embedded LocalCluster; an "
                             "existing cluster (--scheduler) has the workers it was started with")
        if workers is not None:
            check_workers(workers)
        if scheduler is not None and not scheduler.startswith(("tcp://", "tls://", "inproc://")):
            raise InputError("--scheduler", "scheduler", scheduler, "a scheduler address, e.g. "
                             "tcp://10.0.0.5:8786 (as `dask scheduler` prints it)")

    #: loggers quietened while the executor is open: Dask's own lines (an interrupted scatter, a
    #: worker going away, its event loop's un-retrieved task exceptions) are not for the user; a
    #: task's failure reaches the study through its future and is reported there
    QUIET_LOGGERS = ("distributed", "asyncio")
    #: while the client and the cluster close, not even CRITICAL: the embedded scheduler runs in
    #: this process, and whatever it still had to tell the leaving client (a scatter or a task that
    #: finished as Ctrl-C came, the reply to a cancel) meets a closed comm, which Dask logs as
    #: CRITICAL with a traceback ("Closed comm ... while trying to write", CommClosedError)
    SILENT = logging.CRITICAL + 1

    def __enter__(self):
        self._levels = {name: logging.getLogger(name).level for name in self.QUIET_LOGGERS}
        for name in self.QUIET_LOGGERS:
            logging.getLogger(name).setLevel(logging.CRITICAL)
        try:
            return self._enter()
        except BaseException:
            self.__exit__()
            raise

    def _enter(self):
        try:
            from distributed import Client, LocalCluster
        except ImportError:       # pragma: no cover - a dependency
            raise InputError("--scheduler", allowed="dask.distributed is not installed: pip install "
                             "\"dask[distributed]\"", has_value=False) from None
        if self.scheduler is not None:
            try:
                self.client = Client(self.scheduler, timeout=self.timeout_s)
            except (OSError, TimeoutError) as exc:
                raise InputError("--scheduler", "scheduler", self.scheduler, f"no Dask scheduler answers there "
                                 f"({exc.__class__.__name__}); start one with `dask scheduler` and workers with "
                                 f"`dask worker {self.scheduler}`") from None
            self.client.wait_for_workers(1, timeout=self.timeout_s)
        else:
            import dask  # only when a cluster starts: a serial run never loads Dask

            n = self.requested_workers or default_workers()
            with dask.config.set({f"distributed.nanny.pre-spawn-environ.{k}": v for k, v in WORKER_MALLOC.items()}):
                # no dashboard: Dask's HTTP server (health and metrics routes) still starts, on a
                # free port rather than 8787, so two embedded clusters at once print nothing
                self.cluster = LocalCluster(n_workers=0, threads_per_worker=1, processes=True,
                                            dashboard_address=":0", scheduler_kwargs={"dashboard": False},
                                            silence_logs=logging.CRITICAL)
                before = _spawned_workers()
                with _workers_ignore_sigint():
                    self.cluster.scale(n)
                    _wait_until_spawned(self.cluster, n, self.timeout_s, before)
                self.client = Client(self.cluster)
                self.client.wait_for_workers(n, timeout=3 * self.timeout_s)
            self.address = self.cluster.scheduler_address
        return self

    def __exit__(self, *exc):
        # the client first (the scheduler drops it and what it wanted), then the cluster, whose
        # scheduler stops running; silent throughout, and a further Ctrl-C is recorded rather
        # than raised inside Dask's close (which would leave worker processes behind)
        for name in self.QUIET_LOGGERS:
            logging.getLogger(name).setLevel(self.SILENT)
        try:
            with _interrupt.deferred():
                if self.client is not None:
                    self.client.close()
                if self.cluster is not None:
                    self.cluster.close()
        finally:
            self.client = self.cluster = None
            for name, level in getattr(self, "_levels", {}).items():
                logging.getLogger(name).setLevel(level)
        if exc and exc[0] is None:
            _interrupt.check()          # a Ctrl-C while the cluster closed ends the run now
        return False

    @property
    def workers(self) -> int:
        if self.client is None:
            return self.requested_workers or default_workers()
        return len(self.client.scheduler_info(n_workers=-1)["workers"])

    def describe(self) -> str:
        where = "embedded LocalCluster" if self.cluster is not None else f"Dask cluster at {self.scheduler}"
        return f"{where}, {self.workers} worker(s)"

    def map(self, fn, items, shared=None, progress=None, meanwhile=None) -> list:
        """``[fn(shared, item) for item in items]`` on the cluster, in the items' order.
        ``meanwhile``: a callable this process runs once every task is submitted, while the
        workers compute (its own part of the study that does not need the results)."""
        # Dask's distributed only with a cluster (an optional dependency)
        from distributed import as_completed

        client = self.client
        tag = uuid.uuid4().hex[:8]
        shared_f = client.scatter(shared, broadcast=True, hash=False) if shared is not None else None
        futures = [client.submit(fn, shared_f, item, key=f"sizer-{tag}-{i}", pure=False)
                   for i, item in enumerate(items)]
        index = {f.key: i for i, f in enumerate(futures)}
        results = [None] * len(futures)
        try:
            if meanwhile is not None:
                meanwhile()
            done = 0
            for fut in as_completed(futures):
                results[index[fut.key]] = fut.result()
                done += 1
                if progress:
                    progress(done, len(futures), item="finished")
        except BaseException:
            # Ctrl-C (or a failed task): nothing of this study keeps running on the cluster. Its
            # keys are released, not cancelled: the scheduler answers a cancel on the client's
            # comm, which closes right after; a release needs no answer (the keys are the study's
            # own, so nobody else wants them, and their queued tasks are dropped)
            for fut in futures + ([shared_f] if shared_f is not None else []):
                fut.release()
            raise
        return results


@contextlib.contextmanager
def _workers_ignore_sigint():
    """SIGINT ignored while the embedded cluster forks its worker processes, which inherit an
    ignored signal through exec (and Python leaves it ignored): a terminal's Ctrl-C goes to the
    whole process group, and the workers must leave it to this process, which cancels their
    tasks and closes the cluster (otherwise each worker prints a KeyboardInterrupt traceback).
    The window is the fork itself (:func:`_wait_until_spawned`, about 30 ms on Linux): the
    workers' imports and start-up (about a second) run with this process's handler back in place."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _spawned_workers() -> set | None:
    """This process's children that are multiprocessing-spawned workers (Linux: from /proc), or
    None where /proc does not tell."""
    tasks = glob.glob(f"/proc/{os.getpid()}/task/*/children")
    if not tasks:
        return None
    out = set()
    for path in tasks:
        try:
            with open(path) as fh:
                pids = [int(x) for x in fh.read().split()]
        except OSError:
            continue
        for pid in pids:
            try:
                with open(f"/proc/{pid}/cmdline", "rb") as fh:
                    if b"spawn_main" in fh.read():
                        out.add(pid)
            except OSError:
                continue
    return out


def _wait_until_spawned(cluster, n: int, timeout_s: float, before: set | None) -> None:
    """Until the cluster's n worker processes have been forked: new spawned children of this
    process (Linux, a few tens of ms after ``scale``), else until each nanny knows its child's pid."""
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        now = _spawned_workers()
        if now is not None and before is not None and len(now - before) >= n:
            return
        nannies = list(getattr(cluster, "workers", {}).values())
        if len(nannies) >= n and all(getattr(w, "pid", None) for w in nannies):
            return
        time.sleep(0.002)


#: glibc malloc settings of the embedded cluster's workers. Dask's default (trim the heap above
#: 64 KiB) also fixes the mmap threshold at 128 KiB, so every batch's stacked matrices (tens of
#: MB) are mapped and unmapped afresh: a 1-worker cluster ran 2x slower than one process
#: (benchmarks/bench_uncertainty.py). Large arrays come from the heap, which is kept.
WORKER_MALLOC = {"MALLOC_TRIM_THRESHOLD_": 2**30, "MALLOC_MMAP_THRESHOLD_": 2**25}


def default_workers() -> int:
    """Processes of the embedded LocalCluster: one per core, at most four."""
    return max(1, min(4, os.cpu_count() or 1))


def chunks(n: int, size: int) -> list[slice]:
    """Contiguous slices of range(n), ``size`` long (the last one shorter): fixed by n and size
    alone, so a study cuts its work the same way on any executor."""
    return [slice(i, min(i + size, n)) for i in range(0, n, size)]


class _NoCluster:
    def __enter__(self):
        return None

    def __exit__(self, *exc):
        return False


def cluster_or_none(scheduler: str | None):
    """``with cluster_or_none(args.scheduler) as executor``: a DaskExecutor on that cluster, or None
    (the study's own multiprocessing) without an address."""
    return DaskExecutor(scheduler=scheduler) if scheduler else _NoCluster()
