"""The keys of a JSON tree, for the tests that check every key a command prints is documented."""

from __future__ import annotations


def json_keys(node, names=frozenset(), out=None) -> set:
    """Every dict key anywhere in ``node`` (lists walked), except ``names`` (a layout's bearing and
    mount names, which are data, not documented keys)."""
    out = set() if out is None else out
    if isinstance(node, dict):
        for k, v in node.items():
            if k not in names:
                out.add(k)
            json_keys(v, names, out)
    elif isinstance(node, list):
        for v in node:
            json_keys(v, names, out)
    return out
