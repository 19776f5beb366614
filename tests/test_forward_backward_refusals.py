"""What does not take supports per direction says so instead of computing in the wrong form: the
blade-off transient and the uncertainty batch are written in the complex (isotropic) form, so called
as a library on a forward/backward rotor they raise (the CLI runs such a layout on rigid ground with
a note, tested in tests/test_coupled_anisotropic_sizing.py). Before this, ``simulate`` returned a fan
orbit of 1.76 m for the anisotropic layout."""

from __future__ import annotations

import pytest

from sizer import load_architecture
from sizer.constraints import load_constraints
from sizer.transient.simulation import simulate
from sizer.uncertainty.evaluate import BatchEvaluator
from sizer.uncertainty.spec import bind, load_uncertainty

LAYOUT = "architectures/coupled/nsa_2hpt_anisotropic_mounts.toml"


@pytest.fixture(scope="module")
def anisotropic(repo_root):
    arch = load_architecture(repo_root / LAYOUT).on_structure()
    assert arch.rotor.forward_backward
    return arch


def test_the_transient_refuses_supports_per_direction(anisotropic):
    with pytest.raises(ValueError, match="supports per direction"):
        simulate(anisotropic, check_convergence=False)


def test_the_uncertainty_batch_refuses_supports_per_direction(anisotropic, repo_root):
    cons = load_constraints(repo_root / "constraints/baseline.toml")
    spec = bind(load_uncertainty(repo_root / "uncertainty/nsa.toml"), anisotropic.on_rigid_ground(), cons)
    with pytest.raises(ValueError, match="supports per direction"):
        BatchEvaluator(anisotropic, cons, spec)


def test_a_trade_with_transient_limits_on_supports_per_direction_stops_before_any_solve(in_repo, run_main):
    """The trade checks every case before its first solve: [transient.limits] on the coupled
    (forward/backward) case is one line, exit 2, at once (it used to come after the rigid-ground
    case had been sized)."""
    rc, out, err = run_main(["trade", LAYOUT, "-c", "constraints/transient.toml"])
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert "transient.limits" in lines[0] and "supports given per direction" in lines[0]
