"""Property-based bad input (Hypothesis): any value in any key never gives a traceback.

Hypothesis edits one to three keys of a shipped layout or constraint file -- a random
absurd number (NaN, infinities, subnormals, 1e308, huge integers), a wrong type (text,
booleans, lists, tables, dates), a deleted key or an unknown one -- writes the file and
calls the command line in-process. The contract: exit 0 (with JSON on stdout), 2 (one
line on stderr) or 3 (infeasible, with a diagnosis); never a traceback or a warning. The
examples are few and each is fast (``analyze``, or ``size`` on the reduced model), so the
file takes seconds.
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

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from conftest import REPO_ROOT
from toml_writer import dumps

from sizer import cli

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


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with warnings.catch_warnings():
        warnings.simplefilter("error")           # a RuntimeWarning (overflow, invalid value) is a bug
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                rc = cli.main(argv)
            except SystemExit as exc:
                rc = exc.code
    return rc, out.getvalue(), err.getvalue()


def _check_contract(rc, out, err, allowed):
    assert rc in allowed, (rc, out[-500:], err)
    assert "Traceback" not in err and "Warning" not in err, err
    if rc == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith("sizer "), err
        assert out == ""
    elif rc == 0:
        json.loads(out)            # finite JSON (allow_nan=False when written)


def _mutated(source, data):
    tree = json.loads(json.dumps(TREES[source]))          # a deep copy
    for path in data.draw(st.lists(st.sampled_from(KEYS[source]), min_size=1, max_size=3, unique=True)):
        try:
            _apply(tree, path, data.draw(edits))
        except (KeyError, TypeError, IndexError):
            pass                     # an earlier edit removed or replaced the table
    return tree


SETTINGS = settings(max_examples=60, deadline=None, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(data=st.data(), source=st.sampled_from([LAYOUT, EXPLICIT]))
def test_layout_values_never_crash_analyze(data, source):
    tree = _mutated(source, data)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "layout.toml"
        path.write_text(dumps(tree), encoding="utf-8")
        _check_contract(*_run(["analyze", str(path), "--json"]), allowed={0, 2})


@settings(SETTINGS, max_examples=30)
@given(data=st.data())
def test_constraint_values_never_crash_size(data):
    tree = _mutated(REDUCED_SET, data)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "set.toml"
        path.write_text(dumps(tree), encoding="utf-8")
        rc, out, err = _run(["size", str(LAYOUT), "-c", str(path), "--model", "reduced", "--starts", "1",
                             "--json"])
    _check_contract(rc, out, err, allowed={0, 2, 3})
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
    _check_contract(*_run(argv), allowed={0, 2, 3})
