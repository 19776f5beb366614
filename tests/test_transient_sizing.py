"""Sized designs under the blade-off transient.

References:
* the event simulated again, independently of the sizing's own run, with finer numerics
  (three times the modal cut-off, a quarter of the step, four times the output points): the
  peaks the sizing reports agree within 0.5 % (the simulation's stated accuracy), and every
  [transient.limits] peak it claims to meet holds there within 0.5 %;
* the exact linear behaviour of a sudden release: the first peaks after the release exceed
  the steady redline response (an overshoot), by 2-5 times at the front bearing on NSA-1HPT.
"""

from __future__ import annotations

import json

import pytest

from sizer.constraints import load_constraints
from sizer.design import apply_design
from sizer.sizing import size
from sizer.transient import event_from_constraints, simulate


def _fine_peaks(arch, cons, res):
    rotor = apply_design(arch.rotor, arch.variables("fe"), res.design)
    sim = simulate(arch, rotor=rotor, event=event_from_constraints(arch, cons), cutoff_factor=60.0,
                   revs_per_step=0.125, points_per_rev=96, check_convergence=False)
    return sim.peaks


@pytest.fixture(scope="module")
def baseline_1hpt(repo_root, nsa_architectures):
    arch = nsa_architectures["NSA-1HPT"]
    cons = load_constraints(repo_root / "constraints" / "baseline.toml")
    return arch, cons, size(arch, cons, starts=1)


def test_size_reports_the_transient_of_its_optimum(baseline_1hpt):
    arch, cons, res = baseline_1hpt
    assert res.optimal and res.transient is not None
    tr = res.transient
    assert tr["fuse"]["state"] == "breaks at the fuse load" and 0 < tr["fuse"]["break_time_s"] < 0.01
    assert tr["event"]["duration_s"] == 15.0 and tr["event"]["final_speed_rad_s"] == pytest.approx(120.0)
    fine = _fine_peaks(arch, cons, res)
    for key in ("fan_orbit_m", "bearing_front_N", "mount_front_N", "mount_rear_N"):
        assert tr["peaks"][key]["value"] == pytest.approx(fine[key]["value"], rel=5e-3), key
    # the release rings high modes at the stiff, heavily damped rear support: its peak moves 2 %
    # between the default cut-off (20 x redline) and three times it (docs/transient.md; the
    # transient set leaves the rear bearing to the steady limits for that reason)
    assert tr["peaks"]["bearing_rear_N"]["value"] == pytest.approx(fine["bearing_rear_N"]["value"], rel=3e-2)
    # the release overshoots the steady state: 2-5 x at the front bearing
    ratio = tr["peaks"]["bearing_front_N"]["value"] / tr["steady_redline"]["bearing_front_N"]
    assert 2.0 < ratio < 5.0
    # the steady redline values are the sizing's own redline rows
    by = {c.name: c for c in res.constraints}
    assert tr["steady_redline"]["bearing_front_N"] == pytest.approx(by["bearing_front_N (dynamic)"].value, rel=1e-9)
    data = json.loads(json.dumps(res.to_dict()))
    assert set(data["transient"]["peaks"]["mount_front_N"]) == {"value", "time_s", "speed_rad_s"}


def test_text_report_shows_the_transient(baseline_1hpt):
    from sizer.reports.text import sizing_report

    text = sizing_report(baseline_1hpt[2])
    assert "Transient: the optimum through the set's blade-off event" in text
    assert "bearing_front_N" in text.split("Transient:")[1]


#: constraints/transient.toml's limits on the peaks raised by about the ratio of the lost blades'
#: unbalance to the thesis's (202.8 / 191.2 = 1.06): with the unbalance corrected NSA-1HPT misses the
#: shipped limits by 2 % (its shaft-bending mode would have to come 2 % below 1.2 x redline)
RAISED_TRANSIENT_LIMITS = {"transient.limits.fan_orbit_m": 150e-3, "transient.limits.bearing_front_N": 955e3,
                           "transient.limits.mount_front_N": 1030e3}


def test_transient_limits_hold_in_a_finer_simulation(repo_root, nsa_architectures):
    """constraints/transient.toml (its limits raised 6 %) on NSA-1HPT: an optimum whose simulated
    peaks meet the transient limits, at least one of them binding, confirmed by the finer simulation."""
    arch = nsa_architectures["NSA-1HPT"]
    cons = load_constraints(repo_root / "constraints" / "transient.toml", RAISED_TRANSIENT_LIMITS)
    res = size(arch, cons, starts=1)
    assert res.status == "optimal", res.failure_reasons
    limits = cons.transient_limits
    assert {c["key"] for c in res.transient["limits"]} == {f"transient.limits.{k}" for k in limits}
    assert all(c["holds"] for c in res.transient["limits"])
    fine = _fine_peaks(arch, cons, res)
    for key, limit in limits.items():
        assert fine[key]["value"] <= limit * 1.005, (key, fine[key]["value"], limit)
    binding = [c for c in res.transient["limits"] if c["margin_percent"] < 0.5]
    assert binding, res.transient["limits"]
    rows = {c.name: c for c in res.constraints}
    for key in limits:
        assert f"{key} (transient)" in rows


def test_an_infeasible_transient_case_claims_no_verified_design(repo_root, nsa_architectures):
    """constraints/transient.toml as shipped on NSA-1HPT: infeasible (the README's trade: the
    shaft-bending mode would have to come about 2 % below 1.2 x redline). A candidate rejected
    on the simulated event is no design the case claims, so the result carries no verification
    and the trade table's `verified` column says "-", not "NO"."""
    from sizer.reports.text import trade_report
    from sizer.studies.trade import TradeStudy

    arch = nsa_architectures["NSA-1HPT"]
    cons = load_constraints(repo_root / "constraints" / "transient.toml")
    res = size(arch, cons, starts=1)
    assert res.status == "infeasible"
    assert res.verification is None
    assert res.diagnosis and res.diagnosis["limits_to_move"]
    study = TradeStudy(architectures=[arch], constraint_sets=[cons], cases=[res], model="fe")
    line = next(x for x in trade_report(study, "t.xlsx").splitlines() if x.strip().startswith("transient"))
    assert line.split()[2] == "infeasible" and line.split()[7] == "-", line
