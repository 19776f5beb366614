"""Ctrl-C: one SIGINT ends every command promptly with exit 130, one line on stderr, no
traceback, and every output file as it was (no temporary file left, no folder made).

Each test starts the command in a subprocess (tests/sigint_runner.py), waits until it
reports that a solve (or the command's main work) is under way, then sends SIGINT: to
the process alone, or, as a terminal's Ctrl-C does, to its whole process group (the
runs with worker processes).
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time

import pytest

from conftest import REPO_ROOT

RUNNER = REPO_ROOT / "tests" / "sigint_runner.py"
MARKER = "sigint-runner: working"
OLD = b"the previous output, which an interrupted run must leave alone\n"


def _interrupt(argv, cwd, *, group=False, slow=None, settle_s=0.3, timeout_s=120.0, on_start=None):
    """Run ``sizer argv`` in ``cwd``; SIGINT it once it works. Returns (rc, stdout, stderr, seconds to exit)."""
    env = dict(os.environ, PYTHONPATH=str(REPO_ROOT), SIZER_PROGRESS="0")
    env.pop("SIGINT_RUNNER_SLOW", None)
    if slow:
        env["SIGINT_RUNNER_SLOW"] = slow
    proc = subprocess.Popen([sys.executable, str(RUNNER), *argv], cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    if on_start:
        on_start(proc)
    lines, started = [], threading.Event()

    def read():
        for line in proc.stderr:
            lines.append(line)
            if MARKER in line:
                started.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        assert started.wait(timeout_s), "the command never started working:\n" + "".join(lines)
        time.sleep(settle_s)           # well inside the solve
        assert proc.poll() is None, "finished before the interrupt:\n" + "".join(lines)
        t0 = time.perf_counter()
        if group:
            os.killpg(proc.pid, signal.SIGINT)
        else:
            proc.send_signal(signal.SIGINT)
        out = proc.stdout.read()
        proc.wait(timeout=60)
        elapsed = time.perf_counter() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    reader.join(10)
    return proc.returncode, out, "".join(lines), elapsed


def _assert_interrupted(rc, err, elapsed, command):
    assert rc == 130, err
    assert "Traceback" not in err, err
    assert "KeyboardInterruptException" not in err, err
    ours = [line for line in err.splitlines() if MARKER not in line]
    assert ours == [f"sizer {command}: interrupted; no output file was changed"], err
    assert elapsed < 10.0, f"took {elapsed:.1f} s to stop"


def _previous(folder, name):
    path = folder / name
    path.write_bytes(OLD)
    return path


def _only(folder, *names):
    """The folder holds exactly these files (no temporary file left behind)."""
    assert sorted(p.name for p in folder.iterdir()) == sorted(names)


def test_size_fe_interrupted_inside_ipopt(repo_copy):
    rc, out, err, elapsed = _interrupt(["size", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml"],
                                       repo_copy)
    _assert_interrupted(rc, err, elapsed, "size")
    assert out == ""


def test_trade_serial_keeps_the_previous_workbook(repo_copy, tmp_path):
    book = _previous(tmp_path, "trade.xlsx")
    rc, out, err, elapsed = _interrupt(["trade", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml",
                                        "--no-reduced", "-o", str(book)], repo_copy)
    _assert_interrupted(rc, err, elapsed, "trade")
    assert book.read_bytes() == OLD
    _only(tmp_path, "trade.xlsx")


def test_trade_two_workers_ctrl_c_to_the_process_group(repo_copy, tmp_path):
    book = _previous(tmp_path, "trade.xlsx")
    rc, out, err, elapsed = _interrupt(["trade", "architectures/nsa_1hpt.toml", "architectures/nsa_2hpt.toml",
                                        "-c", "constraints/baseline.toml", "--no-reduced", "-o", str(book)], repo_copy,
                                       group=True)
    _assert_interrupted(rc, err, elapsed, "trade")
    assert book.read_bytes() == OLD
    _only(tmp_path, "trade.xlsx")


@pytest.mark.parametrize("workers", [1, 2])
def test_whatif_interrupted(repo_copy, tmp_path, workers):
    book = _previous(tmp_path, "whatif.xlsx")
    rc, out, err, elapsed = _interrupt(["whatif", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml",
                                        "--vary", "limits.bearing_front_deflection_m=4e-3:5e-3:4",
                                        "--workers", str(workers), "-o", str(book)], repo_copy, group=workers > 1)
    _assert_interrupted(rc, err, elapsed, "whatif")
    assert book.read_bytes() == OLD
    _only(tmp_path, "whatif.xlsx")


def test_transient_keeps_workbook_and_plot(repo_copy, tmp_path):
    book = _previous(tmp_path, "transient.xlsx")
    plot = _previous(tmp_path, "nsa_2hpt_transient.png")
    rc, out, err, elapsed = _interrupt(["transient", "architectures/nsa_2hpt.toml", "-o", str(book),
                                        "--plots", str(tmp_path)], repo_copy, slow="sizer.transient:simulate")
    _assert_interrupted(rc, err, elapsed, "transient")
    assert book.read_bytes() == OLD and plot.read_bytes() == OLD
    _only(tmp_path, "transient.xlsx", "nsa_2hpt_transient.png")


def test_analyze_plots_neither_written_nor_folder_made(repo_copy, tmp_path):
    folder = tmp_path / "plots"
    rc, out, err, elapsed = _interrupt(["analyze", "architectures/nsa_2hpt.toml", "--json", "--plots", str(folder)],
                                       repo_copy,
                                       slow="sizer.analysis:analyze")
    _assert_interrupted(rc, err, elapsed, "analyze")
    assert out == "" and not folder.exists()


#: what `stress --cpu 1` does, for at most 300 s (should the test's teardown never run)
BUSY_LOOP = "import time\nend = time.monotonic() + 300\nwhile time.monotonic() < end:\n    pass\n"


@pytest.fixture
def busy_machine():
    """Two processes that keep both cores of the machine busy while the test runs, as a loaded CI
    runner does; stopped when it ends, and each ends by itself after 300 s."""
    procs = [subprocess.Popen([sys.executable, "-c", BUSY_LOOP]) for _ in range(2)]
    try:
        yield procs
    finally:
        for proc in procs:
            proc.kill()
        for proc in procs:
            proc.wait(timeout=30)


def test_the_machine_is_busy_while_the_cluster_tests_run(busy_machine):
    """The load is real: both busy processes use a core's worth of CPU time (not sleeping)."""
    def cpu_s(pid):
        with open(f"/proc/{pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    if not os.path.exists(f"/proc/{busy_machine[0].pid}/stat"):
        pytest.skip("no /proc to read the CPU time from")
    before, t0 = [cpu_s(p.pid) for p in busy_machine], time.monotonic()
    time.sleep(1.0)
    used = [cpu_s(p.pid) - b for p, b in zip(busy_machine, before)]
    wall = time.monotonic() - t0
    # two cores shared with the other test process and whatever else runs: a loop that spins gets
    # a tenth of a core or more even with five CPU-bound processes about (0.24 measured at a load
    # of 10), one that sleeps well under a hundredth
    assert all(u > 0.1 * wall for u in used), used
    assert all(p.poll() is None for p in busy_machine)


def _group_gone(pgid, within_s=15.0) -> bool:
    """No process of the command's process group is left (the cluster's workers included)."""
    end = time.perf_counter() + within_s
    while time.perf_counter() < end:
        try:
            os.killpg(pgid, 0)
        except ProcessLookupError:
            return True
        time.sleep(0.2)
    return False


@pytest.mark.parametrize("group", [False, True])
def test_uncertainty_on_a_localcluster_interrupted(repo_copy, tmp_path, group, busy_machine):
    """Ctrl-C while the chunks run on an embedded LocalCluster of 2 worker processes, on a machine
    kept busy by two other processes (under load the cluster's shutdown once raced the study's
    cancellation, and Dask printed a CRITICAL traceback): the study's tasks are released, the
    cluster is shut down (no process of the command is left), exit 130, one line, and the previous
    workbook is unchanged. To the process alone and, as a terminal's Ctrl-C, to the whole process
    group (the workers get it too)."""
    book = _previous(tmp_path, "unc.xlsx")
    pgid = {}

    rc, out, err, elapsed = _interrupt(["uncertainty", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml",
                                        "-u", "uncertainty/nsa.toml", "--samples", "200000", "--workers", "2",
                                        "-o", str(book)], repo_copy, group=group,
                                       slow="sizer.uncertainty.study:run_uncertainty",
                                       settle_s=1.5, on_start=lambda proc: pgid.setdefault("pid", proc.pid))
    _assert_interrupted(rc, err, elapsed, "uncertainty")
    assert book.read_bytes() == OLD
    _only(tmp_path, "unc.xlsx")
    assert _group_gone(pgid["pid"]), "worker processes of the interrupted study are still running"


def test_uncertainty_interrupted_while_the_cluster_starts(repo_copy, tmp_path, busy_machine):
    """Ctrl-C to the process group while the embedded cluster's workers start (after they are
    forked, while they import and register), on a busy machine: not lost, exit 130, one line, the
    cluster shut down."""
    book = _previous(tmp_path, "unc.xlsx")
    pgid = {}
    rc, out, err, elapsed = _interrupt(["uncertainty", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml",
                                        "-u", "uncertainty/nsa.toml", "--samples", "200000", "--workers", "2",
                                        "-o", str(book)], repo_copy, group=True,
                                       slow="distributed.client:Client.wait_for_workers", settle_s=0.2,
                                       on_start=lambda proc: pgid.setdefault("pid", proc.pid))
    _assert_interrupted(rc, err, elapsed, "uncertainty")
    assert book.read_bytes() == OLD
    _only(tmp_path, "unc.xlsx")
    assert _group_gone(pgid["pid"]), "worker processes of the interrupted study are still running"
