"""Trade study: every layout under every constraint set, one ``size()`` per case."""

from __future__ import annotations

import datetime as _dt
import platform
from dataclasses import dataclass, field
from pathlib import Path

from ..architecture import Architecture
from ..constraints import ConstraintSet
from ..errors import InputError
from ..sizing import ProblemCache, SizingResult, size

#: The shipped defaults (relative to the working directory, i.e. the repository root).
DEFAULT_LAYOUTS = ("architectures/nsa_1hpt.toml", "architectures/nsa_2hpt.toml")
DEFAULT_CONSTRAINT_DIR = "constraints"


def default_inputs(root=".") -> tuple[list[Path], list[Path]]:
    """The shipped NSA layouts and every shipped constraint set, or InputError if absent."""
    root = Path(root)
    layouts = [root / p for p in DEFAULT_LAYOUTS]
    missing = [p for p in layouts if not p.is_file()]
    if missing:
        raise InputError(missing[0], allowed="not found; run `sizer trade` from the repository root or name the "
                         "layout files")
    cons = sorted((root / DEFAULT_CONSTRAINT_DIR).glob("*.toml"))
    if not cons:
        raise InputError(root / DEFAULT_CONSTRAINT_DIR, allowed="holds no *.toml constraint sets; name them with -c")
    return layouts, cons


def provenance(architectures, constraint_sets, extra=None) -> dict:
    """Where every number came from: tool and library versions, time, input hashes, solver."""
    import casadi
    import numpy

    from .. import __version__
    from ..sizing.problem import IPOPT_OPTIONS

    info = {
        "tool": f"fbo-sizer {__version__}",
        "created": _dt.datetime.now(_dt.timezone.utc).astimezone().isoformat(timespec="seconds"),
        "python": platform.python_version(),
        "casadi": casadi.__version__,
        "numpy": numpy.__version__,
        "solver": "IPOPT via CasADi nlpsol (exact Hessian), convention: corrected",
        "solver_options": dict(IPOPT_OPTIONS),
        "inputs": [{"kind": "layout", "name": a.name, "file": a.source, "sha256": a.sha256} for a in architectures]
        + [{"kind": "constraint set", "name": c.name, "file": c.source, "sha256": c.sha256} for c in constraint_sets],
    }
    info.update(extra or {})
    return info


@dataclass
class TradeStudy:
    """Results of a trade study: ``cases`` ordered by constraint set, then layout."""

    architectures: list
    constraint_sets: list
    cases: list = field(default_factory=list)
    provenance: dict = field(default_factory=dict)

    def case(self, architecture: str, constraint_set: str) -> SizingResult:
        for c in self.cases:
            if c.architecture == architecture and c.constraint_set == constraint_set:
                return c
        raise KeyError((architecture, constraint_set))

    def to_dict(self) -> dict:
        """The ``sizer trade --json`` object: one ``sizer size --json`` object per case."""
        return {"cases": [c.to_dict() for c in self.cases]}


def trade_study(architectures: list[Architecture], constraint_sets: list[ConstraintSet], starts: int = 1,
                progress=None) -> TradeStudy:
    """Size every layout under every constraint set.

    Parameters
    ----------
    architectures, constraint_sets : validated inputs
    starts : multistart count per case (see ``size``)
    progress : optional callable(done, total)
    """
    names = [a.name for a in architectures]
    if len(set(names)) != len(names):
        raise InputError(architectures[0].source, "name", names[0], "each layout in a trade study needs its own name")
    set_names = [c.name for c in constraint_sets]
    if len(set(set_names)) != len(set_names):
        raise InputError(constraint_sets[0].source, "name", set_names[0],
                         "each constraint set in a trade study needs its own name")
    study = TradeStudy(list(architectures), list(constraint_sets))
    total = len(architectures) * len(constraint_sets)
    cache = ProblemCache()
    for cons in constraint_sets:
        for arch in architectures:
            study.cases.append(size(arch, cons, starts=starts, cache=cache))
            if progress:
                progress(len(study.cases), total)
    study.provenance = provenance(architectures, constraint_sets, {"starts_per_case": starts})
    return study
