"""The registry of limited quantities: each response quantity a constraint file may limit, declared once.

A :class:`Quantity` holds its key grammar (``bearing_{bearing}_deflection_m``), SI unit, kind, the
reader's label, its JSON name and one line of documentation, and one expression over a model
context. Everything else is derived from that declaration:

* the constraint-file schema of ``[limits]``, ``[limits.windmill]`` and ``[transient.limits]``
  (:func:`sizer.constraints.limit_tables`);
* the FE sizing's rows (:mod:`sizer.sizing.fe_rows`): the smooth NLP residual on CasADi symbols, the
  numpy value at a checked design and the batched value on stacked samples
  (:mod:`sizer.uncertainty.evaluate`) all evaluate the same expression on an FE context;
* the reduced model's rows (:mod:`sizer.sizing.rows`), from the quantity's ``reduced`` expression;
* the report and workbook labels (:mod:`sizer.reports.labels`);
* the values the analyses list at a speed point (:func:`point_values`): the windmill band's maxima
  (:func:`sizer.analysis.fe.windmill_loads`, the sizing's check of its windmill rows, the batched
  maxima) and the blade-off transient's histories and peaks (:mod:`sizer.transient`), each of the
  point quantities its table allows.

Expressions. ``point(outputs, subject)`` reads one speed point's outputs (a dict with ``bearings``,
``mounts``, ``fan`` and ``tilt``, :func:`sizer.model.fe.response.point_outputs`; the transient gives
the same at each instant) and gives, by kind:

* ``amplitude``: (re, im) of a complex amplitude; the limit holds |z| <= U;
* ``peak``: (static, rotating^2) of a load over one revolution; the limit holds |static| + |rotating| <= U;

``design(ctx, subject)`` gives a design quantity that does not depend on a speed point (kind
``total``, e.g. the shaft mass; the limit holds value <= U). ``reduced(outputs, design, case, subject)``
gives the reduced model's signed value (|value| <= U), where that model has the quantity.

A registry is immutable once in use: :meth:`Registry.extended` gives a new one with more quantities, and
:func:`using` makes it the active registry inside a ``with`` block (a :mod:`contextvars` variable: no
global side effect outlives the block).
"""

from __future__ import annotations

import contextlib
import contextvars
import re
from dataclasses import dataclass
from typing import Callable

#: what a placeholder of a key grammar matches: a bearing or segment name of the layout, or a mount
SUBJECTS = {"bearing": r"[a-z][a-z0-9_]*?", "segment": r"[a-z][a-z0-9_]*?", "mount": r"front|rear"}
#: the tables of a constraint file that hold limits on quantities, and where in the event they apply
TABLES = ("limits", "limits.windmill", "transient.limits")
KINDS = ("amplitude", "peak", "total")
#: where one speed point's outputs list the subjects of a point quantity, in the order their values are listed
POINT_SUBJECTS = {"bearing": "bearings", "mount": "mounts"}
#: the subjects the reduced (thesis) model has: its two bearings and two mounts
REDUCED_SUBJECTS = ("front", "rear")


