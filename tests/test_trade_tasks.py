"""How `sizer trade` spreads its work (issue 17, the speed of the default trade): which cases share
a task, that a case sized on another case's NLPs gives the same answer, and that the workbook
drawn from the figures the worker processes made equals the one drawn at the end.

References: the same computation done the other way in the same test (a fresh NLP cache, the
workbook's own drawing and Campbell solves); every number must be equal exactly (rel 0), the
run's timings aside, since the change is only where and when the work runs.
"""

from __future__ import annotations

import io

import openpyxl

from sizer.architecture import load_architecture
from sizer.constraints import load_constraints
from sizer.sizing import ProblemCache, size
from sizer.studies import default_inputs
from sizer.studies.trade import bundles, trade_study


def _defaults(root):
    layouts, sets = default_inputs(root)
    archs = [load_architecture(p) for p in layouts]
    return [(a, c) for c in (load_constraints(p) for p in sets) for a in archs]


def test_bundles_put_same_structure_cases_of_a_layout_together(repo_root):
    pairs = _defaults(repo_root)
    tasks = bundles(pairs, "fe")
    named = [[(pairs[k][0].name, pairs[k][1].name) for k in t] for t in tasks]
    # every case exactly once
    assert sorted(k for t in tasks for k in t) == list(range(len(pairs)))
    # baseline and windmill_below differ in the windmill side and a bound only: one NLP structure
    assert [("NSA-1HPT", "baseline"), ("NSA-1HPT", "windmill_below")] in named
    assert [("NSA-2HPT", "baseline"), ("NSA-2HPT", "windmill_below")] in named
    # another objective, or transient limits, is another NLP: a task of its own
    assert [("NSA-1HPT", "min_shaft_mass")] in named and [("NSA-1HPT", "transient")] in named
    # the sets with transient limits (the longest cases) first
    assert {n[0][1] for n in named[:2]} == {"transient"}
    # the reduced model: one case a task
    reduced = bundles(pairs, "reduced")
    assert all(len(t) == 1 for t in reduced) and sorted(t[0] for t in reduced) == list(range(len(pairs)))


def _without_timings(obj):
    if isinstance(obj, dict):
        return {k: _without_timings(v) for k, v in obj.items()
                if k not in ("wall_time_s", "solve_wall_time_s", "timings", "total_s")}
    if isinstance(obj, list):
        return [_without_timings(v) for v in obj]
    return obj


def test_a_case_on_another_cases_nlps_gives_the_same_answer(repo_root):
    """NSA-2HPT under windmill_below sized after baseline on one cache (as a trade task does)
    equals it sized on a fresh cache, number for number."""
    arch = load_architecture(repo_root / "architectures" / "nsa_2hpt.toml")
    baseline = load_constraints(repo_root / "constraints" / "baseline.toml")
    below = load_constraints(repo_root / "constraints" / "windmill_below.toml")
    shared = ProblemCache()
    size(arch, baseline, cache=shared)
    built = len(shared.fe._nlps)
    after = size(arch, below, cache=shared)
    assert len(shared.fe._nlps) == built          # every NLP it needed was baseline's
    fresh = size(arch, below, cache=ProblemCache())
    assert _without_timings(after.to_dict()) == _without_timings(fresh.to_dict())


def _cells(path):
    wb = openpyxl.load_workbook(path)
    out = {}
    for ws in wb.worksheets:
        out[ws.title] = {c.coordinate: (c.value, c.number_format) for row in ws.iter_rows() for c in row
                         if c.value is not None}
        out[ws.title, "images"] = [(i.anchor._from.row, i.width, i.height) for i in ws._images]
        out[ws.title, "charts"] = len(ws._charts)
    return out


def test_workbook_from_the_workers_figures_equals_the_one_drawn_at_the_end(repo_root, tmp_path):
    from sizer.reports.excel.trade import case_figures, write_trade_workbook

    arch = load_architecture(repo_root / "architectures" / "nsa_2hpt.toml")
    cons = load_constraints(repo_root / "constraints" / "baseline.toml")
    study = trade_study([arch], [cons], workers=1, compare_reduced=False, case_extras=case_figures)
    made = study.extras[("NSA-2HPT", "baseline")]
    assert made["rotor_png"].startswith(b"\x89PNG") and made["campbell"] is not None
    write_trade_workbook(study, tmp_path / "made.xlsx")
    extras, study.extras = study.extras, {}
    write_trade_workbook(study, tmp_path / "drawn.xlsx")
    assert _cells(tmp_path / "made.xlsx") == _cells(tmp_path / "drawn.xlsx")
    # the Design sheet holds the worker's drawing
    image = openpyxl.load_workbook(tmp_path / "made.xlsx")["Design"]._images[0]
    data = image._data() if callable(getattr(image, "_data", None)) else image.ref.getvalue()
    from PIL import Image

    assert Image.open(io.BytesIO(data)).size == Image.open(io.BytesIO(extras[("NSA-2HPT", "baseline")]
                                                                      ["rotor_png"])).size


def test_a_task_starts_from_fresh_nlps_whatever_its_process_ran_before(repo_root, tmp_path):
    """A worker process runs whichever tasks timing gives it: a task's answer must not depend on them.
    The reduced model's infeasible case (front-bearing limit 1e-3 N) sized after another case in the
    same process gives exactly `sizer size`'s diagnosis (it came out two ways when the process kept its
    NLP cache across tasks)."""
    import re
    from pathlib import Path

    from sizer.studies.trade import _worker

    text = Path(repo_root / "tests/data/reduced_sets/baseline.toml").read_text(encoding="utf-8")
    path = tmp_path / "impossible.toml"
    path.write_text(re.sub(r"(?m)^bearing_front_N = .*$", "bearing_front_N = 1e-3", text), encoding="utf-8")
    arch = load_architecture(repo_root / "architectures/nsa_1hpt.toml")
    base, impossible = load_constraints(repo_root / "tests/data/reduced_sets/baseline.toml"), load_constraints(path)
    alone = size(arch, impossible, starts=4, model="reduced")
    _worker(([(arch, base)], 4, "reduced", False, [0], None))            # the process's earlier task
    [(after, _, _, _)] = _worker(([(arch, impossible)], 4, "reduced", False, [1], None))
    assert alone.status == after.status == "infeasible"
    assert after.diagnosis == alone.diagnosis


def test_an_interrupt_inside_a_gc_callback_is_delivered_again():
    """Python ignores an exception raised in a garbage-collection callback (Dask's, distributed/gc.py):
    the handler recognises that frame and re-delivers the interrupt instead of losing it."""
    import sys

    from sizer._interrupt import _in_gc_callback

    ns: dict = {}
    exec(compile("import sys\nframe = sys._getframe()", "/venv/site-packages/distributed/gc.py", "exec"), ns)
    assert _in_gc_callback(ns["frame"])
    assert not _in_gc_callback(sys._getframe())
