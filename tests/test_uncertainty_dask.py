"""The same study on a Dask LocalCluster of 2 worker processes and in one process: the same
numbers for the same seed (every sample drawn up front, fixed chunks, results in chunk order).

Skipped when dask.distributed is missing, unless SIZER_REQUIRE_DASK=1 (CI), when it fails."""

from __future__ import annotations

import os

import pytest

from sizer import load_architecture
from sizer.constraints import load_constraints
from sizer.uncertainty import load_uncertainty
from sizer.uncertainty.study import run_uncertainty


@pytest.fixture(scope="module")
def dask_executor():
    try:
        import distributed  # noqa: F401  (installed?)
    except ImportError:
        if os.environ.get("SIZER_REQUIRE_DASK") == "1":
            pytest.fail("SIZER_REQUIRE_DASK=1 but dask.distributed is not installed")
        pytest.skip("dask.distributed is not installed")
    from sizer._distributed import DaskExecutor

    with DaskExecutor(workers=2) as ex:
        yield ex


def test_localcluster_of_two_processes_gives_the_serial_numbers(dask_executor, repo_root):
    assert dask_executor.workers == 2 and dask_executor.cluster is not None
    info = dask_executor.client.scheduler_info(n_workers=-1)["workers"]
    assert len({w["id"] for w in info.values()}) == 2                 # two processes, not threads
    arch = load_architecture(repo_root / "architectures" / "nsa_2hpt.toml")
    cons = load_constraints(repo_root / "constraints" / "baseline.toml")
    spec = load_uncertainty(repo_root / "uncertainty" / "nsa_correlated.toml")
    kw = dict(samples=500, seed=42, chunk=100)
    serial = run_uncertainty(arch, cons, spec, **kw)
    dask = run_uncertainty(arch, cons, spec, executor=dask_executor, **kw)
    assert dask.chunks == serial.chunks == 5
    assert "LocalCluster, 2 worker(s)" in dask.executor
    a, b = dask.to_dict(), serial.to_dict()
    for key in ("quantities", "exceedance", "sensitivities", "inputs", "samples", "seed"):
        assert a[key] == b[key], key


def test_sobol_on_the_cluster_gives_the_serial_indices(dask_executor, repo_root):
    arch = load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")
    cons = load_constraints(repo_root / "constraints" / "baseline.toml")
    spec = load_uncertainty(repo_root / "uncertainty" / "nsa.toml")
    kw = dict(samples=16, seed=3, sobol=True, chunk=64)
    serial = run_uncertainty(arch, cons, spec, **kw)
    dask = run_uncertainty(arch, cons, spec, executor=dask_executor, **kw)
    assert dask.samples.count == 16 * (len(spec.inputs) + 2)
    assert dask.to_dict()["sensitivities"] == serial.to_dict()["sensitivities"]


def test_scheduler_option_runs_on_a_cluster_started_separately(dask_executor, run_main, in_repo):
    """--scheduler ADDRESS: the CLI connects to an existing cluster (here the fixture's
    LocalCluster, started apart) and gives the serial numbers."""
    import json

    argv = ["uncertainty", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml", "-u",
            "uncertainty/nsa.toml", "--samples", "300", "--seed", "9", "--chunk", "100", "--json"]
    rc, out, err = run_main(argv + ["--scheduler", dask_executor.address])
    assert rc == 0, err
    remote = json.loads(out)
    assert remote["executor"].startswith(f"Dask cluster at {dask_executor.address}") and remote["chunks"] == 3
    rc, out, err = run_main(argv + ["--serial"])
    serial = json.loads(out)
    for key in ("quantities", "exceedance", "sensitivities"):
        assert remote[key] == serial[key], key


def test_a_second_embedded_cluster_starts_without_dashboard_noise(dask_executor, capfd):
    """Two embedded clusters at once (this one beside the module's): the second used to print
    Dask's 'Port 8787 is already in use' warning (4 lines). The embedded cluster serves no
    dashboard and binds no fixed port."""
    import socket
    import warnings

    from sizer._distributed import DaskExecutor

    blocker = socket.socket()
    try:
        blocker.bind(("127.0.0.1", 8787))
        blocker.listen()
    except OSError:
        pass            # taken already (the module's cluster, another program): the case itself
    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            with DaskExecutor(workers=1) as ex:
                assert ex.workers == 1
    finally:
        blocker.close()
    messages = [str(w.message) for w in caught]
    assert not any("already in use" in m or "dashboard" in m.lower() for m in messages), messages
    assert "already in use" not in capfd.readouterr().err


def test_map_runs_this_processs_own_part_once_while_the_workers_compute(dask_executor):
    """``map(..., meanwhile=f)``: f runs once in this process (on a cluster, once the tasks are
    submitted; serially, after them), and the results keep the items' order."""
    import operator

    from sizer._distributed import SerialExecutor

    for executor in (dask_executor, SerialExecutor()):
        calls = []
        out = executor.map(operator.add, [1, 2, 3], shared=10, meanwhile=lambda: calls.append(1))
        assert out == [11, 12, 13] and calls == [1]


def test_trade_on_a_cluster_draws_each_case_on_its_worker(dask_executor, run_main, in_repo, tmp_path):
    """`sizer trade --scheduler ADDRESS`: each constraint set's cases are a task on the cluster,
    and the worker that sized a case draws its rotor for the workbook (case_figures); the
    workbook has every drawing and the --json the numbers of a run without a cluster."""
    import json

    import openpyxl

    argv = ["trade", "architectures/nsa_1hpt.toml", "architectures/nsa_2hpt.toml", "-c",
            "tests/data/reduced_sets/baseline.toml", "--model", "reduced", "--json"]
    rc, out, err = run_main(argv + ["-o", str(tmp_path / "remote.xlsx"), "--scheduler", dask_executor.address])
    assert rc == 0, err
    remote = json.loads(out)
    rc, out, err = run_main(argv + ["-o", str(tmp_path / "here.xlsx")])
    here = json.loads(out)
    assert [c["objective"] for c in remote["cases"]] == [c["objective"] for c in here["cases"]]
    assert [c["design"] for c in remote["cases"]] == [c["design"] for c in here["cases"]]
    assert len(openpyxl.load_workbook(tmp_path / "remote.xlsx")["Design"]._images) == 2