@dataclass(frozen=True)
class Quantity:
    """One limited quantity.

    key : the constraint-file key grammar; at most one placeholder ``{bearing}``, ``{segment}`` or
        ``{mount}`` (the subject)
    unit : SI unit of the value and of its limit
    kind : ``amplitude``, ``peak`` or ``total`` (see the module docstring; the critical-speed rows,
        ratios and margins of tracked modes on a branch, are not limits on a quantity's key)
    label : the reader's name, ``{}`` standing for the subject ("{} bearing orbit |x|")
    json : the name of the quantity in an analysis's JSON ("bearings.{}.deflection_m")
    doc : one line on what it is and why it is limited ("{}" for the subject)
    point : (outputs of one speed point, subject) -> (re, im) or (static, rotating^2)
    design : (context, subject) -> value, for a quantity of no speed point (kind ``total``)
    reduced : (outputs, design, load case, subject) -> the reduced model's signed value, or None
    reduced_case : the [load_cases] key whose setting gives the reduced model's load cases (None: one row)
    reduced_docs : the reduced model's documentation of its keys (thesis equations), by subject
    tables : the constraint-file tables in which the quantity may be limited
    row_doc : the FE [limits] row's description when it is not ``doc``
    """

    key: str
    unit: str
    kind: str
    label: str
    json: str
    doc: str
    point: Callable | None = None
    design: Callable | None = None
    reduced: Callable | None = None
    reduced_case: str | None = None
    reduced_docs: tuple = ()
    tables: tuple = TABLES
    row_doc: str = ""

    def __post_init__(self):
        if self.kind not in KINDS:
            raise ValueError(f"quantity {self.key}: kind {self.kind!r} is not one of {KINDS}")
        if (self.point is None) == (self.design is None):
            raise ValueError(f"quantity {self.key}: give exactly one of point (per speed point) or design")
        if self.design is not None and self.tables != ("limits",):
            raise ValueError(f"quantity {self.key}: a design quantity is limited in [limits] only")
        unknown = [t for t in self.tables if t not in TABLES]
        if unknown:
            raise ValueError(f"quantity {self.key}: no such table {unknown[0]!r} (one of {TABLES})")

    @property
    def subject(self) -> str | None:
        """The placeholder of the key grammar ("bearing", "segment", "mount") or None."""
        m = re.search(r"\{(\w+)\}", self.key)
        return m.group(1) if m else None

    @property
    def pattern(self) -> re.Pattern:
        """The key grammar as a regular expression (the subject a group)."""
        subject = self.subject
        if subject is None:
            return re.compile(re.escape(self.key) + "$")
        head, tail = self.key.split("{" + subject + "}")
        return re.compile(f"^{re.escape(head)}({SUBJECTS[subject]}){re.escape(tail)}$")

    @property
    def example(self) -> str:
        """The grammar as the README and the error messages write it (``bearing_<name>_N``)."""
        subject = self.subject
        if subject is None:
            return self.key
        shown = {"bearing": "<name>", "segment": "<segment>", "mount": "<front|rear>"}[subject]
        return self.key.replace("{" + subject + "}", shown)

    def key_of(self, subject: str | None = None) -> str:
        """The file key of this quantity for ``subject``."""
        return self.key.replace("{" + self.subject + "}", subject) if self.subject else self.key

    def match(self, key: str):
        """The subject of ``key`` ("" without a placeholder) when the key is this quantity's, else None."""
        m = self.pattern.match(key)
        if m is None:
            return None
        return m.group(1) if m.groups() else ""

    def describe(self, subject: str = "", reduced: bool = False) -> str:
        """The documentation line of one key; the thesis line for a key the reduced model has."""
        docs = dict(self.reduced_docs)
        if reduced and subject in docs:
            return docs[subject]
        return self.doc.format(subject)

    def label_of(self, subject: str = "") -> str:
        return self.label.format(subject)

    def json_of(self, subject: str = "") -> str:
        return self.json.format(subject)

    def in_reduced(self, subject: str = "") -> bool:
        """Whether the reduced model has this key (its two bearings and mounts only)."""
        return self.reduced is not None and (self.subject is None or subject in REDUCED_SUBJECTS)

    # ------------------------------------------------------------------ values (numpy or CasADi)
    def amplitude_sq(self, outputs, subject):
        """|z|^2 of an amplitude quantity at one point (smooth)."""
        re_, im_ = self.point(outputs, subject)
        return re_**2 + im_**2

    def peak_value(self, outputs, subject):
        """The value at one point, numpy: |z| or |static| + |rotating|."""
        import numpy as np  # here, not at the top: the constraint files' schema reads this module at start-up

        if self.kind == "peak":
            static, rotating_sq = self.point(outputs, subject)
            return np.abs(static) + np.sqrt(rotating_sq)
        return np.sqrt(self.amplitude_sq(outputs, subject))

    def residuals(self, outputs, subject, limit) -> list:
        """Smooth expressions <= 0 exactly when the value at one point is within ``limit`` (normalised)."""
        if self.kind == "peak":
            s_, a_sq = self.point(outputs, subject)
            u = limit
            return [(a_sq - (u - s_) ** 2) / u**2, (s_ - u) / u, (a_sq - (u + s_) ** 2) / u**2, (-s_ - u) / u]
        return [self.amplitude_sq(outputs, subject) / limit**2 - 1.0]

    def scaled_residuals(self, outputs, subject, limit, factor) -> list:
        """As :meth:`residuals` for ``factor`` x the value (a transient peak scaled from a steady response)."""
        if self.kind == "peak":
            return self.residuals(outputs, subject, limit / factor)
        return [factor**2 * self.amplitude_sq(outputs, subject) / limit**2 - 1.0]


