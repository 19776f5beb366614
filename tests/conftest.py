"""Shared fixtures: the repository root, the two NSA layout files and helpers to edit them.

The suite stands alone: every reference number lives in the test files with its
source; nothing outside this repository is read.

Nothing is written into the checkout either: every test runs in a temporary copy of the
repository's input files (:func:`repo_copy`), so a command with a default output path (``sizer
trade`` writes ``outputs/trade_study.xlsx``) writes into the copy, and
:mod:`checkout_guard` fails the run if a test wrote into the checkout all the same.
"""

from __future__ import annotations

import os

# Two pytest-xdist workers share the machine's two cores: a BLAS thread pool per worker would
# oversubscribe them (measured: the FE sizing tests 15-20 % slower). Set before numpy loads.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import copy
import shutil
import tempfile
import tomllib
from pathlib import Path

import pytest
from hypothesis import configuration

from checkout_guard import pytest_sessionfinish, pytest_sessionstart, pytest_terminal_summary  # noqa: F401

# Hypothesis keeps its caches in ./.hypothesis, the checkout while the tests are collected (it
# caches there before any fixture runs): a temporary folder instead, kept between runs
configuration.set_hypothesis_home_dir(os.environ.get("HYPOTHESIS_STORAGE_DIRECTORY")
                                      or Path(tempfile.gettempdir()) / "fbo-sizer-hypothesis")

#: the checkout: read by the tests, never written
REPO_ROOT = Path(__file__).resolve().parent.parent
#: what the commands of the tests read, relative to the repository root
INPUT_FOLDERS = ("architectures", "constraints", "uncertainty", "tests/data")
LAYOUTS = {
    "NSA-1HPT": REPO_ROOT / "architectures" / "nsa_1hpt.toml",
    "NSA-2HPT": REPO_ROOT / "architectures" / "nsa_2hpt.toml",
}


def copy_inputs(dest: Path) -> Path:
    """The repository's input files (layouts, constraint sets, uncertainty files, test data) and
    an empty ``outputs/`` folder under ``dest``: a working folder laid out as the repository."""
    for folder in INPUT_FOLDERS:
        shutil.copytree(REPO_ROOT / folder, dest / folder)
    (dest / "outputs").mkdir()
    return dest


@pytest.fixture(scope="session")
def repo_root() -> Path:
    """The checkout, to read files from (never a working folder: see :func:`repo_copy`)."""
    return REPO_ROOT


@pytest.fixture(scope="session")
def repo_copy(tmp_path_factory) -> Path:
    """A temporary copy of the repository's input files (one per test process): where the tests
    run commands, with the repository's relative paths."""
    return copy_inputs(tmp_path_factory.mktemp("repo"))


@pytest.fixture(scope="session", autouse=True)
def _work_outside_the_checkout(repo_copy):
    """Every test (and every module fixture) starts in :func:`repo_copy`, so a relative output
    path never lands in the checkout."""
    previous = Path.cwd()
    os.chdir(repo_copy)
    yield
    os.chdir(previous)


@pytest.fixture(scope="session")
def nsa_1hpt_path() -> Path:
    return LAYOUTS["NSA-1HPT"]


@pytest.fixture(scope="session")
def nsa_2hpt_path() -> Path:
    return LAYOUTS["NSA-2HPT"]


@pytest.fixture(scope="session")
def layout_paths() -> dict:
    """Engine name -> layout file."""
    return dict(LAYOUTS)


@pytest.fixture(scope="session")
def _layout_trees() -> dict:
    return {name: tomllib.loads(path.read_text(encoding="utf-8")) for name, path in LAYOUTS.items()}


@pytest.fixture
def layout_dict(_layout_trees):
    """Function engine name -> a fresh, editable copy of the parsed layout file."""

    def make(name: str = "NSA-1HPT") -> dict:
        return copy.deepcopy(_layout_trees[name])

    return make


@pytest.fixture(scope="session")
def nsa_architectures() -> dict:
    """Engine name -> validated Architecture (loaded once per session)."""
    from sizer import load_architecture

    return {name: load_architecture(path) for name, path in LAYOUTS.items()}


@pytest.fixture
def in_repo(repo_copy, monkeypatch):
    """Run from the copy of the repository (the shipped defaults are relative to its root), no
    progress on stderr (tests/test_progress.py runs it on purpose)."""
    monkeypatch.chdir(repo_copy)
    monkeypatch.setenv("SIZER_PROGRESS", "0")
    return repo_copy


@pytest.fixture
def run_main(capsys):
    """Call ``sizer.cli.main`` in-process: returns (exit code, stdout, stderr)."""
    from sizer import cli

    def _run(argv):
        try:
            rc = cli.main(argv)
        except SystemExit as exc:
            rc = exc.code
        out, err = capsys.readouterr()
        return rc, out, err

    return _run


@pytest.fixture(scope="session")
def soffice() -> str:
    """LibreOffice's executable. Skipped when it is not installed, unless SIZER_REQUIRE_SOFFICE=1
    (CI), when a missing LibreOffice is a failure."""
    exe = shutil.which("soffice") or shutil.which("libreoffice")
    if exe is None:
        if os.environ.get("SIZER_REQUIRE_SOFFICE") == "1":
            pytest.fail("SIZER_REQUIRE_SOFFICE=1 but neither soffice nor libreoffice is on PATH")
        pytest.skip("LibreOffice (soffice) is not on PATH; set SIZER_REQUIRE_SOFFICE=1 to make this a failure")
    return exe
