"""Property-based bad input (Hypothesis): any value in any key never gives a traceback.

Hypothesis edits one to three keys of a shipped layout, constraint file, uncertainty file,
run-down table or ``--design`` result -- a random absurd number (NaN, infinities, subnormals,
1e308, huge integers), a wrong type (text, booleans, lists, tables, dates), a deleted key or an
unknown one -- draws the flags of ``transient``, ``uncertainty`` and ``size --robust``, writes the
files and calls the command line in-process.

The contract: exit 0 (with JSON on stdout), 2 (one error line on stderr, the last) or 3
(infeasible, with a diagnosis); never a traceback or a Python warning. Values inside the physical
range but outside the typical one (a drawn 1e9 or -1.0 can be either) legitimately give warning
lines (``sizer <command>: warning: ...``) before the work starts; the rule: every stderr line that
is not the one error line is such a warning, and each names a key or flag the example edited (the
shipped inputs give none). For the three new commands the work itself (the simulation, the
study, the robust sizing, a cluster's start) is replaced by a stop: an example that reaches it has
had every input accepted, and only warnings may precede it. The examples are few and each is fast
(``analyze``, or ``size`` on the reduced model), so the file takes seconds.
"""

from __future__ import annotations

import contextlib
import datetime
import io
import json
import tempfile
import tomllib
import warnings
from pathlib import Path
from unittest import mock

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import REPO_ROOT
from sizer import cli
from toml_writer import dumps

LAYOUT = REPO_ROOT / "architectures" / "nsa_1hpt.toml"
EXPLICIT = REPO_ROOT / "architectures" / "nsa_1hpt_3brg.toml"
REDUCED_SET = REPO_ROOT / "tests" / "data" / "reduced_sets" / "baseline.toml"


def _leaves(node, prefix=()):
    for key, value in node.items():
        if isinstance(value, dict):
            yield from _leaves(value, prefix + (key,))
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            for i, item in enumerate(value):
                yield from _leaves(item, prefix + (key, i))
        else:
            yield prefix + (key,)


TREES = {path: tomllib.loads(path.read_text(encoding="utf-8")) for path in (LAYOUT, EXPLICIT, REDUCED_SET)}
KEYS = {path: sorted(_leaves(tree), key=str) for path, tree in TREES.items()}

absurd_numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 5e-324, 1e-300, 1e-30, 1e308, -1e308, 1e30, -1.0, 1e-9, 1e9]),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from([10**400, -(10**19)]),
)
wrong_types = st.one_of(
    st.text(max_size=12), st.booleans(), st.lists(st.floats(allow_nan=False), max_size=3),
    st.dictionaries(st.sampled_from(["value", "x"]), st.floats(allow_nan=False), max_size=2),
    st.dates(min_value=datetime.date(1900, 1, 1), max_value=datetime.date(2100, 1, 1)),
)
DELETE, UNKNOWN = object(), object()
edits = st.one_of(absurd_numbers, wrong_types, st.just(DELETE), st.just(UNKNOWN))


def _apply(tree, path, value):
    node = tree
    for part in path[:-1]:
        node = node[part]
    if value is DELETE:
        del node[path[-1]]
    elif value is UNKNOWN:
        node[f"{path[-1]}_typo"] = 1.0
    else:
        node[path[-1]] = value


#: the exit "code" of an example that reached the (stopped) work with every input accepted
WORK = "work"


class _Reached(Exception):
    """Raised where the work would start."""


def _stop(*args, **kwargs):
    raise _Reached


