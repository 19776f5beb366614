"""An analysis's scalar outputs as one flat pandas Series, for both models' results."""

from __future__ import annotations

from typing import Any


def scalar_series(tree: dict, name: str):
    """Every scalar leaf of a result's ``to_dict()`` tree, indexed by its dotted key (lists left out)."""
    import pandas as pd  # on call: pandas is not needed by sizer analyze's text and JSON

    flat: dict[str, Any] = {}

    def walk(node, prefix):
        for key, value in node.items():
            if isinstance(value, dict):
                walk(value, f"{prefix}{key}.")
            elif not isinstance(value, list):
                flat[f"{prefix}{key}"] = value

    walk(tree, "")
    return pd.Series(flat, name=name)
