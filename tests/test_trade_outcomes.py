"""A trade study whose cases do not all end optimal: its exit code, its closing line, and a
Summary sheet that says why each case has no optimum.

Two studies, each read back from its workbook and compared with its own ``--json``:

* the reduced model (quick) on both NSA layouts under two sets: the reduced-model baseline
  (tests/data/reduced_sets/baseline.toml) and the same set with a front-bearing limit of 1 mN
  (``limits.bearing_front_N = 1e-3``, which no design meets: the front bearing carries the
  unbalance). NSA-2HPT's answers are made to fail the numpy re-check and the elastic problem is
  given nothing, as ``tests/test_bad_input.py::test_rejected_answer_says_why`` does, so the
  study holds an optimal, an infeasible and a failed case;
* the FE rotor on the quick start's infeasible case, NSA-2HPT under constraints/windmill_below.toml.

A study that ran every case is a successful study: exit 0, whatever the cases' statuses.
"""

from __future__ import annotations

import contextlib
import io
import json
import re
from pathlib import Path

import openpyxl
import pytest

from sizer import cli

LAYOUTS = ["architectures/nsa_1hpt.toml", "architectures/nsa_2hpt.toml"]
REDUCED_BASE = "tests/data/reduced_sets/baseline.toml"
#: display unit -> factor to SI (written out here, independent of sizer.units)
TO_SI = {"kN": 1e3, "mm": 1e-3, "mrad": 1e-3, "MPa": 1e6, "MN/m": 1e6, "kg": 1.0, "-": 1.0, "rad/s": 1.0}


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    return rc, out.getvalue(), err.getvalue()


