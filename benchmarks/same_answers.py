"""Do two codes give the same answers? ``sizer size --json`` of the 8 shipped layout x set cases
and the default ``sizer trade`` of this checkout against another commit's, every number compared
exactly (a speed change must not move a result), the timing fields (``solver.timings``,
``*wall_time_s``) and the workbook's creation time aside. Run from the repository::

    python benchmarks/same_answers.py                  # against main
    python benchmarks/same_answers.py --ref 61fc869 --no-trade

The other commit runs from a temporary git worktree, every command in a fresh process on a
temporary copy of the inputs. Exit 0 when every answer is the same, 1 otherwise (the first
differences of each case printed).
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from _fe_commands import LAYOUTS, ROOT, SETS, Checkout, baseline_checkout, case_args, inputs_copy


def _timing(key: str) -> bool:
    return key == "timings" or key.endswith("wall_time_s") or key == "created"


def differences(a, b, path="") -> list[str]:
    """Where the JSON values ``a`` and ``b`` differ (timing fields aside), exactly."""
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            if _timing(k):
                continue
            if k not in a or k not in b:
                out.append(f"{path}.{k}: only in {'the other' if k not in a else 'this'} code")
            else:
                out += differences(a[k], b[k], f"{path}.{k}")
        return out
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{path}: {len(a)} items against {len(b)}"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in differences(x, y, f"{path}[{i}]")]
    return [] if a == b else [f"{path}: {a!r} (this code) against {b!r}"]


def _json(checkout: Checkout, args, cwd):
    _, rc, out = checkout.run(args, cwd)
    return rc, json.loads(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--ref", default="main", help="the commit to compare with (default main)")
    ap.add_argument("--no-trade", action="store_true", help="the 8 sizer size cases only")
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="same_answers_"))
    other = None
    try:
        other = baseline_checkout(args.ref, work, work / "pycache")
        if other is None:
            return 2
        today = Checkout("this checkout", None, work / "pycache")
        cwd, other_cwd = inputs_copy(work, ROOT), inputs_copy(work, other.source)
        runs = [(f"size {layout} {cset}", case_args(layout, cset)) for cset in SETS for layout in LAYOUTS]
        if not args.no_trade:
            runs.append(("trade --json", ["trade", "--json", "-o", "trade.xlsx"]))
        same = True
        for name, command in runs:
            (rc, mine), (rc_other, theirs) = _json(today, command, cwd), _json(other, command, other_cwd)
            found = differences(mine, theirs) + ([f"exit code {rc} against {rc_other}"] if rc != rc_other else [])
            print(f"{name:<32} {'same' if not found else f'{len(found)} differences'}")
            for line in found[:10]:
                print(f"    {line}")
            same &= not found
        if not args.no_trade:
            _, _, mine = today.run(["trade", "-o", "trade.xlsx"], cwd)
            _, _, theirs = other.run(["trade", "-o", "trade.xlsx"], other_cwd)
            print(f"{'trade (printed)':<32} {'same' if mine == theirs else 'different'}")
            same &= mine == theirs
        print("every answer the same" if same else f"answers differ from {args.ref}'s")
        return 0 if same else 1
    finally:
        if other is not None:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(other.source)],
                           capture_output=True)
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
