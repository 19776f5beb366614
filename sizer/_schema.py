"""Declarative validation of TOML input tables.

A schema is a mapping from key to :class:`Field` or :class:`Table`. Validation
rejects unknown keys (a typo must not pass silently), missing required keys,
non-numbers, booleans where numbers belong, non-positive physical quantities
and values outside the physical range of their quantity class (:data:`QUANTITY_RANGES`),
each with an :class:`InputError` that names the file, the dotted key, the value and
what is allowed.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

from ._ranges import QUANTITY_RANGES, TYPICAL, _g, _is_number, collecting_warnings, note_warning, typical_warning  # noqa: F401 - re-exported
from ._toml import load_toml  # noqa: F401
from .errors import InputError


@dataclass(frozen=True)
class Field:
    """One scalar input.

    kind : "float" | "int" | "str" | "bool" | "float_pair" | "float_pairs"
    unit : shown in the documentation and error messages
    positive : must be > 0 (lengths, masses, moduli, stiffnesses)
    minimum, maximum : inclusive bounds; ``exclusive_maximum`` makes the upper strict
    quantity : a class of :data:`QUANTITY_RANGES`; its physical range applies on top of the
        other bounds (to each number of a pair)
    choices : allowed strings
    """

    kind: str = "float"
    unit: str = ""
    description: str = ""
    required: bool = True
    default: Any = None
    positive: bool = False
    nonnegative: bool = False
    minimum: float | None = None
    maximum: float | None = None
    exclusive_maximum: bool = False
    choices: tuple = ()
    quantity: str | None = None

    def __post_init__(self):
        if self.quantity is not None and self.quantity not in QUANTITY_RANGES:
            raise ValueError(f"unknown quantity class {self.quantity!r}")

    def physical_range(self) -> tuple | None:
        """(lowest, highest) of the field's quantity class, tightened by minimum/maximum."""
        if self.quantity is None:
            return None
        lo, hi = QUANTITY_RANGES[self.quantity][:2]
        if self.minimum is not None:
            lo = max(lo, self.minimum)
        if self.maximum is not None:
            hi = min(hi, self.maximum)
        return lo, hi

    def allowed(self) -> str:
        if self.kind == "str" and self.choices:
            return "one of " + ", ".join(f'"{c}"' for c in self.choices)
        if self.kind == "bool":
            return "true or false"
        if self.kind == "str":
            return "a string"
        what = {"float": "a number", "int": "a whole number",
                "float_pair": "a list of two numbers [low, high], low < high",
                "float_pairs": "a list of [low, high] pairs, low < high"}[self.kind]
        parts = []
        if self.positive:
            parts.append("> 0")
        if self.nonnegative:
            parts.append(">= 0")
        if self.quantity is None:
            if self.minimum is not None:
                parts.append(f">= {self.minimum:g}")
            if self.maximum is not None:
                parts.append(f"{'<' if self.exclusive_maximum else '<='} {self.maximum:g}")
        if parts:
            what += (", each " if self.kind in ("float_pair", "float_pairs") else " ") + " and ".join(parts)
        if self.unit:
            what += f" [{self.unit}]"
        if self.quantity is not None:
            lo, hi = self.physical_range()
            unit = QUANTITY_RANGES[self.quantity][2]
            top = f"below {_g(hi)}" if self.exclusive_maximum and self.maximum == hi else _g(hi)
            what += (f", from {_g(lo)} to {top}{'' if unit == '-' else ' ' + unit} "
                     f"({QUANTITY_RANGES[self.quantity][3]})")
        return what


def length_field(description: str) -> Field:
    """A length [m], > 0, in the range of the ``length`` class."""
    return Field(unit="m", description=description, quantity="length", positive=True)


@dataclass(frozen=True)
class Table:
    """A nested TOML table; ``open_keys`` accepts any key with the ``value`` schema."""

    fields: Mapping[str, Any] = field(default_factory=dict)
    required: bool = True
    description: str = ""
    value: Any = None


@dataclass(frozen=True)
class PatternTable:
    """A table with fixed keys (``fields``) and keys matching a pattern.

    ``patterns`` is a sequence of (compiled regex, spec, example) where spec is a Field or
    a Table; the example is shown in the error for an unknown key.
    """

    fields: Mapping[str, Any] = field(default_factory=dict)
    patterns: tuple = ()
    required: bool = False
    description: str = ""


@dataclass(frozen=True)
class TableList:
    """An array of tables (``[[rotor.segment]]``), each validated against ``fields``."""

    fields: Mapping[str, Any] = field(default_factory=dict)
    required: bool = True
    description: str = ""
    min_items: int = 1




