"""The coupled engine check of a sized optimum (``sizer size`` on a layout with a ``[structure]``).

The sizing stands the rotor on rigid ground; :mod:`sizer.analysis.coupled_check` then puts the
optimum (and the layout design) on its casing, mounts and pylon. Checked here:

* the ``--json`` key ``coupled_check`` carries every mount's and bearing's rigid and coupled
  values against the set's limits; the reference numbers of NSA-1HPT on its pylon under the
  baseline set (Python API, one start: the same optimum as the CLI's default four, tested);
* the coupled redline mount loads equal ``sizer analyze --design`` on the same optimum to 1e-9 (an
  independent path: the design file read back, the coupled analysis of ``analyze``);
* the check is information: exit code 0, its misses one warning line on stderr;
* a layout without a structure: ``coupled_check`` is null and the text report has no block.
"""

from __future__ import annotations

import json
import re

import pytest

from json_keys import json_keys
from sizer import load_architecture
from sizer.analysis.coupled_check import coupled_check, separation
from sizer.constraints import load_constraints
from sizer.sizing import size

ON_PYLON = "architectures/coupled/nsa_1hpt_on_pylon.toml"
DEFAULT = "architectures/nsa_1hpt.toml"
BASELINE = "constraints/baseline.toml"


@pytest.fixture(scope="module")
def sized(repo_root):
    arch = load_architecture(repo_root / ON_PYLON)
    result = size(arch, load_constraints(repo_root / BASELINE), starts=1)
    assert result.status == "optimal"
    return arch, result, coupled_check(arch, result)


@pytest.fixture(scope="module")
def cli_json(repo_root, tmp_path_factory):
    """``sizer size ON_PYLON -c baseline --json --engine rigid`` (sized on rigid ground, the CLI's default four
    starts; the coupled sizing is tests/test_coupled_sizing.py): (rc, data, stderr,
    path of the JSON file)."""
    import contextlib
    import io

    from sizer import cli

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(["size", str(repo_root / ON_PYLON), "-c", str(repo_root / BASELINE), "--json",
                       "--engine", "rigid"])
    path = tmp_path_factory.mktemp("coupled") / "optimum.json"
    path.write_text(out.getvalue(), encoding="utf-8")
    return rc, json.loads(out.getvalue()), err.getvalue(), path


def test_the_check_has_every_mount_and_bearing_against_its_limit(sized):
    _, result, check = sized
    rows = {(c.limit_key, c.load_case): c for c in result.constraints}
    opt = check["optimum"]
    assert set(opt["mounts"]) == {"front", "rear"} and set(opt["bearings"]) == {"front", "rear"}
    for group, ref in (("mounts", "free_body_N"), ("bearings", "rigid_N")):
        for name, entry in opt[group].items():
            for case, prefix in (("redline", "limits."), ("windmill", "limits.windmill.")):
                e = entry[case]
                assert set(e) >= {ref, "coupled_N", "ratio", "limit_N", "exceeds_limit"}
                row = rows[(f"{prefix}{group[:-1]}_{name}_N", "dynamic" if case == "redline" else "windmill")]
                # the rigid value is what the sizing limited (its verified row), the limit the set's
                assert e[ref] == pytest.approx(row.value, rel=1e-6)
                assert e["limit_N"] == row.limit
                assert e["ratio"] == pytest.approx(e["coupled_N"] / e[ref], rel=1e-12)
                assert e["exceeds_limit"] == (e["coupled_N"] > e["limit_N"])


def test_reference_numbers_of_nsa_1hpt_on_its_pylon(sized):
    """The numbers README "The engine around the rotor" pastes: at redline the casing is isolated
    (front mount 0.09 of the free body), in the windmill band the rear mount carries 1.69 times it;
    the bearings move by 1-2 % at redline. The coupled first forward critical rises 18.6 % to
    81.4 rad/s, inside the set's 15 % separation from the band: a miss, with the windmill fan orbit."""
    opt = sized[2]["optimum"]
    mounts, bearings = opt["mounts"], opt["bearings"]
    assert mounts["front"]["redline"]["coupled_N"] == pytest.approx(20803.0, rel=1e-4)
    assert mounts["front"]["redline"]["ratio"] == pytest.approx(0.09030, rel=1e-3)
    assert mounts["rear"]["redline"]["coupled_N"] == pytest.approx(34863.8, rel=1e-4)
    assert mounts["rear"]["windmill"]["coupled_N"] == pytest.approx(127274.0, rel=1e-4)
    assert mounts["rear"]["windmill"]["ratio"] == pytest.approx(1.6905, rel=1e-3)
    assert bearings["front"]["redline"]["ratio"] == pytest.approx(0.99110, rel=1e-4)
    assert bearings["rear"]["redline"]["ratio"] == pytest.approx(1.02000, rel=1e-4)
    assert opt["fan_orbit"]["windmill"]["coupled_m"] == pytest.approx(0.124258, rel=1e-4)
    assert opt["first_forward_critical_rad_s"] == pytest.approx(81.415, rel=1e-4)
    assert opt["first_forward_shift"] == pytest.approx(0.18571, rel=1e-3)
    assert opt["windmill_band_structural_modes"] == []
    [sep] = opt["windmill_separation"]
    assert sep["separation"] == pytest.approx(separation(81.415, (90.0, 150.0)), rel=1e-4)
    assert sep["misses_limit"]
    assert sized[2]["misses"] == ["fan orbit (windmill)",
                                  "windmill separation (forward rotor critical 81.41 rad/s)"]