def _simulation_stop(architecture, rotor=None, event=None, **kwargs):
    """What reaches the simulation lies within the documented ranges: a run-down from redline,
    never above it, finite rotor values, limits only on bearings the layout has."""
    import numpy as np

    from sizer._schema import QUANTITY_RANGES

    redline = float(architecture.rotor.operating_speed_rad_s)
    speeds = np.asarray(event.profile.table_speed_rad_s or (event.profile.initial_rad_s, event.profile.final_rad_s))
    lo, hi = QUANTITY_RANGES["speed"][:2]
    assert np.all((speeds >= lo) & (speeds <= min(hi, redline * 1.001))), speeds
    assert 0 < event.duration_s <= 600
    for s in rotor.segments:
        assert 0 <= s.inner_radius_m < s.outer_radius_m and np.isfinite(s.length_m), s
    for b in rotor.bearings:
        assert np.isfinite(b.stiffness_N_per_m) and b.stiffness_N_per_m > 0 and b.damping_Ns_per_m >= 0, b
    for key in event.limits:
        if key.startswith("bearing_"):
            assert key.split("_")[1] in rotor.bearing_names, key
    raise _Reached


def _study_stop(architecture, constraints, spec, design=None, **kwargs):
    """What reaches a study: a finite design and a correlation matrix safely positive definite."""
    import numpy as np

    from sizer.uncertainty.spec import MIN_CORRELATION_EIGENVALUE, normal_correlation

    assert all(np.isfinite(v) for v in (design or {}).values()), design
    c = spec.correlation
    if c is not None:
        target = normal_correlation(c.matrix, c.measure) if c.method == "gaussian-copula" else c.matrix
        assert np.linalg.eigvalsh(target)[0] >= MIN_CORRELATION_EIGENVALUE
    raise _Reached


def _cluster_stop(executor):
    """No embedded cluster beyond the worker limit is ever started."""
    from sizer._counts import MAX_WORKERS

    assert executor.requested_workers is None or 1 <= executor.requested_workers <= MAX_WORKERS
    raise _Reached


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # a RuntimeWarning (overflow, invalid value) is a bug
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = cli.main(argv)
            except SystemExit as exc:
                rc = exc.code
            except _Reached:
                rc = WORK
    return rc, out.getvalue(), err.getvalue()


def _check_contract(rc, out, err, allowed, edited=()):
    """``edited``: the keys and flags the example changed; every warning line names one."""
    assert rc in allowed, (rc, out[-500:], err)
    assert "Traceback" not in err and "Warning" not in err, err
    lines = err.strip().splitlines()
    warned = [line for line in lines if line.startswith("sizer ") and ": warning: " in line.split(" error: ")[0]]
    for line in warned:
        assert any(name and str(name) in line for name in edited), (line, edited)
    rest = [line for line in lines if line not in warned]
    if rc == 2:
        assert len(rest) == 1 and rest[0].startswith("sizer") and lines[-1] == rest[0], err
        assert out == ""
    else:
        assert rest == [], err
    if rc == 0:
        json.loads(out)            # finite JSON (allow_nan=False when written)


def _dotted(path) -> str:
    text = ""
    for part in path:
        text += f"[{part}]" if isinstance(part, int) else (f".{part}" if text else str(part))
    return text


def _mutated(source, data, edited=None):
    """A copy of the file's tree with one to three leaves edited; their dotted keys (and each
    key's last part) go to ``edited``."""
    tree = json.loads(json.dumps(TREES[source]))          # a deep copy
    for path in data.draw(st.lists(st.sampled_from(KEYS[source]), min_size=1, max_size=3, unique=True)):
        try:
            _apply(tree, path, data.draw(edits))
        except (KeyError, TypeError, IndexError):
            pass                     # an earlier edit removed or replaced the table
        if edited is not None:
            edited += [_dotted(path), str(path[-1]), str(path[-2]) if len(path) > 1 else ""]
    return tree


