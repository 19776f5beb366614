"""The blade-off event in time (sizer.transient): against exact solutions, conservation,
convergence and the crossing of a critical speed.

Reference: the ROSS model of the two NSA layouts (Timoshenko shaft, 16 + 8 elements,
viscous c = 5e4 N s/m at both bearings). A sudden release at constant 448.9336 rad/s with the
rotor centred and at rest before t = 0, solved exactly (linear) over 0-0.5 s: peak front spring
force k |x| 974.9 kN (1HPT) and 1450.0 kN (2HPT), peak rear 193.6 / 267.6 kN, peak fan orbit
134.0 / 118.9 mm.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from sizer.model.fe import response as fe_response
from sizer.model.fe.rotor import assemble
from sizer.transient import event_from_constraints, simulate
from sizer.transient.event import SpeedProfile, TransientEvent
from sizer.transient.simulation import steady_state, with_damping

REDLINE = 448.9336
#: the reference was computed with the thesis's unbalance (eq. 103 over the total fan mass, see
#: test_fan_properties): the release is compared on that unbalance
ROSS_RELEASE = {"NSA-1HPT": {"front_kN": 974.9, "rear_kN": 193.6, "orbit_mm": 134.0},
                "NSA-2HPT": {"front_kN": 1450.0, "rear_kN": 267.6, "orbit_mm": 118.9}}


def _constant(duration):
    return TransientEvent(SpeedProfile("constant", REDLINE, REDLINE), duration, 0.0, fuse=False)


@pytest.mark.parametrize("engine", ["NSA-1HPT", "NSA-2HPT"])
def test_sudden_release_matches_the_exact_linear_solution(nsa_architectures, engine):
    """Peaks over 0-0.5 s at constant redline speed within 0.2 % of ROSS's exact solution
    (the spring force is k |x|; the orbit the fan's |r|). The release rings high modes at the
    rear bearing: with the default cut-off (20 x redline) its peak is 0.7 % high on NSA-2HPT,
    with 80 x redline (18 modes) 0.03 %."""
    arch = nsa_architectures[engine]
    rotor = replace(with_damping(arch.rotor, 5e4), eccentricity_m=arch.fan.thesis_eccentricity_m)
    sim = simulate(arch, rotor=rotor, event=_constant(0.5), cutoff_factor=80, points_per_rev=96,
                   check_convergence=False)
    ref = ROSS_RELEASE[engine]
    k = {b.name: b.stiffness_N_per_m for b in rotor.bearings}
    front = k["front"] * np.max(sim.history["bearing_front_deflection_m"]) / 1e3
    rear = k["rear"] * np.max(sim.history["bearing_rear_deflection_m"]) / 1e3
    assert front == pytest.approx(ref["front_kN"], rel=2e-3)
    assert rear == pytest.approx(ref["rear_kN"], rel=2e-3)
    assert sim.peaks["fan_orbit_m"]["value"] * 1e3 == pytest.approx(ref["orbit_mm"], rel=2e-3)
    assert sim.fuse_state.startswith("broken from the start")


def test_constant_speed_settles_onto_the_damped_steady_response(nsa_architectures):
    """Heavily damped (5e5 N s/m at both bearings, forward 1 decays as exp(-t / 0.8 s)): after
    12 s at redline every output is the damped steady-state amplitude to 1e-4. The blade is
    released over 2 s (a smooth ramp): a step rings the backward mode at -59 rad/s, whose damping
    ratio is only 0.003 (the fan tilts, the bearings hardly move), and would need about 60 s."""
    arch = nsa_architectures["NSA-1HPT"]
    rotor = with_damping(arch.rotor, 5e5)
    event = TransientEvent(SpeedProfile("constant", REDLINE, REDLINE), 12.0, 2.0, fuse=False)
    sim = simulate(arch, rotor=rotor, event=event, check_convergence=False)
    steady = steady_state(rotor, REDLINE)
    last = sim.history["t_s"] >= 11.8
    for key in ("fan_orbit_m", "bearing_front_N", "bearing_rear_N", "mount_front_N", "mount_rear_N"):
        values = sim.history[key][last]
        assert np.max(np.abs(values / steady[key] - 1.0)) < 1e-4, key


def test_undamped_free_whirl_conserves_energy(nsa_architectures):
    """No damping, no unbalance, constant spin: the gyroscopic forces do no work, so the
    kinetic + strain energy of a rotor set whirling stays constant (1e-8 over 2 s)."""
    arch = nsa_architectures["NSA-1HPT"]
    rotor = replace(with_damping(arch.rotor, 0.0), eccentricity_m=0.0)
    probe = simulate(arch, rotor=rotor, event=_constant(0.01), check_convergence=False)
    d = probe.modes
    eta0 = np.zeros(d, complex)
    eta0[0], eta0[1] = 1e-3, 5e-4j
    sim = simulate(arch, rotor=rotor, event=_constant(2.0), check_convergence=False, energy=True,
                   initial_state=(eta0, np.zeros(d, complex)))
    e = sim.energy
    assert e[0] > 0
    assert np.max(np.abs(e / e[0] - 1.0)) < 1e-8


def test_run_down_converges_with_step_and_against_cvodes(nsa_architectures):
    """A fast 4-s exponential run-down (tau = 1 s, no fuse): the exponential integrator's peaks
    (default step, half a revolution) move < 3e-4 when its step is halved, and agree with CVODES
    (rtol 1e-9, an independent variable-step integrator) on the same equations to 3e-4."""
    arch = nsa_architectures["NSA-2HPT"]
    rotor = with_damping(arch.rotor, 1e5)
    event = TransientEvent(SpeedProfile("exponential", REDLINE, 120.0, 1.0), 4.0, 0.0, fuse=False)
    # the same output grid for all three (48 points a revolution), so that only the integration differs
    base = simulate(arch, rotor=rotor, event=event, points_per_rev=48, check_convergence=False)
    half = simulate(arch, rotor=rotor, event=event, revs_per_step=0.25, points_per_rev=48, check_convergence=False)
    ode = simulate(arch, rotor=rotor, event=event, integrator="cvodes", rtol=1e-9, points_per_rev=48,
                   check_convergence=False)
    # measured: fan orbit 9e-5 (step: the steps grow where the run-down slows, outside +-25 % of a
    # critical) and 1e-5 (CVODES); the front-bearing force, which carries the damper's c x', 1.7e-4
    # and 1.2e-4 (the stiff static-shape coordinates' velocities)
    for key, rel in (("fan_orbit_m", 3e-4), ("bearing_front_N", 3e-4), ("mount_front_N", 3e-4)):
        assert half.peaks[key]["value"] == pytest.approx(base.peaks[key]["value"], rel=rel), key
        assert ode.peaks[key]["value"] == pytest.approx(half.peaks[key]["value"], rel=rel), key


def test_slow_crossing_approaches_the_damped_steady_peak_and_a_fast_one_stays_below(nsa_architectures):
    """NSA-2HPT (post-fuse forward 1 at 175.7 rad/s, c = 2e5 N s/m: zeta about 0.011) run down
    linearly from 260 to 120 rad/s: over 200 s the crossing peak of the fan orbit is within 3 %
    of the damped steady-state peak (the resonance curve's maximum); over 2 s it is well below."""
    arch = nsa_architectures["NSA-2HPT"]
    rotor = with_damping(arch.rotor, 2e5)
    mats = assemble(rotor)
    speeds = np.linspace(160.0, 195.0, 3501)
    steady_peak = max(abs(fe_response.solve_response(rotor, mats, w)[mats.fan_dof]) for w in speeds)

    def crossing_peak(seconds):
        table = SpeedProfile("table", 260.0, 120.0, table_t_s=(0.0, seconds), table_speed_rad_s=(260.0, 120.0))
        sim = simulate(arch, rotor=rotor, event=TransientEvent(table, seconds, 0.0, fuse=False),
                       check_convergence=False)
        (crossing,) = sim.crossing_peaks
        assert crossing["critical_rad_s"] == pytest.approx(175.68, rel=2e-3)
        return crossing["peaks"]["fan_orbit_m"]["value"]

    slow, fast = crossing_peak(200.0), crossing_peak(2.0)
    assert slow == pytest.approx(steady_peak, rel=0.03)
    assert slow <= steady_peak * 1.005            # a transient through resonance does not overshoot it
    assert fast < 0.6 * steady_peak


def test_event_from_the_layout_and_the_fuse_breaking(nsa_architectures):
    """The default event: intact front support until its load passes the fuse rating, then the
    post-fuse stiffness; the speed runs down from redline towards the windmill speed."""
    arch = nsa_architectures["NSA-1HPT"]
    event = event_from_constraints(arch, None, duration_s=1.0)
    assert event.profile.kind == "exponential" and event.profile.initial_rad_s == pytest.approx(REDLINE)
    assert event.profile.final_rad_s == pytest.approx(arch.windmill_speed_rad_s)
    sim = simulate(arch, rotor=with_damping(arch.rotor, 5e4), event=event, check_convergence=False)
    assert sim.fuse_state == "breaks at the fuse load"
    front = next(b for b in arch.rotor.bearings if b.name == "front")
    t_break = sim.fuse_break_time_s
    assert 0.0 < t_break < 0.05
    before = sim.history["t_s"] < t_break
    # before the break the intact support carries less than the rating
    load_before = front.intact_stiffness_N_per_m * sim.history["bearing_front_deflection_m"][before]
    assert np.max(load_before) < front.fuse_load_N * 1.01


# ------------------------------------------------------------------------------ CLI
def test_transient_cli_json_contract(repo_root, in_repo, run_main, tmp_path):
    out = tmp_path / "t.xlsx"
    code, text, err = run_main(["transient", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml",
                                "--duration", "2", "--no-check", "--json", "-o", str(out)])
    assert code == 0, err
    data = json.loads(text)
    for key in ("bearing_front_N", "bearing_rear_N", "mount_front_N", "mount_rear_N", "fan_orbit_m"):
        assert set(data["peaks"][key]) == {"value", "time_s", "speed_rad_s"}
        assert key in data["steady_redline"]
        assert data["peaks"][key]["value"] >= 0.0
    assert len(data["history"]["t_s"]) <= 402
    assert data["history"]["t_s"][0] == 0.0
    from openpyxl import load_workbook

    wb = load_workbook(out)
    assert "Transient" in wb.sheetnames
    # the peaks by readable name, with the key beside it, in the unit of the unit column
    ws = wb["Transient"]
    names = {"bearing_front_N": ("front bearing force", "kN", 1e3), "bearing_rear_N": ("rear bearing force", "kN", 1e3),
             "mount_front_N": ("front mount load", "kN", 1e3), "mount_rear_N": ("rear mount load", "kN", 1e3),
             "fan_orbit_m": ("fan orbit |r|", "mm", 1e-3)}
    rows = {ws.cell(row=r, column=2).value: r for r in range(5, 5 + len(data["peaks"]))}
    for key, (name, unit, to_si) in names.items():
        r = rows[key]
        assert ws.cell(row=r, column=1).value == name and ws.cell(row=r, column=4).value == unit
        assert ws.cell(row=r, column=3).value * to_si == pytest.approx(data["peaks"][key]["value"], rel=1e-9)
        assert ws.cell(row=r, column=3).number_format != "General"
    # two charts, each on a printed page of its own (a print range each, after the tables')
    assert len(ws._charts) == 2 and len(str(ws.print_area).split(",")) == 3


def test_transient_plot_speed_and_loads_in_their_own_colours(nsa_architectures):
    """The speed (on the twin axis) in black, dash-dot; each load in its quantity's tab10 colour, the
    front mount's purple no longer the speed's green; a bearing's spring force dashed in its colour."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import to_hex

    arch = nsa_architectures["NSA-2HPT"]
    from sizer.reports.plots import plot_transient

    fig = plot_transient(simulate(arch, event=_constant(0.05), check_convergence=False))
    try:
        ax_t = fig.axes[0]
        twin = next(ax for ax in fig.axes if ax.get_ylabel().startswith("speed"))
        (speed,) = twin.get_lines()
        assert to_hex(speed.get_color()) == "#000000" and speed.get_linestyle() == "-."
        colours = {ln.get_label(): (to_hex(ln.get_color()), ln.get_linestyle()) for ln in ax_t.get_lines()}
        tab10 = {"blue": "#1f77b4", "orange": "#ff7f0e", "green": "#2ca02c", "purple": "#9467bd", "brown": "#8c564b"}
        assert colours["front mount load"] == (tab10["purple"], "-")
        assert colours["rear mount load"] == (tab10["brown"], "-")
        assert colours["front bearing force"] == (tab10["green"], "-")
        assert colours["rear bearing force"] == (tab10["orange"], "-")
        assert colours["front bearing spring force"] == (tab10["green"], "--")
        loads = [c for label, c in colours.items() if "fuse" not in label]
        assert all(c[0] != "#000000" for c in loads)
    finally:
        plt.close(fig)


@pytest.mark.parametrize("argv, fragment", [
    (["--duration", "-1"], "--duration"),
    (["--design", "no_such.json"], "no_such.json"),
    (["--set", "transient.duration_s=0"], "duration_s"),
])
def test_transient_cli_bad_input(in_repo, run_main, argv, fragment):
    code, text, err = run_main(["transient", "architectures/nsa_1hpt.toml", "-c", "constraints/baseline.toml"] + argv)
    assert code == 2
    assert fragment in err and "Traceback" not in err


def _set_with_transient(tmp_path, repo_root, transient_toml: str):
    text = (repo_root / "constraints" / "baseline.toml").read_text(encoding="utf-8")
    path = tmp_path / "with_transient.toml"
    path.write_text(text + "\n" + transient_toml, encoding="utf-8")
    return path


def test_run_down_from_a_table_file(repo_root, in_repo, run_main, tmp_path):
    """A tabulated run-down (CSV next to the constraint file, header allowed): the history's
    speed follows the table linearly."""
    (tmp_path / "rundown.csv").write_text("time_s,speed_rad_s\n0,448.9336\n1,300\n2,150\n", encoding="utf-8")
    cons = _set_with_transient(tmp_path, repo_root, '[transient]\nspeed_table = "rundown.csv"\nduration_s = 2.0\n')
    code, text, err = run_main(["transient", "architectures/nsa_1hpt.toml", "-c", str(cons), "--no-check", "--json"])
    assert code == 0, err
    data = json.loads(text)
    assert data["event"]["profile"] == "table"
    t = np.array(data["history"]["t_s"])
    w = np.array(data["history"]["speed_rad_s"])
    expected = np.interp(t, [0.0, 1.0, 2.0], [448.9336, 300.0, 150.0])
    assert np.max(np.abs(w - expected)) < 1e-9 * 448.9


def test_a_bad_table_is_an_input_error(repo_root, in_repo, run_main, tmp_path):
    (tmp_path / "rundown.csv").write_text("0,448.9\n1,300\n0.5,150\n", encoding="utf-8")
    cons = _set_with_transient(tmp_path, repo_root, '[transient]\nspeed_table = "rundown.csv"\n')
    code, text, err = run_main(["transient", "architectures/nsa_1hpt.toml", "-c", str(cons)])
    assert code == 2
    assert "speed_table" in err and "increasing" in err and "Traceback" not in err


def test_an_exceeded_transient_limit_exits_3(repo_root, in_repo, run_main):
    """The undamped layout at constant redline speed rings far past constraints/transient.toml's
    front-bearing limit of 900 kN (the sudden-release peak is about 3.5 x the steady 337 kN)."""
    code, text, err = run_main(["transient", "architectures/nsa_1hpt.toml", "-c", "constraints/transient.toml",
                                "--constant-speed", "--duration", "1", "--no-check", "--json"])
    assert code == 3
    data = json.loads(text)
    assert data["fuse"]["state"].startswith("broken from the start")
    front = next(c for c in data["limits"] if c["key"].endswith("bearing_front_N"))
    assert not front["holds"] and front["peak"] > 900e3
    assert data["peaks"]["bearing_front_N"]["value"] / data["steady_redline"]["bearing_front_N"] > 3.0
