"""Multipliers as sensitivities: d objective* / d limit against a central finite difference.

On the reduced (thesis) model, with the sets written for it (tests/data/reduced_sets):
for each physical row, the limit is moved by +-1 % through
``load_constraints(..., overrides={limit_key: ...})`` and the problem re-solved
(warm-started, same ProblemCache). Active rows: the reported multiplier equals
(f(+1 %) - f(-1 %)) / (0.02 limit) to 2 %. Inactive rows: the multiplier is 0 and
the optimum objective does not move (1e-7 relative).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from sizer import load_architecture
from sizer.constraints import load_constraints
from sizer.sizing import ProblemCache, size

ROOT = Path(__file__).resolve().parent.parent
LAYOUT_FILES = {"NSA-1HPT": ROOT / "architectures" / "nsa_1hpt.toml",
                "NSA-2HPT": ROOT / "architectures" / "nsa_2hpt.toml"}
CASES = [("NSA-1HPT", "baseline"), ("NSA-2HPT", "baseline"), ("NSA-1HPT", "min_shaft_mass"),
         ("NSA-2HPT", "min_shaft_mass"), ("NSA-2HPT", "windmill_below")]
STEP = 0.01


@pytest.fixture(scope="module")
def perturbed():
    """(engine, set) -> (nominal result, {limit_key: (limit, rows, f_plus, f_minus)})."""
    data = {}
    for engine, cset in CASES:
        arch = load_architecture(LAYOUT_FILES[engine])
        path = ROOT / "tests" / "data" / "reduced_sets" / f"{cset}.toml"  # the reduced-model sets
        cache = ProblemCache()
        nominal = size(arch, load_constraints(path), cache=cache, model="reduced")
        assert nominal.status == "optimal", (engine, cset)
        moved = {}
        for row in nominal.constraints:
            if not row.physical or row.limit_key in moved:
                continue
            rows = [c for c in nominal.constraints if c.limit_key == row.limit_key]
            objectives = []
            for sign in (+1, -1):
                cons = load_constraints(path, overrides={row.limit_key: row.limit * (1 + sign * STEP)})
                # the set really carries the moved limit
                section, key = row.limit_key.split(".")
                assert cons.data[section][key] == row.limit * (1 + sign * STEP)
                r = size(arch, cons, cache=cache, warm_start=nominal, model="reduced")
                assert r.status == "optimal", (engine, cset, row.limit_key, sign)
                objectives.append(r.objective_value)
            moved[row.limit_key] = (row.limit, rows, objectives[0], objectives[1])
        data[engine, cset] = (nominal, moved)
    return data


@pytest.mark.parametrize("engine,cset", CASES, ids=[f"{e}-{s}" for e, s in CASES])
def test_active_multipliers_match_finite_differences(engine, cset, perturbed):
    nominal, moved = perturbed[engine, cset]
    n_active = 0
    for key, (limit, rows, f_plus, f_minus) in moved.items():
        active = [c for c in rows if c.active]
        if not active:
            continue
        n_active += 1
        fd = (f_plus - f_minus) / (2 * STEP * limit)
        total = sum(c.multiplier for c in rows)  # one limit may bound several rows (load cases)
        assert total == pytest.approx(fd, rel=0.02), (key, total, fd)
        # sign: loosening an upper limit (or lowering a lower one) cannot make the optimum worse
        if rows[0].kind == "lower":
            assert total >= 0, key
        else:
            assert total <= 0, key
        assert fd != 0, key
    assert n_active >= 1


@pytest.mark.parametrize("engine,cset", CASES, ids=[f"{e}-{s}" for e, s in CASES])
def test_inactive_multipliers_zero_and_objective_unchanged(engine, cset, perturbed):
    nominal, moved = perturbed[engine, cset]
    f0 = nominal.objective_value
    n_inactive = 0
    for key, (limit, rows, f_plus, f_minus) in moved.items():
        if any(c.active for c in rows):
            continue
        n_inactive += 1
        assert all(c.multiplier == 0.0 for c in rows), key
        # slack by more than the 1 % move, so the row stays inactive
        assert all(c.margin_percent > 100 * STEP for c in rows), key
        assert f_plus == pytest.approx(f0, rel=1e-7), key
        assert f_minus == pytest.approx(f0, rel=1e-7), key
    assert n_inactive >= 1


def test_windmill_separation_multiplier_is_per_unit_fraction(perturbed):
    """windmill_separation is a fraction (0.15): its multiplier is N per unit of fraction."""
    nominal, moved = perturbed["NSA-2HPT", "windmill_below"]
    limit, rows, f_plus, f_minus = moved["critical_speed.windmill_separation"]
    assert limit == 0.15
    (row,) = rows
    assert row.active and row.unit == "-"
    assert row.value == pytest.approx(0.15, rel=1e-6)
    # 1 % of 0.15 is 0.0015: the objective change per 0.0015 of separation, by central difference
    assert row.multiplier * 0.0015 == pytest.approx((f_plus - f_minus) / 2, rel=0.02)
