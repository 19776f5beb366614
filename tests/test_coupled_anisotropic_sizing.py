"""Sizing on the coupled engine with engine mounts given per direction
(architectures/coupled/nsa_2hpt_anisotropic_mounts.toml): the forward/backward form of
:mod:`sizer.model.fe.casing_fb` in the NLP, each mount's lateral and vertical stiffness a design
variable.

References:

* the layout's own reasoning: vertically the mounts of architectures/coupled/nsa_2hpt_on_pylon.toml
  (engine modes at rest, rotor aboard, 6.0 and 12.0 Hz), laterally half as stiff. At rest (no spin,
  P = 0) the x-z and y-z planes decouple, so the forward/backward pencil's roots are those of the
  isotropic complex form with the vertical mounts together with those with the lateral ones (1e-9);
* the design variables' declaration (sizer.design): kxx and kyy per mount, half to twice the layout's;
* ``sizer size`` on it under constraints/baseline.toml: IPOPT converged, the verification passed, and
  the real-coordinate model (four real DOFs a node, an independent code path) agrees with the optimum
  to 1e-6 at redline and across the windmill band.
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from sizer import load_architecture
from sizer.design import KINDS, apply_design
from sizer.model.fe.modes import synchronous_eigenpairs
from sizer.model.fe.rotor import assemble

ANISOTROPIC = "architectures/coupled/nsa_2hpt_anisotropic_mounts.toml"
ISOTROPIC = "architectures/coupled/nsa_2hpt_on_pylon.toml"
BASELINE = "constraints/baseline.toml"


def _at_rest(rotor, count):
    mats = assemble(rotor)
    w2, _ = synchronous_eigenpairs(mats.K, mats.M, 0.0 * mats.P, "forward")
    return np.sqrt(w2[:count])


def test_the_mounts_per_direction_are_the_isotropic_files_vertically_and_half_laterally(repo_root):
    aniso = load_architecture(repo_root / ANISOTROPIC).on_structure()
    iso = load_architecture(repo_root / ISOTROPIC).on_structure()
    assert aniso.rotor.forward_backward and not iso.rotor.forward_backward
    for m in aniso.rotor.casing.mounts:
        ref = iso.rotor.casing.mount(m.name)
        assert m.stiffness_y_N_per_m == ref.stiffness_N_per_m and m.damping_y_Ns_per_m == ref.damping_Ns_per_m
        assert m.stiffness_N_per_m == 0.5 * ref.stiffness_N_per_m
        # each direction 2 % of critical: c scales with sqrt(k) at a fixed mass (the file's 4 digits)
        assert m.damping_Ns_per_m == pytest.approx(ref.damping_Ns_per_m * np.sqrt(0.5), rel=1e-4)
    # at rest the planes decouple: the vertical modes are the isotropic file's (6.0 and 12.0 Hz), the
    # lateral ones those of the same engine on the lateral mounts
    lateral = replace(iso.rotor, casing=replace(iso.rotor.casing, mounts=tuple(
        replace(m, stiffness_N_per_m=0.5 * m.stiffness_N_per_m) for m in iso.rotor.casing.mounts)))
    vertical = _at_rest(iso.rotor, 2)
    np.testing.assert_allclose(vertical / (2 * np.pi), [6.0, 12.0], rtol=5e-3)
    expected = np.sort(np.concatenate([vertical, _at_rest(lateral, 2)]))
    np.testing.assert_allclose(_at_rest(aniso.rotor, 4), expected, rtol=1e-9)
    # the lateral modes sit below the vertical ones, near 1/sqrt 2 of them (the file's 4.2 and 8.5 Hz)
    np.testing.assert_allclose(_at_rest(lateral, 2) / (2 * np.pi), [4.2, 8.5], rtol=0.03)


def test_each_mount_direction_is_a_design_variable(repo_root):
    arch = load_architecture(repo_root / ANISOTROPIC).on_structure()
    variables = {v.name: v for v in arch.variables("fe")}
    for name in ("front", "rear"):
        assert f"mount_{name}_stiffness_N_per_m" not in variables
        x, y = variables[f"mount_{name}_stiffness_x_N_per_m"], variables[f"mount_{name}_stiffness_y_N_per_m"]
        assert (x.kind, y.kind) == ("mount_stiffness_x", "mount_stiffness_y")
        for v in (x, y):
            b = KINDS[v.kind].bounds
            assert (b.lower, b.upper, b.relative) == (0.5, 2.0, True) and len(b.why) > 40
        m = arch.rotor.casing.mount(name)
        assert x.get(arch.rotor) == m.stiffness_N_per_m and y.get(arch.rotor) == m.stiffness_y_N_per_m
    sized = apply_design(arch.rotor, tuple(variables.values()),
                         {"mount_front_stiffness_x_N_per_m": 3e6, "mount_front_stiffness_y_N_per_m": 7e6})
    front = sized.casing.mount("front")
    assert (front.stiffness_N_per_m, front.stiffness_y_N_per_m) == (3e6, 7e6)
    assert sized.casing.mount("rear") == arch.rotor.casing.mount("rear")
    tree = arch.design_tree({"mount_front_stiffness_x_N_per_m": 3e6, "mount_front_stiffness_y_N_per_m": 7e6})
    assert (tree["structure"]["mount"]["front"]["kxx"], tree["structure"]["mount"]["front"]["kyy"]) == (3e6, 7e6)
    assert "stiffness_N_per_m" not in tree["structure"]["mount"]["front"]


def test_sizer_size_on_it_is_optimal_verified_and_the_real_model_agrees(repo_root, run_main):
    """One start keeps the run short (about 20 s); the shipped command runs four."""
    rc, out, err = run_main(["size", str(repo_root / ANISOTROPIC), "-c", str(repo_root / BASELINE), "--starts", "1",
                             "--json"])
    assert rc == 0, err
    data = json.loads(out)
    assert data["status"] == "optimal" and data["solver"]["return_status"] == "Solve_Succeeded"
    assert data["verification"]["passed"] and not data["verification"]["failures"]
    assert data["coupled_check"]["engine"] == "coupled"
    for case in ("optimum", "layout"):
        real = data["coupled_check"][case]["real_model"]
        assert real["agrees"] and real["largest_relative_difference"] < 1e-6
        assert real["band_points"] == 31
    assert not data["coupled_check"]["misses"]
    # every per-direction mount stiffness within its bounds, and the sized design in the real model
    for name, b in data["bounds"].items():
        if name.startswith("mount_"):
            assert b["lower"] * (1 - 1e-9) <= data["design"][name] <= b["upper"] * (1 + 1e-9)
    # the engine modes (lateral and vertical) stay below the windmill band by the set's separation: the
    # verification checked every tracked mode against a dense solve
    omega_low = (1.0 - 0.15) * 90.0        # 1 - omega / band low edge >= windmill_separation
    engine = [m for m in data["verification"]["modes_checked"] if m["speed_dense_rad_s"] < omega_low]
    assert len(engine) == 4 and all(m["ok"] for m in engine)


def test_the_transient_and_the_uncertainty_take_it_on_rigid_ground(repo_root, capsys, run_main):
    """They take isotropic supports only on the coupled engine: by default rigid ground with one note,
    with --engine coupled one line naming why; ``sizer size -u`` (a robust or checked sizing) one line."""
    from sizer.cli.size import on_engine
    from sizer.errors import InputError

    arch = load_architecture(repo_root / ANISOTROPIC)
    for command in ("transient", "uncertainty"):
        assert not on_engine(arch, None, command=command).coupled
        err = capsys.readouterr().err
        assert err.count("note:") == 1 and "given per direction" in err and f"sizer {command} takes isotropic" in err
        with pytest.raises(InputError, match="--engine rigid"):
            on_engine(arch, "coupled", command=command)
    assert on_engine(arch, None, command="size").rotor.forward_backward
    rc, out, err = run_main(["size", str(repo_root / ANISOTROPIC), "-c", str(repo_root / BASELINE), "-u",
                             str(repo_root / "uncertainty" / "nsa_on_pylon.toml")])
    assert rc == 2 and len(err.strip().splitlines()) == 1 and "per direction" in err and "Traceback" not in err
