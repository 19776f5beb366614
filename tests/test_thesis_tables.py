"""The ``thesis`` convention reproduces the published tables (Hozic 2009, Tables 3-12).

The thesis prints magnitudes. Our outputs are signed: in the thesis convention
every force and moment is taken as a magnitude before eqs. 128-135 combine them,
and the front bearing and front mount loads then come out negative
(the MATLAB listings of appendix A.2/A.3 do so). So each entry is checked for
its magnitude (relative 5e-4, the printed digits) AND its sign.
"""

from __future__ import annotations

import json
import subprocess
import sys
from decimal import Decimal

import pytest

from sizer import analyze
from sizer.cli import main

KN = 1e3
REL = 5e-4  # printed to 4-5 significant digits

# (dotted key into the `sizer analyze --json` object, printed magnitude as printed, factor to SI,
#  expected sign in our signed output, source)
THESIS = {
    "NSA-1HPT": [
        ("critical_speed_rad_s", "135.98", 1.0, +1, "Table 3, turbofan model critical speed, rad/s"),
        ("loads.static.unbalance_force_N", "1161.1", KN, +1, "Table 6, static unbalance force, kN"),
        ("loads.dynamic.unbalance_force_N", "333.95", KN, +1, "Table 6, dynamic unbalance force, kN"),
        ("gyroscopic_moment_Nm", "99.14", KN, +1, "Table 6, gyroscopic moment, printed 'kN/m' = kN m"),
        ("shaft_bending_force_N", "92.62", KN, +1, "Table 6, shaft bending force, kN"),
        ("loads.static.bearing_front_N", "1471.1", KN, -1, "Table 7, static, front bearing, kN"),
        ("loads.static.bearing_rear_N", "495.24", KN, +1, "Table 7, static, rear bearing, kN"),
        ("loads.dynamic.bearing_front_N", "313.81", KN, -1, "Table 7, dynamic, front bearing, kN"),
        ("loads.dynamic.bearing_rear_N", "165.09", KN, +1, "Table 7, dynamic, rear bearing, kN"),
        ("loads.static.mount_front_N", "1641.2", KN, -1, "Table 11, static, front mount, kN"),
        ("loads.static.mount_rear_N", "679.96", KN, +1, "Table 11, static, rear mount, kN"),
        ("loads.dynamic.mount_front_N", "361.99", KN, -1, "Table 11, dynamic, front mount, kN"),
        ("loads.dynamic.mount_rear_N", "227.87", KN, +1, "Table 11, dynamic, rear mount, kN"),
    ],
    "NSA-2HPT": [
        ("critical_speed_rad_s", "191.28", 1.0, +1, "Table 4, turbofan model critical speed, rad/s"),
        ("loads.static.unbalance_force_N", "1161.1", KN, +1, "Table 8, static unbalance force, kN"),
        ("loads.dynamic.unbalance_force_N", "731.69", KN, +1, "Table 8, dynamic unbalance force, kN"),
        ("gyroscopic_moment_Nm", "120.47", KN, +1, "Table 8, gyroscopic moment, printed 'kN/m' = kN m"),
        ("shaft_bending_force_N", "154.11", KN, +1, "Table 8, shaft bending force, kN"),
        ("loads.static.bearing_front_N", "1242.6", KN, -1, "Table 9, static, front bearing, kN"),
        ("loads.static.bearing_rear_N", "389.69", KN, +1, "Table 9, static, rear bearing, kN"),
        ("loads.dynamic.bearing_front_N", "701.42", KN, -1, "Table 9, dynamic, front bearing, kN"),
        ("loads.dynamic.bearing_rear_N", "277.95", KN, +1, "Table 9, dynamic, rear bearing, kN"),
        # Table 12 static front mount prints 1334.3 kN: a misprint, see test_table_12_misprint.
        ("loads.static.mount_rear_N", "493.56", KN, +1, "Table 12, static, rear mount, kN"),
        ("loads.dynamic.mount_front_N", "755.98", KN, -1, "Table 12, dynamic, front mount, kN"),
        ("loads.dynamic.mount_rear_N", "346.62", KN, +1, "Table 12, dynamic, rear mount, kN"),
    ],
}

# Table 12, NSA-2HPT, static unbalance, front mount: printed 1334.3 kN.
TABLE_12_PRINTED_FRONT_MOUNT_STATIC = 1334.3 * KN
# Eq. 134 evaluated with the A.3 listing's inputs and its magnitudes (the same evaluation
# reproduces every other one of the 26 published loads to < 5e-5) gives 1332.33 kN here, so
# the printed 1334.3 is a misprint in the thesis, not a model difference.
EQ134_FRONT_MOUNT_STATIC = 1332.33 * KN


def _get(tree: dict, dotted: str):
    node = tree
    for part in dotted.split("."):
        node = node[part]
    return node


def _half_unit(printed: str) -> float:
    """Half a unit in the last printed digit: "1161.1" -> 0.05, "99.14" -> 0.005."""
    return 0.5 * 10.0 ** Decimal(printed).as_tuple().exponent


def _check_entry(result: dict, key: str, printed: str, factor: float, sign: int, source: str):
    value = _get(result, key)
    expected = float(printed) * factor
    assert abs(value) == pytest.approx(expected, rel=REL), f"{key}: {value} vs {printed} ({source})"
    assert value * sign > 0, f"{key} = {value}: expected sign {sign:+d} ({source})"