class Registry:
    """Quantities by key grammar; :meth:`find` names the quantity of a file key."""

    def __init__(self, quantities=()):
        self._quantities: dict[str, Quantity] = {}
        for q in quantities:
            if q.key in self._quantities:
                raise ValueError(f"quantity {q.key} declared twice")
            self._quantities[q.key] = q

    def __iter__(self):
        return iter(self._quantities.values())

    def __len__(self):
        return len(self._quantities)

    def extended(self, *quantities: Quantity) -> "Registry":
        """A new registry with these quantities added (this one unchanged)."""
        return Registry(list(self) + list(quantities))

    def find(self, key: str, table: str = "limits"):
        """(quantity, subject) of a key of ``table``, or (None, None)."""
        for q in self:
            if table in q.tables:
                subject = q.match(key)
                if subject is not None:
                    return q, subject
        return None, None

    def point_keys(self, names: dict, table: str | None = None) -> list[tuple[Quantity, str, str]]:
        """(quantity, subject, file key) of every point quantity (those allowed in ``table``, or all) for
        the subjects ``names`` ({"bearing": [...], "mount": [...]}): the quantities of no subject first,
        then each subject's in the order of ``names``, the registry's order within one subject."""
        qs = [q for q in self if q.point is not None and (table is None or table in q.tables)]
        out = [(q, "", q.key) for q in qs if q.subject is None]
        for kind, subjects in names.items():
            out += [(q, s, q.key_of(s)) for s in subjects for q in qs if q.subject == kind]
        return out

    def point_values(self, outputs, table: str | None = None) -> dict:
        """{file key: numpy value} of every point quantity of :meth:`point_keys` at one speed point (or
        a stack of them), its subjects the bearings and mounts that ``outputs`` holds."""
        names = {kind: list(outputs.get(field, ())) for kind, field in POINT_SUBJECTS.items()}
        return {key: q.peak_value(outputs, s) for q, s, key in self.point_keys(names, table)}

    def fixed_keys(self, table: str) -> dict[str, tuple[str, str]]:
        """Keys of ``table`` spelled out (no placeholder, or a subject the reduced model has):
        key -> (unit, documentation)."""
        out = {}
        for q in self:
            if table not in q.tables:
                continue
            if q.subject is None:
                out[q.key] = (q.unit, q.describe(reduced=table == "limits"))
            elif table == "limits" and q.reduced is not None:
                for s in REDUCED_SUBJECTS:
                    out[q.key_of(s)] = (q.unit, q.describe(s, reduced=True))
        return out

    def patterns(self, table: str) -> list[tuple[re.Pattern, str, str, str]]:
        """(regex, unit, documentation with "{0}" for the subject, example) of every key grammar of ``table``."""
        return [(q.pattern, q.unit, q.doc.replace("{}", "{0}"), q.example) for q in self
                if table in q.tables and q.subject is not None]


def _bearing(what):
    return lambda out, name: (out["bearings"][name][f"{what}_re"], out["bearings"][name][f"{what}_im"])


def _mount(out, name):
    m = out["mounts"][name]
    return m["static"], m["rotating_sq"]


