"""Progress a person can watch (issue 17): a bar that moves within a case, a line per finished
case or point when stderr is not a terminal, nothing with --quiet.

The modes are set as a user would: SIZER_PROGRESS=lines (what a redirected stderr gets), or the
calls the bar receives recorded (its drawing is tested in test_whatif_cli.py)."""

from __future__ import annotations

import io
import re

import pytest

from sizer import _progress, cli

FAST_SIZE = ["size", "architectures/nsa_2hpt.toml", "-c", "constraints/windmill_below.toml"]
TWO_CASES = ["trade", "architectures/nsa_1hpt.toml", "architectures/nsa_2hpt.toml", "-c",
             "constraints/windmill_below.toml", "--no-reduced"]
LINE = re.compile(r"^(?P<label>[a-z -]+): (?P<done>\d+)/(?P<total>\d+) (?P<item>.+) \((?P<s>\d+\.\d) s\)$")


def _lines(err: str, label: str) -> list:
    return [m.groupdict() for m in map(LINE.match, err.splitlines()) if m and m["label"] == label]


@pytest.fixture
def recorded(monkeypatch):
    """Every call a Progress receives, as (label, done, total, item)."""
    calls = []
    original = _progress.Progress.__call__

    def record(self, done, total, item=None, finished=None):
        calls.append((self.label, done, total, item))
        return original(self, done, total, item, finished)

    monkeypatch.setattr(_progress.Progress, "__call__", record)
    return calls


@pytest.mark.parametrize("env, tty, mode", [(None, True, "bar"), (None, False, "lines"), ("1", False, "bar"),
                                            ("lines", True, "lines"), ("0", True, "off"), ("bar", False, "bar")])
def test_the_mode_follows_the_terminal_and_the_environment(monkeypatch, env, tty, mode):
    class Stream(io.StringIO):
        def isatty(self):
            return tty

    if env is None:
        monkeypatch.delenv("SIZER_PROGRESS", raising=False)
    else:
        monkeypatch.setenv("SIZER_PROGRESS", env)
    assert _progress.progress_mode(Stream()) == mode
    assert _progress.progress_mode(Stream(), quiet=True) == "off"


def test_a_line_per_finished_item_and_none_for_progress_within_one(monkeypatch):
    monkeypatch.setenv("SIZER_PROGRESS", "lines")
    stream = io.StringIO()
    p = _progress.Progress("trade study", stream=stream)
    p(0.4, 3)
    p(0.9, 3)
    p(1, 3, item="NSA-1HPT under 'baseline': optimal")
    p(1.5, 3)
    p(2, 3, item="NSA-2HPT under 'baseline': infeasible")
    lines = _lines(stream.getvalue(), "trade study")
    assert [(x["done"], x["total"], x["item"]) for x in lines] == [
        ("1", "3", "NSA-1HPT under 'baseline': optimal"), ("2", "3", "NSA-2HPT under 'baseline': infeasible")]
    assert len(stream.getvalue().splitlines()) == 2


def test_a_finished_line_counts_finished_items_only(monkeypatch):
    """Two cases in two processes: the first finishes while the other is 0.95 done. Its line is
    1/3, not int(1 + 0.95) = 1 and then 2/3 twice (the fresh-user run printed 7/8 twice)."""
    monkeypatch.setenv("SIZER_PROGRESS", "lines")
    stream = io.StringIO()
    p = _progress.Progress("trade study", stream=stream)
    p(1.95, 3, item="NSA-1HPT under 'baseline': optimal", finished=1)
    p(2.0, 3, item="NSA-2HPT under 'baseline': optimal", finished=2)
    p(3.0, 3, item="NSA-2HPT under 'transient': infeasible", finished=3)
    assert [x["done"] for x in _lines(stream.getvalue(), "trade study")] == ["1", "2", "3"]