@pytest.fixture(scope="module")
def thesis_results(nsa_architectures):
    return {name: analyze(arch, "thesis").to_dict() for name, arch in nsa_architectures.items()}


ROWS = [(engine, *row) for engine, rows in THESIS.items() for row in rows]
ROW_IDS = [f"{engine}:{row[0]}" for engine, rows in THESIS.items() for row in rows]


@pytest.mark.parametrize("engine,key,printed,factor,sign,source", ROWS, ids=ROW_IDS)
def test_api_reproduces_thesis_tables(thesis_results, engine, key, printed, factor, sign, source):
    _check_entry(thesis_results[engine], key, printed, factor, sign, source)


@pytest.mark.parametrize("engine,key,printed,factor,sign,source", ROWS, ids=ROW_IDS)
def test_printed_digits(thesis_results, engine, key, printed, factor, sign, source):
    """Stricter: within half a unit of the last printed digit, i.e. the model's value rounds to the
    printed one. This is what tells the listing's choices apart (e.g. r0 at the exact 448.9336 rad/s
    instead of the 449 rad/s grid point gives 334.00 kN for Table 6's 333.95 kN, 1.5e-4 relative:
    inside REL, but 5 units off the printed digit)."""
    value = abs(_get(thesis_results[engine], key)) / factor
    half_unit = _half_unit(printed)
    if (engine, key) == ("NSA-2HPT", "critical_speed_rad_s"):
        # Table 4 prints 191.28; eq. 116 with the A.3 listing's inputs gives 191.2891 (an exact FE
        # condensation agrees, see test_fe_corrected.py), which rounds to 191.29: the thesis seems to
        # have truncated this one. Within one unit of the last digit.
        half_unit *= 2
    assert value == pytest.approx(float(printed), abs=half_unit), f"{key}: {value} vs {printed} ({source})"


def test_cli_json_reproduces_nsa_1hpt_tables(nsa_1hpt_path, capsys):
    """The "Done when" command: sizer analyze architectures/nsa_1hpt.toml --convention thesis --json."""
    code = main(["analyze", str(nsa_1hpt_path), "--convention", "thesis", "--json"])
    captured = capsys.readouterr()
    assert code == 0
    assert captured.err == ""
    result = json.loads(captured.out)
    assert result["convention"] == "thesis"
    assert result["architecture"] == "NSA-1HPT"
    # A.2 listing: Omega = 448.9336 rad/s = 448.9336 x 60 / (2 pi) = 4287.0 rpm (redline N1)
    assert result["operating_speed_rpm"] == pytest.approx(448.9336 * 60 / (2 * 3.141592653589793), rel=1e-12)
    assert result["operating_speed_rpm"] == pytest.approx(4287.0, abs=0.05)
    # Table 3: 135.98 / 448.93 = 0.3029 of the operating speed
    assert result["critical_speed_fraction_of_operating"] == pytest.approx(135.98 / 448.9336, abs=0.5e-4)
    for row in THESIS["NSA-1HPT"]:
        _check_entry(result, *row)


def test_cli_json_subprocess_nsa_2hpt(nsa_2hpt_path):
    """Real process: exit code 0, clean stderr, and the NSA-2HPT tables including the misprint entry."""
    proc = subprocess.run([sys.executable, "-m", "sizer.cli", "analyze", str(nsa_2hpt_path),
                           "--convention", "thesis", "--json"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    result = json.loads(proc.stdout)
    for row in THESIS["NSA-2HPT"]:
        _check_entry(result, *row)
    front_mount = result["loads"]["static"]["mount_front_N"]
    assert front_mount < 0
    assert abs(front_mount) == pytest.approx(EQ134_FRONT_MOUNT_STATIC, abs=0.005 * KN)


def test_table_12_misprint(thesis_results):
    """Table 12 static front mount: the model gives 1332.33 kN, the thesis prints 1334.3 kN."""
    value = thesis_results["NSA-2HPT"]["loads"]["static"]["mount_front_N"]
    assert value < 0  # front mount negative in the thesis convention (magnitudes before eq. 134)
    # to the digits of the eq. 134 evaluation above (half a unit of 0.01 kN)
    assert abs(value) == pytest.approx(EQ134_FRONT_MOUNT_STATIC, abs=0.005 * KN)
    # and it is NOT the printed table value at the table tolerance: the test documents the misprint
    assert abs(abs(value) - TABLE_12_PRINTED_FRONT_MOUNT_STATIC) / TABLE_12_PRINTED_FRONT_MOUNT_STATIC > REL


def test_static_force_is_the_same_for_both_engines(thesis_results):
    """Tables 6 and 8 print the same 1161.1 kN: same fan and speed, m eps omega^2 (eq. 109)."""
    # hand calculation from the A.3 listing: m = 98.6040 + 16 x 5.7889 = 191.2264 kg,
    # eps = (1.77/2 + (0.42 - 1) 0.616) 2 x 5.7889 / (191.2264 + 2 x 5.7889) = 0.0301268 m,
    # omega = 448.9336 rad/s
    m = 98.6040 + 16 * 5.7889
    eps = (1.77 / 2 + (0.42 - 1) * 0.616) * 2 * 5.7889 / (m + 2 * 5.7889)
    force = m * eps * 448.9336**2
    assert force == pytest.approx(1161.1 * KN, rel=REL)  # Tables 6 and 8
    for engine in THESIS:
        assert thesis_results[engine]["loads"]["static"]["unbalance_force_N"] == pytest.approx(force, rel=1e-12)