def _reduced_load(key_of):
    return lambda o, d, case, s: o[f"{case}.{key_of(s)}"]


#: the quantities of the shipped sizer; their order is the order of the fixed keys in the schema, which
#: orders a validated file's [limits] and so the rows of the NLPs
QUANTITIES = (
    Quantity("mount_{mount}_N", "N", "peak", "{} mount load", "mounts.{}.peak_N",
             "{} engine mount: peak load over a revolution, |static| + |rotating|", point=_mount,
             reduced=_reduced_load(lambda s: f"mount_{s}_N"), reduced_case="mounts",
             reduced_docs=(("front", "|front engine-mount load|, eq. 134"),
                           ("rear", "|rear engine-mount load|, eq. 135"))),
    Quantity("bearing_{bearing}_N", "N", "amplitude", "{} bearing force", "bearings.{}.force_N",
             "bearing {}: force amplitude |k + i w c| |x| at the FBO speed", point=_bearing("force"),
             reduced=_reduced_load(lambda s: f"bearing_{s}_N"), reduced_case="bearings",
             reduced_docs=(("front", "|front bearing load|, eq. 128"), ("rear", "|rear bearing load|, eq. 129"))),
    Quantity("bearing_{bearing}_deflection_m", "m", "amplitude", "{} bearing orbit |x|", "bearings.{}.deflection_m",
             "bearing {}: journal orbit |x| at the FBO speed (radial room in the bearing)",
             point=_bearing("deflection"),
             reduced=lambda o, d, case, s: o[f"{case}.bearing_{s}_N"] / d[f"bearing_{s}_stiffness_N_per_m"],
             reduced_case="bearing_deflection",
             reduced_docs=(("front", "|front bearing load| / k_FB: radial room at the front bearing"),
                           ("rear", "|rear bearing load| / k_RB: radial room at the rear bearing"))),
    Quantity("shaft_mass_kg", "kg", "total", "shaft mass", "shaft_mass_kg", "LP-shaft mass",
             design=lambda ctx, s: ctx.rotor.shaft_mass_kg(), reduced=lambda o, d, case, s: o["shaft_mass_kg"],
             tables=("limits",)),
    Quantity("fan_orbit_m", "m", "amplitude", "fan orbit |r|", "response.orbit_m",
             "|r0| at the FBO speed, eq. 119: rub allowance at the fan", point=lambda out, s: out["fan"],
             reduced=lambda o, d, case, s: o["displacement_m"],
             row_doc="fan orbit |r| at the FBO speed: rub allowance"),
    Quantity("fan_tilt_rad", "rad", "amplitude", "fan tilt |phi|", "response.tilt_amplitude_rad",
             "|phi0| at the FBO speed, eq. 120: blade-tip rub from tilt", point=lambda out, s: out["tilt"],
             reduced=lambda o, d, case, s: o["tilt_rad"], tables=("limits", "limits.windmill"),
             row_doc="fan tilt |phi| at the FBO speed: blade-tip rub"),
)

REGISTRY = Registry(QUANTITIES)
_ACTIVE: contextvars.ContextVar = contextvars.ContextVar("sizer_quantity_registry", default=REGISTRY)


def active() -> Registry:
    """The registry in use (the shipped one unless inside :func:`using`)."""
    return _ACTIVE.get()


def point_values(table: str | None = None) -> Callable:
    """outputs -> {file key: value}: the active registry's point quantities allowed in ``table`` (all of
    them when None) at one speed point's outputs (:meth:`Registry.point_values`). The analyses and the
    transient hand it to the model (:func:`sizer.model.fe.response.response_amplitudes`), which knows
    no quantity by name; the registry is read at each call, so a :func:`using` block is seen."""
    return lambda outputs: active().point_values(outputs, table)


@contextlib.contextmanager
def using(registry: Registry):
    """Make ``registry`` the active one inside the block (constraint files, rows and labels read it)."""
    token = _ACTIVE.set(registry)
    try:
        yield registry
    finally:
        _ACTIVE.reset(token)
