"""The README's examples run as printed, and the README documents what the tool does.

- Every ``sizer ...`` command the README shows with real files parses, and its files exist.
  The cheap ones run (``analyze``; the error examples, whose one-line message must be the
  README's, character for character); for the sizing runs (tens of seconds each on the FE
  rotor) every input is loaded and checked as the run would check it before its first solve.
- The pasted ``sizer analyze architectures/nsa_2hpt.toml`` output is the program's output.
- The README's table of physical ranges is the code's table.
- Every key of the ``--json`` objects (those quick to make) is named in the README.
"""

from __future__ import annotations

import json
import re
import shlex

import pytest

from conftest import REPO_ROOT

README = (REPO_ROOT / "README.md").read_text(encoding="utf-8")
PLACEHOLDER = re.compile(r"ARCH\.toml|CONS\.toml|UNC\.toml|KEY|\bL\.toml|PATH|\[|interrupted|error:|\.\.\.")


def _commands():
    """(argv, expected stderr line or None) of every concrete sizer command in the README."""
    found = []
    for block in re.findall(r"```[a-z]*\n(.*?)```", README, re.S):
        lines = re.sub(r"\\\n\s*", " ", block).splitlines()       # shell line continuations
        for i, line in enumerate(lines):
            m = re.match(r"^\$ (?:sizer|python -m sizer) (.*)$", line.strip()) or \
                re.match(r"^(?:sizer|python -m sizer) (.*)$", line.strip())
            if m and not PLACEHOLDER.search(m.group(1)):
                nxt = lines[i + 1] if i + 1 < len(lines) else ""
                argv = shlex.split(m.group(1))
                if ">" in argv:                 # the shell's redirection of stdout to a file
                    REDIRECTED[argv[argv.index(">") + 1]] = argv[:argv.index(">")]
                    argv = argv[:argv.index(">")]
                found.append((argv, nxt if nxt.startswith("sizer ") and " error: " in nxt else None))
    prose = re.sub(r"```.*?```", "", README, flags=re.S).replace("\n", " ")
    for m in re.finditer(r"`(?:sizer|python -m sizer) ([^`]+)`", prose):
        if not PLACEHOLDER.search(m.group(1)):
            found.append((shlex.split(m.group(1)), None))
    concrete = [(argv, err) for argv, err in found if any(a.endswith(".toml") for a in argv) or argv == ["trade"]]
    unique = []
    for item in concrete:
        if item not in unique:
            unique.append(item)
    return unique


#: file -> the README command whose stdout a shell redirection writes to it
REDIRECTED = {}
COMMANDS = _commands()


def test_the_readme_shows_commands():
    kinds = {argv[0] for argv, _ in COMMANDS}
    assert {"analyze", "size", "trade", "whatif"} <= kinds, COMMANDS


@pytest.mark.parametrize("argv,expected", COMMANDS, ids=[" ".join(a) for a, _ in COMMANDS])
def test_readme_command_runs_as_printed(in_repo, run_main, argv, expected):
    from sizer.cli import build_parser

    args = build_parser().parse_args(argv)          # parses (argparse exits 2 otherwise)
    for token in argv:
        if token.endswith(".toml") and not token.startswith("-"):
            assert (REPO_ROOT / token).is_file(), token
    if argv[0] == "analyze" and args.design:
        # the README makes this file with a sizing shown beside it (its stdout redirected there),
        # tens of seconds on the FE rotor; here the file a sizing writes holds the layout's own design
        from sizer.architecture import load_architecture

        maker = REDIRECTED.get(args.design)
        assert maker is not None and maker[:2] == ["size", args.architecture] and "--json" in maker, args.design
        arch = load_architecture(args.architecture)
        target = in_repo / args.design
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(json.dumps({"architecture": arch.name, "status": "optimal", "design": arch.design("fe")}),
                          encoding="utf-8")
    if expected is not None or argv[0] == "analyze":
        rc, out, err = run_main(argv)
        if expected is not None:
            assert rc == 2 and err.strip() == expected, err
        else:
            assert rc == 0 and err == "", err
        return
    # a sizing run: every input as the command checks it before its first solve
    from sizer.architecture import load_architecture
    from sizer.cli import _split_overrides
    from sizer.constraints import load_constraints
    from sizer.studies import default_inputs, parse_vary
    from sizer.studies.trade import check_case

    if argv[0] == "trade":
        layouts, sets = default_inputs()
        archs = [load_architecture(p) for p in (args.architectures or layouts)]
        for cons in [load_constraints(p) for p in (args.constraints or sets)]:
            for arch in archs:
                check_case(arch, cons, args.model)
        return
    cons_over, arch_over = _split_overrides(getattr(args, "set", None))
    arch = load_architecture(args.architecture, arch_over)
    if argv[0] == "uncertainty":
        # the inputs as the study loads them (its runs are tests/test_uncertainty*.py)
        load_constraints(args.constraints, cons_over)
        return
    if argv[0] == "transient":
        # the event is built as the command builds it (a --design file is the output of a sizing)
        from sizer.transient import event_from_constraints

        cons = load_constraints(args.constraints, cons_over) if args.constraints else None
        event = event_from_constraints(arch, cons, constant_speed=args.constant_speed, duration_s=args.duration)
        assert event.duration_s > 0
        return
    cons = load_constraints(args.constraints, cons_over)
    check_case(arch, cons, args.model)
    for vary in getattr(args, "vary", None) or ():
        parse_vary(vary, arch)


