"""A minimal TOML writer for the tests (tables, arrays of tables, scalars, lists): enough to
write back an edited layout or constraint file. The standard library reads TOML only."""

from __future__ import annotations

import datetime
import math


def _scalar(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return repr(value)
    if isinstance(value, str):
        return '"' + value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(value, (datetime.date, datetime.time)):
        return value.isoformat()
    if isinstance(value, list):
        return "[" + ", ".join(_scalar(v) for v in value) + "]"
    if isinstance(value, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_scalar(v)}" for k, v in value.items()) + " }"
    raise TypeError(type(value))


def _key(key: str) -> str:
    return key if key and all(c.isalnum() or c in "_-" for c in key) else _scalar(str(key))


def _is_table_list(value) -> bool:
    return isinstance(value, list) and bool(value) and all(isinstance(v, dict) for v in value)


def dumps(tree: dict) -> str:
    """TOML text for ``tree``."""
    lines: list[str] = []

    def table(node: dict, prefix: tuple):
        scalars = {k: v for k, v in node.items() if not isinstance(v, dict) and not _is_table_list(v)}
        for k, v in scalars.items():
            lines.append(f"{_key(k)} = {_scalar(v)}")
        for k, v in node.items():
            if isinstance(v, dict):
                name = ".".join(_key(p) for p in prefix + (k,))
                lines.append(f"\n[{name}]")
                table(v, prefix + (k,))
            elif _is_table_list(v):
                name = ".".join(_key(p) for p in prefix + (k,))
                for item in v:
                    lines.append(f"\n[[{name}]]")
                    table(item, prefix + (k,))

    table(tree, ())
    return "\n".join(lines) + "\n"
