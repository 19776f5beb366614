"""Shared fixtures: the repository root, the two NSA layout files and helpers to edit them.

The suite stands alone: every reference number lives in the test files with its
source; nothing outside this repository is read.
"""

from __future__ import annotations

import os

# Two pytest-xdist workers share the machine's two cores: a BLAS thread pool per worker would
# oversubscribe them (measured: the FE sizing tests 15-20 % slower). Set before numpy loads.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import copy
import tomllib
from pathlib import Path

import shutil

import pytest

REPO_ROOT = Path(__file__).resolve().parent.parent
LAYOUTS = {
    "NSA-1HPT": REPO_ROOT / "architectures" / "nsa_1hpt.toml",
    "NSA-2HPT": REPO_ROOT / "architectures" / "nsa_2hpt.toml",
}


@pytest.fixture(scope="session")
def repo_root() -> Path:
    return REPO_ROOT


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
def in_repo(repo_root, monkeypatch):
    """Run from the repository root (the shipped defaults are relative to it), no progress bar."""
    monkeypatch.chdir(repo_root)
    monkeypatch.delenv("SIZER_PROGRESS", raising=False)
    return repo_root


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