def test_the_cli_reports_the_check_as_information(cli_json, sized):
    rc, data, err, _ = cli_json
    assert rc == 0 and data["status"] == "optimal"
    warnings = [line for line in err.splitlines() if "coupled engine check" in line]
    assert len(warnings) == 1 and warnings[0].startswith("sizer size: warning:")
    assert "fan orbit (windmill)" in warnings[0]
    check = data["coupled_check"]
    assert check["misses"] == sized[2]["misses"]      # one start finds the CLI's four-start optimum
    for name, entry in check["optimum"]["mounts"].items():
        assert entry["redline"]["coupled_N"] == pytest.approx(
            sized[2]["optimum"]["mounts"][name]["redline"]["coupled_N"], rel=1e-6)


def test_coupled_mount_loads_equal_analyze_design(cli_json, run_main, repo_root):
    _, data, _, path = cli_json
    rc, out, _ = run_main(["analyze", str(repo_root / ON_PYLON), "--design", str(path), "--json", "--no-warnings"])
    assert rc == 0
    analysed = json.loads(out)["structure"]
    for name, entry in data["coupled_check"]["optimum"]["mounts"].items():
        assert entry["redline"]["coupled_N"] == pytest.approx(analysed["mounts"][name]["coupled_peak_N"], rel=1e-9)
        assert entry["redline"]["free_body_N"] == pytest.approx(
            analysed["mounts"][name]["free_body_rotating_N"] + entry["static_N"], rel=1e-9)
    for name, entry in data["coupled_check"]["optimum"]["bearings"].items():
        assert entry["redline"]["coupled_N"] == pytest.approx(analysed["bearings"][name]["coupled_force_N"], rel=1e-9)
    assert data["coupled_check"]["optimum"]["first_forward_critical_rad_s"] == pytest.approx(
        analysed["first_forward_critical_rad_s"], rel=1e-9)


def _without_times(text: str) -> str:
    return re.sub(r"\d+(\.\d+)? (ms|s)\b", "T", text)


def test_a_layout_without_structure_has_no_check(run_main, repo_root):
    from sizer.reports.text import sizing_report

    arch = load_architecture(repo_root / DEFAULT)
    result = size(arch, load_constraints(repo_root / BASELINE), starts=1)
    assert coupled_check(arch, result) is None
    rc, out, err = run_main(["size", str(repo_root / DEFAULT), "-c", str(repo_root / BASELINE), "--starts", "1",
                             "--json"])
    assert rc == 0 and json.loads(out)["coupled_check"] is None
    assert "coupled" not in err
    rc, out, _ = run_main(["size", str(repo_root / DEFAULT), "-c", str(repo_root / BASELINE), "--starts", "1"])
    assert rc == 0 and "Coupled engine check" not in out
    assert _without_times(out) == _without_times(sizing_report(result) + "\n")


def test_the_readme_paste_is_the_programs(cli_json, repo_root):
    """README "The coupled engine check of a sizing" pastes the block of this run (the text report
    prints the same dict through the same function)."""
    from sizer.reports.text_coupled import coupled_check_report

    readme = (repo_root / "README.md").read_text(encoding="utf-8")
    m = re.search(r"constraints/baseline.toml --engine rigid` ends with:\n\n```\n(.*?)\n```", readme, re.S)
    assert m, "the pasted coupled check is gone from the README"
    assert m.group(1) == coupled_check_report(cli_json[1]["coupled_check"])


def test_every_coupled_check_key_is_in_the_readme(cli_json, repo_root):
    readme = (repo_root / "README.md").read_text(encoding="utf-8")
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", readme))
    names = {"front", "rear"}
    assert json_keys(cli_json[1]["coupled_check"], names, {"coupled_check"}) - words == set()


def test_a_trade_case_carries_the_same_check(cli_json, run_main, repo_root, tmp_path):
    """``sizer trade --json``'s cases are ``sizer size --json`` objects: with a [structure], the check.
    The trade sizes such a layout both ways; its rigid-ground case is ``sizer size --engine rigid``'s."""
    rc, out, err = run_main(["trade", str(repo_root / ON_PYLON), "-c", str(repo_root / BASELINE), "--no-reduced",
                             "--starts", "1", "--json", "-o", str(tmp_path / "trade.xlsx")])
    assert rc == 0, err
    [case] = [c for c in json.loads(out)["cases"] if c["architecture"].endswith(" (rigid ground)")]
    check, sized = case["coupled_check"], cli_json[1]["coupled_check"]
    assert check["misses"] == sized["misses"]
    assert set(case) == set(cli_json[1])
    for name, entry in check["optimum"]["mounts"].items():
        assert entry["windmill"]["coupled_N"] == pytest.approx(
            sized["optimum"]["mounts"][name]["windmill"]["coupled_N"], rel=1e-6)