def test_the_time_left_counts_from_the_first_finished_item():
    """First item 10 s (the NLP builds), the next 2 s each: after three of ten, 7 x 2 s are left,
    not 7 x 14/3 s."""
    p = _progress.Progress("x", stream=io.StringIO())
    assert p._eta(10.0, 1, 10) == pytest.approx(9 * 10.0)        # only the first: its own rate
    assert p._eta(14.0, 3, 10) == pytest.approx(7 * 2.0)
    assert p._eta(15.0, 3.5, 10) == pytest.approx(6.5 * 2.0)     # half-way through the fourth


def test_size_bar_moves_within_the_case(in_repo, run_main, monkeypatch, recorded):
    """The sizing's fraction is reported after each start and diagnosis: values strictly between
    0 and 1 come first, never decrease, and the last call names the case with its status."""
    monkeypatch.setenv("SIZER_PROGRESS", "1")
    rc, out, err = run_main(FAST_SIZE)
    assert rc == 3, err                                  # NSA-2HPT cannot go below the band
    calls = [c for c in recorded if c[0] == "sizing"]
    fractions = [c[1] for c in calls[:-1]]
    assert len([f for f in fractions if 0 < f < 1]) >= 3
    assert fractions == sorted(fractions)
    assert calls[-1][1:] == (1, 1, "NSA-2HPT under 'windmill_below': infeasible")


def test_size_with_stderr_redirected_prints_one_line(in_repo, run_main, monkeypatch):
    monkeypatch.setenv("SIZER_PROGRESS", "lines")
    rc, out, err = run_main(FAST_SIZE + ["--json"])
    assert rc == 3
    lines = _lines(err, "sizing")
    assert [(x["done"], x["total"], x["item"]) for x in lines] == [("1", "1", "NSA-2HPT under 'windmill_below': "
                                                                    "infeasible")]
    assert "sizing" not in out


def test_quiet_prints_no_progress(in_repo, run_main, monkeypatch):
    monkeypatch.setenv("SIZER_PROGRESS", "lines")
    rc, out, err = run_main(FAST_SIZE + ["--json", "--quiet"])
    assert rc == 3 and err == ""


def test_trade_in_two_processes_reports_within_cases_and_a_line_per_case(in_repo, run_main, monkeypatch,
                                                                          recorded, tmp_path):
    """The two cases run in two worker processes: their sizings' steps reach the parent while
    they run (fractional progress before the first case is done), and each finished case gets its
    line, named once, with its status."""
    monkeypatch.setenv("SIZER_PROGRESS", "lines")
    rc, out, err = run_main(TWO_CASES + ["-o", str(tmp_path / "t.xlsx"), "--json"])
    assert rc == 0, err
    calls = [c for c in recorded if c[0] == "trade study"]
    first_done = next(i for i, c in enumerate(calls) if c[3] is not None)
    assert any(0 < c[1] < 1 for c in calls[:first_done])
    lines = _lines(err, "trade study")
    assert sorted(x["item"] for x in lines) == ["NSA-1HPT under 'windmill_below': optimal",
                                                "NSA-2HPT under 'windmill_below': infeasible"]
    assert [x["done"] for x in lines] == ["1", "2"] and all(x["total"] == "2" for x in lines)


def test_whatif_prints_a_line_per_point(in_repo, run_main, monkeypatch):
    monkeypatch.setenv("SIZER_PROGRESS", "lines")
    rc, out, err = run_main(["whatif", "architectures/nsa_1hpt.toml", "-c", "tests/data/reduced_sets/baseline.toml",
                             "--model", "reduced", "--vary", "limits.mount_rear_N=1.5e5:2e5:3", "--json"])
    assert rc == 0, err
    lines = _lines(err, "what-if")
    assert [x["item"].split(":")[0] for x in lines] == [f"limits.mount_rear_N = {v:g}" for v in (1.5e5, 1.75e5, 2e5)]
    assert [x["done"] for x in lines] == ["1", "2", "3"]


def test_cli_progress_is_the_one_class():
    assert cli.Progress is _progress.Progress
