"""The checkout guard (tests/checkout_guard.py) sees every write into a checkout, and a suite that
writes into its checkout fails, under pytest-xdist as without it.

Each test makes a small git checkout in a temporary folder: a tracked file, an ``outputs/``
folder ignored by git with a user's workbook in it (as the README's quick start leaves
``outputs/trade_study.xlsx``), and, for the runs, a test file of its own.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from checkout_guard import changes, checkout_of, snapshot

GUARD_FOLDER = Path(__file__).resolve().parent
WORKBOOK = b"PK\x03\x04 the user's trade study"


def _git(root, *args):
    subprocess.run(["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@example.com", *args],
                   check=True, capture_output=True)


@pytest.fixture
def checkout(tmp_path):
    if shutil.which("git") is None:
        pytest.skip("git is not installed")
    root = tmp_path / "checkout"
    (root / "outputs").mkdir(parents=True)
    (root / ".gitignore").write_text("outputs/*\n!outputs/.gitkeep\n__pycache__/\n")
    (root / "outputs" / ".gitkeep").write_text("")
    (root / "model.toml").write_text("span_m = 1.63\n")
    (root / "pytest.ini").write_text("[pytest]\n")
    _git(root, "init", "-q")
    _git(root, "add", ".")
    _git(root, "commit", "-q", "-m", "start")
    (root / "outputs" / "trade_study.xlsx").write_bytes(WORKBOOK)       # ignored by git, as a user's file is
    return root


def test_every_kind_of_write_is_named(checkout):
    assert checkout_of(checkout / "outputs") == checkout.resolve()
    before = snapshot(checkout)
    assert "outputs/trade_study.xlsx" in before and "model.toml" in before
    assert changes(before, snapshot(checkout)) == []

    book = checkout / "outputs" / "trade_study.xlsx"
    st = book.stat()
    book.write_bytes(WORKBOOK.replace(b"user's", b"test's"))           # same size, same time: new bytes
    os.utime(book, ns=(st.st_atime_ns, st.st_mtime_ns))
    (checkout / "model.toml").write_text("span_m = 1.70\n")
    (checkout / "outputs" / "plot.png").write_bytes(b"\x89PNG")
    (checkout / "stray.txt").write_text("x")
    (checkout / "__pycache__").mkdir()
    (checkout / "__pycache__" / "m.cpython-311.pyc").write_bytes(b"\0")   # the interpreter's own: not a write
    found = changes(before, snapshot(checkout))
    assert found == ["changed (git status, modification time): model.toml",
                     "added: outputs/plot.png",
                     "changed (contents): outputs/trade_study.xlsx",
                     "added: stray.txt"], found
    book.unlink()
    assert "removed: outputs/trade_study.xlsx" in changes(before, snapshot(checkout))


def _run_suite(root, test_source, workers):
    (root / "test_suite.py").write_text(test_source)
    env = dict(os.environ, PYTHONPATH=str(GUARD_FOLDER), PYTHONDONTWRITEBYTECODE="1")
    return subprocess.run([sys.executable, "-m", "pytest", "-p", "checkout_guard", "-p", "no:cacheprovider",
                           "-q", "-n", str(workers), "test_suite.py"], cwd=root, env=env, capture_output=True,
                          text=True, timeout=300, check=False)


CLEAN = '''
def test_reads(tmp_path):
    from pathlib import Path
    assert Path(__file__).with_name("model.toml").read_text().startswith("span_m")
    (tmp_path / "outputs").mkdir()
    (tmp_path / "outputs" / "trade_study.xlsx").write_bytes(b"written where it belongs")
'''

DIRTY = CLEAN + '''
def test_overwrites_the_users_workbook():
    from pathlib import Path
    Path(__file__).with_name("outputs").joinpath("trade_study.xlsx").write_bytes(b"the reduced-model study")
'''


@pytest.mark.parametrize("workers", [0, 2])
def test_a_suite_that_writes_into_its_checkout_fails(checkout, workers):
    """Two runs of a small suite in the checkout: clean, it passes; with a test that overwrites the
    user's workbook it fails, naming the file (its own tests pass: only the guard fails it)."""
    clean = _run_suite(checkout, CLEAN, workers)
    assert clean.returncode == 0, clean.stdout + clean.stderr
    assert "checkout guard" not in clean.stdout
    assert (checkout / "outputs" / "trade_study.xlsx").read_bytes() == WORKBOOK

    dirty = _run_suite(checkout, DIRTY, workers)
    assert dirty.returncode == 1, dirty.stdout + dirty.stderr
    assert "2 passed" in dirty.stdout
    assert "checkout guard: the tests wrote into the checkout" in dirty.stdout
    assert "changed (size, modification time, contents): outputs/trade_study.xlsx" in dirty.stdout
