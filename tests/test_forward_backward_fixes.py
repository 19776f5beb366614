"""The forward/backward form's damped criticals and Campbell diagram against the real-coordinate model
(architectures/coupled/nsa_2hpt_anisotropic_mounts.toml as shipped, its mounts per direction).

References: the real-coordinate model of the same structure (:func:`sizer.analysis.structure.real_system`,
four real DOFs a node, :func:`sizer.model.fe.real.complex_modes`: its damped modes at one spin with
Im s > 0 and their whirl by its own orbit rule, the forward circles' kinetic-energy share > 1/2). The two
forms are one equation under a linear change of unknowns, so every eigenvalue agrees to round-off
(1e-6 relative asked: the state-space eigenvalues carry ~1e-8).
"""

from __future__ import annotations

import numpy as np
import pytest

from sizer import load_architecture
from sizer.analysis.fe import _critical_speeds
from sizer.analysis.fe_curves import campbell_diagram
from sizer.analysis.fe_extras import damped_criticals
from sizer.analysis.structure import real_system
from sizer.model.fe.real.modes import complex_modes
from sizer.model.fe.rotor import assemble

ANISOTROPIC = "architectures/coupled/nsa_2hpt_anisotropic_mounts.toml"
REDLINE = 448.9336


@pytest.fixture(scope="module")
def layout(repo_root):
    arch = load_architecture(repo_root / ANISOTROPIC)
    rotor = arch.on_structure().rotor
    return arch, rotor, assemble(rotor), real_system(arch, arch.rotor)


def test_every_doubled_root_is_continued_as_its_own_damped_critical(layout):
    """Each damped critical at its speed Omega_d is the real model's damped eigenvalue sigma + i Omega_d
    of the mode continued from that undamped critical (the one nearest i Omega_undamped): the same
    Omega_d and zeta (1e-6): "backward 1", undamped 115.638 rad/s, is damped 115.634 rad/s, zeta
    0.00159. Before the fix it came out at forward 5's 190.92 rad/s."""
    _, _, mats, system = layout
    crit = [c for c in _critical_speeds(mats, 2 * REDLINE) if c.speed_rad_s < 250.0]
    labels = [(c.whirl, c.index) for c in crit]
    assert ("backward", 1) in labels and len(crit) == 6
    damped = damped_criticals(mats, crit)
    for c, d in zip(crit, damped):
        assert d.status == "tracked"
        modes = complex_modes(system, d.speed_rad_s, 300.0)
        ref = min(modes, key=lambda m: abs(m.eigenvalue - 1j * c.speed_rad_s))
        assert ref.frequency_rad_s == pytest.approx(d.speed_rad_s, rel=1e-6)
        assert ref.damping_ratio == pytest.approx(d.damping_ratio, rel=1e-6, abs=1e-9)
        # a light damper moves a critical little: each stays by its own undamped speed
        assert abs(d.speed_rad_s - c.speed_rad_s) <= 0.01 * c.speed_rad_s
    b1 = damped[labels.index(("backward", 1))]
    assert b1.undamped_speed_rad_s == pytest.approx(115.6376, rel=1e-6)
    assert b1.speed_rad_s == pytest.approx(115.63400, rel=1e-6)
    assert b1.damping_ratio == pytest.approx(1.5947e-3, rel=1e-4)


def _real_families(system, spin, top):
    modes = complex_modes(system, spin, top)
    fwd = sorted(m.frequency_rad_s for m in modes if m.whirl != "backward")
    bwd = sorted(m.frequency_rad_s for m in modes if m.whirl != "forward")
    return modes, fwd, bwd


def _finite(row):
    return np.asarray([v for v in row if np.isfinite(v)])


def test_the_campbell_diagram_has_each_mode_once_in_the_real_models_family(layout):
    """At rest and at redline the forward and backward families are the real model's damped whirl
    frequencies, forward/backward by its orbit rule (planar at rest: in both families), to 1e-6. Before
    the fix every mode stood in both families (the doubled pencil's lambda and its conjugate)."""
    _, rotor, _, system = layout
    ceiling = 2 * REDLINE
    d = campbell_diagram(rotor, "aniso", REDLINE, ceiling, points=2)
    assert d.speeds_rad_s[0] == 0.0 and d.speeds_rad_s[1] == pytest.approx(REDLINE, rel=1e-12)
    for i, spin in enumerate(d.speeds_rad_s):
        modes, fwd, bwd = _real_families(system, spin, 1.05 * ceiling)
        assert _finite(d.forward[i]) == pytest.approx(fwd, rel=1e-6)
        assert _finite(d.backward[i]) == pytest.approx(bwd, rel=1e-6)
        zf = sorted((m.frequency_rad_s, m.damping_ratio) for m in modes if m.whirl != "backward")
        assert _finite(d.forward_damping[i]) == pytest.approx([z for _, z in zf], rel=1e-5, abs=1e-9)
    # at rest every mode is planar (both families, 8 below 1.05 x the ceiling); at redline each mode once
    assert _finite(d.forward[0]).size == _finite(d.backward[0]).size == 8
    assert _finite(d.forward[1]).size == _finite(d.backward[1]).size == 4
    assert _finite(d.forward[1])[:2] == pytest.approx([36.7008, 67.7474], rel=1e-5)
    assert _finite(d.backward[1])[:2] == pytest.approx([25.9964, 50.1071], rel=1e-5)


def test_the_isotropic_coupled_diagram_is_the_real_models(repo_root):
    """The isotropic on-pylon layout (complex form, untouched path): at redline its families are the
    real model's forward and backward whirl frequencies (1e-3: the diagram's reduced modal basis)."""
    arch = load_architecture(repo_root / "architectures/coupled/nsa_2hpt_on_pylon.toml")
    rotor = arch.on_structure().rotor
    ceiling = 2 * REDLINE
    d = campbell_diagram(rotor, "iso", REDLINE, ceiling, points=2)
    _, fwd, bwd = _real_families(real_system(arch, arch.rotor), REDLINE, 1.05 * ceiling)
    assert _finite(d.forward[1]) == pytest.approx(fwd, rel=1e-3)
    assert _finite(d.backward[1]) == pytest.approx(bwd, rel=1e-3)
    assert _finite(d.forward[0]) == pytest.approx(_finite(d.backward[0]), rel=1e-9)
