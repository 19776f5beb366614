"""Provenance records the solver options of the model that was run.

The FE NLP is solved with ``FE_IPOPT_OPTIONS`` (tol 1e-9, the monotone barrier), the reduced
model's with ``IPOPT_OPTIONS`` (tol 1e-10); a workbook of an FE sizing or study must show the
former, and an FE trade study that also answers each case on the reduced model shows both.
"""

import openpyxl
import pytest

from sizer import load_architecture
from sizer.constraints import load_constraints
from sizer.reports.excel.inputs import write_inputs
from sizer.sizing.fe_problem import FE_IPOPT_OPTIONS
from sizer.sizing.problem import IPOPT_OPTIONS
from sizer.studies.trade import provenance


@pytest.fixture(scope="module")
def inputs(repo_root):
    return ([load_architecture(repo_root / "architectures" / "nsa_1hpt.toml")],
            [load_constraints(repo_root / "constraints" / "baseline.toml")])


def test_the_two_models_are_solved_with_different_options():
    # the test below can only tell them apart if they differ
    assert FE_IPOPT_OPTIONS["ipopt.tol"] == 1e-9
    assert IPOPT_OPTIONS["ipopt.tol"] == 1e-10


@pytest.mark.parametrize("extra", [{"model": "fe"}, None, {"workers": 1}])
def test_an_fe_run_records_the_fe_options(inputs, extra):
    info = provenance(*inputs, extra)
    assert info["solver_options"] == FE_IPOPT_OPTIONS
    assert "reduced_solver_options" not in info


def test_a_reduced_run_records_the_reduced_options(inputs):
    info = provenance(*inputs, {"model": "reduced"}, reduced_too=True)
    assert info["solver_options"] == IPOPT_OPTIONS
    assert "reduced_solver_options" not in info


def test_an_fe_trade_compared_with_the_reduced_model_records_both(inputs):
    info = provenance(*inputs, {"model": "fe"}, reduced_too=True)
    assert info["solver_options"] == FE_IPOPT_OPTIONS
    assert info["reduced_solver_options"] == IPOPT_OPTIONS


def test_the_inputs_sheet_shows_each_models_options(inputs):
    wb = openpyxl.Workbook()
    ws = write_inputs(wb, *inputs, provenance(*inputs, {"model": "fe"}, reduced_too=True))
    rows = {ws.cell(row=r, column=1).value: ws.cell(row=r, column=2).value for r in range(1, ws.max_row + 1)}
    assert rows["solver option ipopt.tol"] == "1e-09"
    assert rows["reduced model's solver option ipopt.tol"] == "1e-10"
    for k, v in FE_IPOPT_OPTIONS.items():
        assert rows[f"solver option {k}"] == str(v), k