SETTINGS = settings(max_examples=60, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(data=st.data(), source=st.sampled_from([LAYOUT, EXPLICIT]))
def test_layout_values_never_crash_analyze(data, source):
    edited = []
    tree = _mutated(source, data, edited)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "layout.toml"
        path.write_text(dumps(tree), encoding="utf-8")
        _check_contract(*_run(["analyze", str(path), "--json"]), allowed={0, 2}, edited=edited)


@settings(SETTINGS, max_examples=30)
@given(data=st.data())
def test_constraint_values_never_crash_size(data):
    edited = []
    tree = _mutated(REDUCED_SET, data, edited)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "set.toml"
        path.write_text(dumps(tree), encoding="utf-8")
        rc, out, err = _run(["size", str(LAYOUT), "-c", str(path), "--model", "reduced", "--starts", "1",
                             "--json"])
    _check_contract(rc, out, err, allowed={0, 2, 3}, edited=edited)
    if rc == 3:
        assert json.loads(out)["diagnosis"]["limits_to_move"] is not None


flag_text = st.one_of(
    st.text(max_size=30),
    st.builds(lambda k, v: f"{k}={v}", st.sampled_from(["limits.mount_rear_N", "rotor.bearing_span_m", "fan.method",
                                                         "design.bearing_span_m.upper", "limits", "x.y", ""]),
              st.one_of(st.text(max_size=10), absurd_numbers.map(repr), st.just("[1, 2]"), st.just("{ a = 1 }"))),
)
vary_text = st.builds(lambda k, a, b, n: f"{k}={a}:{b}:{n}",
                      st.sampled_from(["limits.mount_rear_N", "rotor.overhang_m", "fan.airfoils_lost",
                                       "critical_speed.windmill_side", "nope"]),
                      absurd_numbers.map(repr), absurd_numbers.map(repr),
                      st.one_of(st.integers(-3, 3), st.just(10**400), st.text(max_size=4)))


@settings(SETTINGS, max_examples=40)
@given(set_texts=st.lists(flag_text, max_size=2), vary=vary_text)
def test_command_line_values_never_crash(set_texts, vary):
    argv = ["whatif", str(LAYOUT), "-c", str(REDUCED_SET), "--model", "reduced", "--vary", vary]
    for text in set_texts:
        argv += ["--set", text]
    edited = ["--set", "--vary"] + [t.split("=")[0].strip() for t in set_texts + [vary]]
    _check_contract(*_run(argv), allowed={0, 2, 3}, edited=edited)


# ---------------------------------------------------------------------------------------------
# the new surfaces: sizer transient, sizer uncertainty, sizer size --robust

FE_SET = REPO_ROOT / "constraints" / "transient.toml"
UNCERTAINTY = REPO_ROOT / "uncertainty" / "nsa_correlated.toml"
for _path in (FE_SET, UNCERTAINTY):
    TREES[_path] = tomllib.loads(_path.read_text(encoding="utf-8"))
    KEYS[_path] = sorted(_leaves(TREES[_path]), key=str)
TRANSIENT_KEYS = [k for k in KEYS[FE_SET] if k[0] == "transient"] + [
    ("transient", "windmill_speed_rad_s"), ("transient", "release_time_s"), ("transient", "duration_s"),
    ("transient", "limits", "bearing_rear_deflection_m"), ("transient", "limits", "bearing_mid_N")]

#: a flag's value as typed: whole numbers near and beyond the limits, absurd numbers, text
flag_number = st.one_of(st.integers(-3, 70).map(str), st.sampled_from(["0", "1", "2", "64", "65", "1000", "9" * 400,
                                                                       "1e308", "nan", "-inf", "2.5"]),
                        absurd_numbers.map(repr), st.text(max_size=6))


def _flag(data, argv, flag, values, edited):
    """The flag with a drawn value, or (half the time) left out."""
    value = data.draw(st.one_of(st.none(), values)) if data.draw(st.booleans()) else None
    if value is not None:
        argv += [flag] if value is True else ([flag, value] if value is not False else [])
        edited.append(flag)


def _design_text(data, edited) -> str:
    """A sizer size --json result, edited: missing, NaN, text, huge integers, another layout's."""
    from sizer import load_architecture

    layout = data.draw(st.sampled_from([LAYOUT, REPO_ROOT / "architectures" / "nsa_2hpt.toml", EXPLICIT]))
    arch = load_architecture(layout)
    result = {"architecture": arch.name, "status": "optimal", "design": arch.design("fe")}
    raw = data.draw(st.sampled_from([None, None, None, "{", "[]", "null", '{"design": NaN}', ""]))
    if raw is not None:
        edited.append("design")
        return raw
    for _ in range(data.draw(st.integers(0, 3))):
        design = result.get("design")          # an earlier edit may have replaced or removed it
        field = data.draw(st.sampled_from(["architecture", "design", "status"]
                                          + (sorted(design) if isinstance(design, dict) else [])
                                          + ["bearing_mid_stiffness_N_per_m"]))
        value = data.draw(st.one_of(absurd_numbers, wrong_types.filter(lambda v: not hasattr(v, "isoformat")),
                                    st.just(DELETE), st.sampled_from(["NSA-2HPT", "NSA-1HPT", "NSA-1HPT-3B"])))
        node = result if field in ("architecture", "design", "status") else result.get("design")
        if not isinstance(node, dict):
            continue
        if value is DELETE:
            node.pop(field, None)
        else:
            node[field] = value
        edited += [field, "design"]
    edited.append(arch.name)           # a design of another layout: both names in the message
    return json.dumps(result)


def _speed_table(data) -> str:
    cell = st.one_of(absurd_numbers.map(repr), st.floats(0, 600).map(repr), st.text(max_size=6),
                     st.sampled_from(["0", "448.9336", "120", "15", ""]))
    rows = data.draw(st.lists(st.lists(cell, min_size=1, max_size=3), max_size=5))
    head = data.draw(st.sampled_from(["", "time_s,speed_rad_s\n", "speed_rad_s,time_s\n", "0,448.9336\n",
                                      "\ufeff0,448.9336\n", "# comment\n"]))
    return head + "".join(",".join(r) + "\n" for r in rows)


@settings(SETTINGS, max_examples=60)
@given(data=st.data())
def test_transient_inputs_never_crash(data):
    """Every flag of sizer transient, its set's [transient] keys, a run-down table and a --design."""
    import sizer.transient

    edited = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        tree = json.loads(json.dumps(TREES[FE_SET]))
        for path in data.draw(st.lists(st.sampled_from(TRANSIENT_KEYS), max_size=3, unique=True)):
            try:
                _apply(tree, path, data.draw(edits))
            except (KeyError, TypeError, IndexError):
                tree.setdefault("transient", {}).setdefault("limits", {})[path[-1]] = data.draw(absurd_numbers)
            edited += [_dotted(path), path[-1]]
        if data.draw(st.booleans()):
            tree.setdefault("transient", {})
            if isinstance(tree["transient"], dict):
                tree["transient"]["speed_table"] = "rundown.csv"
                for key in ("rundown_time_constant_s", "windmill_speed_rad_s"):
                    tree["transient"].pop(key, None)
            (tmp / "rundown.csv").write_text(_speed_table(data), encoding="utf-8")
        cons = tmp / "set.toml"
        cons.write_text(dumps(tree), encoding="utf-8")
        argv = ["transient", str(LAYOUT)] + (["-c", str(cons)] if data.draw(st.booleans()) else [])
        _flag(data, argv, "--duration", flag_number, edited)
        _flag(data, argv, "--constant-speed", st.booleans(), edited)
        _flag(data, argv, "--no-check", st.booleans(), edited)
        _flag(data, argv, "--set", flag_text, edited)
        _flag(data, argv, "-o", st.sampled_from([str(tmp / "t.xlsx"), str(tmp / "t.csv"), str(cons), str(tmp)]),
              edited)
        _flag(data, argv, "--plots", st.sampled_from([str(tmp / "plots"), str(cons)]), edited)
        if data.draw(st.booleans()):
            design = tmp / "sized.json"
            design.write_text(_design_text(data, edited), encoding="utf-8")
            argv += ["--design", str(design)]
            _flag(data, argv, "--design-from-other-layout", st.booleans(), edited)
        if "--set" in argv:
            edited.append(argv[argv.index("--set") + 1].split("=")[0].strip())
        with mock.patch.object(sizer.transient, "simulate", _simulation_stop):
            _check_contract(*_run(argv), allowed={2, WORK}, edited=edited)


@settings(SETTINGS, max_examples=60)
@given(data=st.data())
def test_uncertainty_inputs_never_crash(data):
    """Every flag of sizer uncertainty, every key of an uncertainty file, a --design."""
    import sizer.uncertainty.study
    from sizer._distributed import DaskExecutor

    edited = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        unc = tmp / "unc.toml"
        unc.write_text(dumps(_mutated(UNCERTAINTY, data, edited)) if data.draw(st.booleans()) else
                       UNCERTAINTY.read_text(encoding="utf-8"), encoding="utf-8")
        argv = ["uncertainty", str(LAYOUT), "-c", str(FE_SET), "-u", str(unc)]
        for flag in ("--samples", "--seed", "--chunk", "--transient-samples", "--windmill-speeds"):
            _flag(data, argv, flag, flag_number, edited)
        executor = data.draw(st.sampled_from(["", "--serial", "--workers", "--scheduler", "both"]))
        if executor == "--serial":
            argv.append("--serial")
        elif executor in ("--workers", "both"):
            argv += ["--workers", data.draw(flag_number)]
        if executor in ("--scheduler", "both"):
            argv += ["--scheduler", data.draw(st.sampled_from(["tcp://127.0.0.1:1", "localhost:8786", ""]))]
        edited += ["--workers", "--scheduler", "--serial"]
        _flag(data, argv, "--sobol", st.booleans(), edited)
        _flag(data, argv, "--set", flag_text, edited)
        if data.draw(st.booleans()):
            design = tmp / "sized.json"
            design.write_text(_design_text(data, edited), encoding="utf-8")
            argv += ["--design", str(design)]
            _flag(data, argv, "--design-from-other-layout", st.booleans(), edited)
        if "--set" in argv:
            edited.append(argv[argv.index("--set") + 1].split("=")[0].strip())
        with mock.patch.object(sizer.uncertainty.study, "run_uncertainty", _study_stop), \
                mock.patch.object(DaskExecutor, "_enter", _cluster_stop):
            _check_contract(*_run(argv), allowed={2, WORK}, edited=edited)


@settings(SETTINGS, max_examples=40)
@given(data=st.data())
def test_robust_sizing_inputs_never_crash(data):
    """Every flag of sizer size --robust, and every key of its uncertainty file."""
    import sizer.uncertainty.robust
    from sizer._distributed import DaskExecutor

    edited = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        unc = tmp / "unc.toml"
        unc.write_text(dumps(_mutated(UNCERTAINTY, data, edited)) if data.draw(st.booleans()) else
                       UNCERTAINTY.read_text(encoding="utf-8"), encoding="utf-8")
        argv = ["size", str(LAYOUT), "-c", str(FE_SET)]
        if data.draw(st.integers(0, 5)):
            argv += ["-u", str(unc)]
        robust = data.draw(st.one_of(st.none(), st.sampled_from(["P95", "p99.5", "95", "P50", "P100", "P0", "Pnan",
                                                                 "P", ""]), st.text(max_size=5)))
        if robust is not None:
            argv += ["--robust", robust]
        for flag in ("--check-samples", "--check-transient-samples", "--seed", "--starts"):
            _flag(data, argv, flag, flag_number, edited)
        where = data.draw(st.sampled_from(["--serial", "--workers", "--scheduler"]))
        _flag(data, argv, where, {"--serial": st.just(True), "--workers": flag_number,
                                  "--scheduler": st.sampled_from(["tcp://127.0.0.1:1", "localhost:8786", ""])}[where],
              edited)
        edited += ["--workers", "--scheduler", "--serial", "--robust", "-u"]
        _flag(data, argv, "--model", st.sampled_from(["fe", "reduced", "x"]), edited)
        with mock.patch.object(sizer.uncertainty.robust, "robust_size", _stop), \
                mock.patch.object(DaskExecutor, "_enter", _cluster_stop), \
                mock.patch("sizer.sizing.size", _stop):
            _check_contract(*_run(argv), allowed={2, WORK}, edited=edited)