def _impossible_set(folder):
    text = Path(REDUCED_BASE).read_text(encoding="utf-8")
    text = re.sub(r"(?m)^name = .*$", 'name = "no_front_bearing_load"', text)
    assert re.search(r"(?m)^bearing_front_N = ", text), "the reduced baseline set has a front-bearing limit"
    path = folder / "no_front_bearing_load.toml"
    path.write_text(re.sub(r"(?m)^bearing_front_N = .*$", "bearing_front_N = 1e-3", text), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def mixed(tmp_path_factory):
    """The reduced study with one optimal, one infeasible and one failed case at least: --json
    and text runs of the same study (the NSA-2HPT answers rejected in this process and in the
    study's forked worker alike)."""
    from sizer.sizing import solve

    folder = tmp_path_factory.mktemp("mixed")
    impossible = _impossible_set(folder)
    real_verified, real_elastic = solve._verified, solve.ReducedBranchRun.elastic

    def verified(nlp, architecture, *args, **kwargs):
        ok, rows, design, objective = real_verified(nlp, architecture, *args, **kwargs)
        return (ok and architecture.name != "NSA-2HPT"), rows, design, objective

    def elastic(run, seeds):
        return (None, []) if run.architecture.name == "NSA-2HPT" else real_elastic(run, seeds)

    mp = pytest.MonkeyPatch()
    mp.setattr(solve, "_verified", verified)
    mp.setattr(solve.ReducedBranchRun, "elastic", elastic)
    argv = ["trade", *LAYOUTS, "-c", REDUCED_BASE, "-c", str(impossible), "--model", "reduced"]
    try:
        runs = {}
        for kind, extra in (("json", ["--json"]), ("text", [])):
            book = folder / f"{kind}.xlsx"
            runs[kind] = (*_run(argv + ["-o", str(book)] + extra), book)
    finally:
        mp.undo()
    rc, out, err, book = runs["json"]
    return {"rc": rc, "json": json.loads(out), "stderr": err, "book": book,
            "text_rc": runs["text"][0], "text": runs["text"][1], "text_stderr": runs["text"][2]}


def _statuses(data):
    return {(c["architecture"], c["constraint_set"]): c["status"] for c in data["cases"]}


def _expected_outcome(data):
    """The closing line, from the JSON's statuses: counts and, for the cases without an optimum,
    their names."""
    cases = data["cases"]
    parts = []
    for status in ("optimal", "infeasible", "failed"):
        these = [c for c in cases if c["status"] == status]
        names = ", ".join(f"{c['architecture']} under {c['constraint_set']}" for c in these)
        parts.append(f"{len(these)} {status}" + (f" ({names})" if names and status != "optimal" else ""))
    return f"{len(cases)} cases ran: " + ", ".join(parts)


def test_the_study_holds_every_kind_of_case(mixed):
    assert set(_statuses(mixed["json"]).values()) == {"optimal", "infeasible", "failed"}, _statuses(mixed["json"])


def test_a_study_that_ran_every_case_exits_0(mixed):
    assert mixed["rc"] == 0 and mixed["text_rc"] == 0, mixed["stderr"] + mixed["text_stderr"]
    assert "Traceback" not in mixed["stderr"] + mixed["text_stderr"]


def test_the_closing_line_counts_and_names_the_cases(mixed):
    want = _expected_outcome(mixed["json"])
    last = mixed["text"].rstrip("\n").splitlines()[-1]
    assert last.startswith(want + "; "), (last, want)
    assert "limits to move" in last and "reasons" in last
    # with --json, stdout holds the JSON alone and the closing line goes to stderr
    assert mixed["stderr"].rstrip("\n").splitlines()[-1] == last


# ----------------------------------------------------------------------------- the Summary sheet
NO_OPTIMUM = "Why there is no optimum (as sizer size reports it)"


def _sheet(book):
    """(rows {(group, label): [cell per case]}, {label: row number}, the status row's cells, header row)."""
    ws = openpyxl.load_workbook(book)["Summary"]
    layout_row = next(r for r in range(1, 40) if ws.cell(row=r, column=1).value == "layout")
    assert ws.cell(row=layout_row + 1, column=1).value == "status"
    cases = range(3, ws.max_column + 1)
    status = [ws.cell(row=layout_row + 1, column=c) for c in cases]
    rows, where, group = {}, {}, None
    for r in range(layout_row + 2, ws.max_row + 1):
        label = ws.cell(row=r, column=1).value
        values = [ws.cell(row=r, column=c).value for c in cases]
        if label is None:
            continue
        if ws.cell(row=r, column=2).value is None and all(v is None for v in values):
            group = label
            where[label] = r
            continue
        rows[(group, label)] = values
    return rows, where, status, layout_row


def _numbers(text):
    return [float(x.replace(",", "")) for x in re.findall(r"[-+]?\d[\d,]*\.?\d*(?:e[-+]?\d+)?", text)]


def _check_summary(book, data, size_reports=None):
    """The Summary of ``book`` against the study's --json ``data``: the status of every case in its
    header, and in the column of a case without an optimum why (each limit to move with its value
    and the value it needs, the limits in conflict, or the failure reasons); ``size_reports`` maps
    a case to `sizer size`'s text report of it, whose diagnosis lines the cell must repeat."""
    rows, where, status, layout_row = _sheet(book)
    cases = data["cases"]
    assert [c.value for c in status] == [c["status"] for c in cases]
    for cell, case in zip(status, cases):
        red = str(cell.fill.fgColor.rgb).endswith("FFC7CE")
        assert red == (case["status"] != "optimal"), (case["architecture"], case["constraint_set"])
    # the group sits right under the objective, not a hundred rows down
    assert where[NO_OPTIMUM] < where[next(g for g in where if g != "Objective" and g != NO_OPTIMUM)]
    assert where[NO_OPTIMUM] - layout_row < 12
    moves = rows[(NO_OPTIMUM, "limits to move: limit -> the value it needs [constraint]")]
    conflict = rows[(NO_OPTIMUM, "in conflict, and how it was judged")]
    violation = rows[(NO_OPTIMUM, "least total violation of the limits, summed (infeasible)")]
    reasons = rows[(NO_OPTIMUM, "why not optimal (failed)")]
    checked = 0
    for j, case in enumerate(cases):
        where_ = (case["architecture"], case["constraint_set"])
        if case["status"] == "optimal":
            assert moves[j] == conflict[j] == reasons[j] == "-" and violation[j] is None, where_
            continue
        if case["status"] == "failed":
            assert reasons[j] == "\n".join(case["failure_reasons"]) and case["failure_reasons"], where_
            assert moves[j] == "-", where_
            checked += 1
            continue
        d = case["diagnosis"]
        assert violation[j] == pytest.approx(100 * d["total_relative_violation"], rel=1e-12), where_
        lines = moves[j].split("\n")
        assert len(lines) == len(d["limits_to_move"]) >= 1, where_
        for line, mv in zip(lines, d["limits_to_move"]):
            assert line.startswith(mv["limit_key"] + " ") and line.endswith(f"[{mv['constraint']}]"), line
            unit = line.split("->")[1].split()[1]
            f = TO_SI[unit]
            # the key may hold brackets itself (exclusion_bands_fraction_of_redline[0][1])
            current, needed = _numbers(line[len(mv["limit_key"]):line.rindex("[")])[:2]
            for shown, si in ((current, mv["limit"]), (needed, mv["required_limit"])):
                assert shown * f == pytest.approx(si, rel=5e-4, abs=5e-4 * f), (line, si)     # 4 figures shown
        for name in d["binding_at_closest_design"]:
            assert name in conflict[j], (where_, name)
        if size_reports and where_ in size_reports:
            report = " ".join(size_reports[where_].split())
            for line in lines + conflict[j].split("\n"):
                assert " ".join(line.split()) in report, line
        checked += 1
    assert checked >= 1


def test_summary_says_why_each_case_has_no_optimum(mixed, tmp_path):
    """Reduced model: the infeasible cases' diagnosis and the failed case's reasons, as `sizer size`
    prints them (its text report of the same infeasible case holds the very lines)."""
    data = mixed["json"]
    infeasible = next(c for c in data["cases"] if c["status"] == "infeasible" and c["architecture"] == "NSA-1HPT")
    layout = LAYOUTS[0]
    rc, report, err = _run(["size", layout, "-c", str(_impossible_set(tmp_path)), "--model", "reduced"])
    assert rc == 3, err
    _check_summary(mixed["book"], data, {(infeasible["architecture"], infeasible["constraint_set"]): report})


@pytest.fixture(scope="module")
def fe_infeasible(tmp_path_factory):
    """The quick start's case that has no optimum on the FE rotor: NSA-2HPT under windmill_below."""
    book = tmp_path_factory.mktemp("fe_infeasible") / "trade.xlsx"
    rc, out, err = _run(["trade", "architectures/nsa_2hpt.toml", "-c", "constraints/windmill_below.toml",
                         "--no-reduced", "-o", str(book), "--json"])
    return {"rc": rc, "json": json.loads(out), "stderr": err, "book": book}


def test_fe_summary_shows_the_diagnosis_of_an_infeasible_case(fe_infeasible):
    data = fe_infeasible["json"]
    assert fe_infeasible["rc"] == 0, fe_infeasible["stderr"]
    assert [c["status"] for c in data["cases"]] == ["infeasible"]
    assert fe_infeasible["stderr"].rstrip("\n").splitlines()[-1].startswith(
        "1 case ran: 0 optimal, 1 infeasible (NSA-2HPT under windmill_below), 0 failed; ")
    _check_summary(fe_infeasible["book"], data)