def check_value(source, key, value, spec: Field):
    """Validate and normalise one value (ints become floats for ``float`` fields)."""
    def bad():      # made only when raised: the message costs more than the checks
        return InputError(source, key, value, spec.allowed())

    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise bad()
        return value
    if spec.kind == "str":
        if not isinstance(value, str) or (spec.choices and value not in spec.choices):
            raise bad()
        return value
    if spec.kind == "float_pairs":
        if not isinstance(value, list):
            raise bad()
        pair = Field(kind="float_pair", unit=spec.unit, positive=spec.positive, nonnegative=spec.nonnegative,
                     quantity=spec.quantity, minimum=spec.minimum, maximum=spec.maximum)
        return [check_value(source, f"{key}[{i}]", v, pair) for i, v in enumerate(value)]
    if spec.kind == "float_pair":
        if (not isinstance(value, list) or len(value) != 2 or not all(_is_number(v) for v in value)
                or not all(math.isfinite(v) for v in value) or not value[0] < value[1]):
            raise bad()
        if (spec.positive and value[0] <= 0) or (spec.nonnegative and value[0] < 0):
            raise bad()
        if spec.quantity is not None and not all(_in_range(v, spec) for v in value):
            raise bad()
        _note_atypical(source, key, value, spec)
        return [float(v) for v in value]
    try:
        finite = _is_number(value) and math.isfinite(value)
    except OverflowError:  # an integer too large for a float
        finite = False
    if not finite:
        raise bad()
    if spec.kind == "int" and not (isinstance(value, int) or float(value).is_integer()):
        raise bad()
    if spec.positive and not value > 0:
        raise bad()
    if spec.nonnegative and not value >= 0:
        raise bad()
    if spec.minimum is not None and value < spec.minimum:
        raise bad()
    if spec.maximum is not None and (value >= spec.maximum if spec.exclusive_maximum else value > spec.maximum):
        raise bad()
    if spec.quantity is not None and not _in_range(value, spec):
        raise bad()
    _note_atypical(source, key, value, spec)
    return int(value) if spec.kind == "int" else float(value)


def _note_atypical(source, key, value, spec: Field) -> None:
    if spec.quantity is None:
        return
    for v in value if isinstance(value, list) else (value,):
        warning = typical_warning(source, key, v, spec.quantity)
        if warning is not None:
            warning.value = value
            note_warning(warning)
            return


def _in_range(value, spec: Field) -> bool:
    lo, hi = spec.physical_range()
    return lo <= value <= hi


def validate(source, data: Mapping, schema: Mapping, prefix: str = "") -> dict:
    """Validate ``data`` against ``schema``; return a plain dict with defaults filled in."""
    out = {}
    for key in data:
        if key not in schema:
            dotted = f"{prefix}{key}"
            allowed = ", ".join(schema) if schema else "no keys"
            raise InputError(source, dotted, allowed=f"unknown key; allowed here: {allowed}",
                             has_value=False)
    for key, spec in schema.items():
        dotted = f"{prefix}{key}"
        if key not in data:
            if spec.required:
                what = spec.allowed() if isinstance(spec, Field) else (
                    "an array of tables" if isinstance(spec, TableList) else "a table")
                raise InputError(source, dotted, allowed=f"missing; required: {what}", has_value=False)
            if isinstance(spec, Field) and spec.default is not None:
                out[key] = spec.default
            continue
        value = data[key]
        if isinstance(spec, PatternTable):
            if not isinstance(value, dict):
                raise InputError(source, dotted, value, "a table")
            out[key] = _validate_pattern_table(source, value, spec, f"{dotted}.")
        elif isinstance(spec, TableList):
            if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
                raise InputError(source, dotted, value, f"an array of tables ([[{dotted}]])")
            if len(value) < spec.min_items:
                raise InputError(source, dotted, allowed=f"needs at least {spec.min_items} [[{dotted}]] entries",
                                 has_value=False)
            out[key] = [validate(source, v, spec.fields, prefix=f"{dotted}[{i}].") for i, v in enumerate(value)]
        elif isinstance(spec, Table):
            if not isinstance(value, dict):
                raise InputError(source, dotted, value, "a table")
            if spec.value is not None:
                out[key] = {k: check_value(source, f"{dotted}.{k}", v, spec.value) for k, v in value.items()}
            else:
                out[key] = validate(source, value, spec.fields, prefix=f"{dotted}.")
        else:
            out[key] = check_value(source, dotted, value, spec)
    return out


def _validate_pattern_table(source, data: Mapping, spec: PatternTable, prefix: str) -> dict:
    out = {}
    fixed = {k: data[k] for k in data if k in spec.fields}
    out.update(validate(source, fixed, spec.fields, prefix=prefix))
    for key, value in data.items():
        if key in spec.fields:
            continue
        for regex, sub, _ in spec.patterns:
            if regex.match(key):
                if isinstance(sub, Table):
                    if not isinstance(value, dict):
                        raise InputError(source, f"{prefix}{key}", value, "a table")
                    out[key] = validate(source, value, sub.fields, prefix=f"{prefix}{key}.")
                else:
                    out[key] = check_value(source, f"{prefix}{key}", value, sub)
                break
        else:
            allowed = list(spec.fields) + [example for _, _, example in spec.patterns]
            raise InputError(source, f"{prefix}{key}", allowed="unknown key; allowed here: " + ", ".join(allowed),
                             has_value=False)
    return out


def apply_overrides(data: Mapping, overrides: Mapping[str, Any], source: str) -> dict:
    """Return a copy of ``data`` with dotted-key overrides applied (``--set``); a missing table on
    the way is created, a key through a non-table is an InputError naming ``source``."""
    tree = copy.deepcopy(dict(data))
    for dotted, value in overrides.items():
        parts = dotted.split(".")
        node = tree
        for part in parts[:-1]:
            child = node.get(part)
            if child is None:
                child = node[part] = {}
            if not isinstance(child, dict):
                raise InputError(source, dotted, value, f"{part} is not a table")
            node = child
        node[parts[-1]] = value
    return tree