def test_pasted_analyze_output_is_the_programs(in_repo, run_main):
    m = re.search(r"`sizer analyze architectures/nsa_2hpt.toml` prints:\n\n```\n(.*?)```", README, re.S)
    assert m, "the pasted analyze run is gone from the README"
    rc, out, err = run_main(["analyze", "architectures/nsa_2hpt.toml"])
    assert rc == 0
    assert out == m.group(1)


def test_range_table_is_the_codes():
    """Both ranges of every class, and the unit slips the warnings name, as the code has them."""
    from sizer._schema import QUANTITY_RANGES, TYPICAL

    table_row = r"^\| (\w+) \| (\S+ to \S+) \| (\S+ to \S+) \| [^|]+ \| ([^|]*) \| [^|]+ \|$"
    rows = {m[0]: m[1:] for m in re.findall(table_row, README, re.M)}
    assert set(rows) == set(QUANTITY_RANGES), sorted(set(rows) ^ set(QUANTITY_RANGES))
    for name, (lo, hi, _, _) in QUANTITY_RANGES.items():
        hard, typical, slips = rows[name]
        assert hard == f"{lo:g} to {hi:g}", name
        t_lo, t_hi, slip_low, slip_high = TYPICAL[name]
        assert typical == f"{t_lo:g} to {t_hi:g}", name
        for slip in (slip_low, slip_high):
            assert slip is None or slip in slips, (name, slip)


# keys that are names from the inputs (bearings, segments, limits, variables, options), not
# keys of the format: their children are checked, they are not
NAME_KEYED = {"elements", "bearings", "mounts", "stress", "design", "baseline_design", "bounds", "options", "values",
              "peaks", "steady_redline", "history", "per_peak", "fine_peaks", "fine_mesh_values", "sources_overrides",
              "closest_design", "quantities", "exceedance", "spearman", "sobol", "pencils", "S1", "ST", "S1_conf",
              "ST_conf", "spearman*"}


def _keys(obj, parent="", out=None):
    out = set() if out is None else out
    if isinstance(obj, dict):
        for key, value in obj.items():
            if parent not in NAME_KEYED:
                out.add(key)
            _keys(value, key if parent not in NAME_KEYED else parent + "*", out)
    elif isinstance(obj, list):
        for value in obj[:3]:
            _keys(value, parent, out)
    return out


def _json(run_main, argv):
    rc, out, err = run_main(argv + ["--json"])
    assert rc in (0, 3), err
    return json.loads(out)


def test_every_json_key_is_documented(in_repo, run_main, tmp_path):
    reduced = ["--model", "reduced"]
    objects = [
        _json(run_main, ["analyze", "architectures/nsa_2hpt.toml"]),
        _json(run_main, ["analyze", "architectures/nsa_1hpt_3brg.toml"]),
        _json(run_main, ["analyze", "architectures/nsa_1hpt.toml"] + reduced),
        _json(run_main, ["size", "architectures/nsa_1hpt.toml", "-c", "tests/data/reduced_sets/windmill_below.toml"]
              + reduced),
        _json(run_main, ["whatif", "architectures/nsa_1hpt.toml", "-c", "tests/data/reduced_sets/baseline.toml",
                         "--vary", "limits.mount_rear_N=1.5e5:2e5:2"] + reduced),
        _json(run_main, ["trade", "architectures/nsa_1hpt.toml", "-c", "tests/data/reduced_sets/baseline.toml",
                         "-o", str(tmp_path / "t.xlsx")] + reduced),
        _json(run_main, ["transient", "architectures/nsa_2hpt.toml", "--duration", "1"]),
        _json(run_main, ["size", "architectures/nsa_1hpt.toml", "-c", "tests/data/reduced_sets/baseline.toml",
                         "--set", "limits.bearing_front_N=1e-3"] + reduced),      # infeasible: the diagnosis
        _json(run_main, ["uncertainty", "architectures/nsa_2hpt.toml", "-c", "constraints/baseline.toml", "-u",
                         "uncertainty/nsa.toml", "--samples", "64", "--serial", "--sobol"]),
    ]
    keys = set().union(*(_keys(o) for o in objects))
    words = set(re.findall(r"[A-Za-z_][A-Za-z0-9_.]*", README))
    missing = sorted(k for k in keys if k not in words)
    assert not missing, f"JSON keys the README does not name: {missing}"
