"""Single samples of a batch on the scalar route: as a layout a sizing sees, and simulated through the
blade-off event for the [transient.limits] rows the batch does not carry."""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np

from ..architecture import architecture_from_dict
from ..sizing.fe_transient import simulate_design
from .spec import tree_set


def transient_rows(evaluator) -> list:
    """The rows of the set's [transient.limits] (checked by simulating samples, not in the batch)."""
    return [r for r in evaluator.rows if r.physical and r.load_case == "transient"]


def sample_architecture(evaluator, row_values):
    """One sample as a layout and solve-time parameters (the scalar route, as a sizing sees it)."""
    tree = copy.deepcopy(evaluator.tree)
    params = dict(evaluator.params)
    for j, b in enumerate(evaluator.bound.inputs):
        if b.target == "layout":
            tree_set(tree, list(b.parts), float(row_values[j]))
        else:
            params[b.param] = float(row_values[j])
    arch = architecture_from_dict(tree, evaluator.architecture.source, validated=True)
    return replace(arch, length_variables=evaluator.architecture.length_variables), params


def simulate_chunk(evaluator, values) -> dict:
    """The set's blade-off event simulated on each sample of ``values``: {key: (S,) peak [SI]} for
    every [transient.limits] key, and {"limit." + key: (S,) the sample's limit}."""
    keys = [r.key for r in transient_rows(evaluator)]
    out = {k: [] for k in keys} | {f"limit.{k}": [] for k in keys}
    for row_values in np.asarray(values, dtype=float):
        arch, params = sample_architecture(evaluator, row_values)
        sim = simulate_design(arch, evaluator.constraints, arch.rotor)
        for k in keys:
            out[k].append(float(sim.peaks[k]["value"]))
            out[f"limit.{k}"].append(float(params[f"transient.{k}"]))
    return {k: np.array(v) for k, v in out.items()}
