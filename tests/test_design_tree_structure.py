"""A sized design written back as a layout file (`Architecture.design_tree`, what `sizer size`'s
design file and the uncertainty study's `--design` use) keeps each support in the form its file gives
it: a mount given per direction (kxx, kyy) stays so even where the two are equal (then it is isotropic
and sized with one variable), and the written tree loads again as a layout.

Reference: the layout file itself -- the keys it has, and the values the design sets.
"""

from __future__ import annotations

import pytest

from sizer import load_architecture
from sizer.architecture import architecture_from_dict

LAYOUT = "architectures/coupled/nsa_2hpt_anisotropic_mounts.toml"


def _equal_front(repo_root, tmp_path):
    """The anisotropic layout with its front mount given per direction but equal (kyy = kxx, cyy = cxx)."""
    text = (repo_root / LAYOUT).read_text(encoding="utf-8")
    front = text.index("[structure.mount.front]")
    rear = text.index("[structure.mount.rear]")
    block = text[front:rear].replace("kyy = 4.51e6", "kyy = 2.255e6").replace("cyy = 4900.0", "cyy = 3464.8")
    path = tmp_path / "equal_front.toml"
    path.write_text(text[:front] + block + text[rear:], encoding="utf-8")
    return load_architecture(path).on_structure()


def test_an_equal_per_direction_mount_is_written_per_direction(repo_root, tmp_path):
    arch = _equal_front(repo_root, tmp_path)
    names = [v.name for v in arch.variables("fe") if v.name.startswith("mount_")]
    assert names == ["mount_front_stiffness_N_per_m", "mount_rear_stiffness_x_N_per_m",
                     "mount_rear_stiffness_y_N_per_m"]
    tree = arch.design_tree({"mount_front_stiffness_N_per_m": 3.0e6, "mount_rear_stiffness_x_N_per_m": 2.0e6,
                             "mount_rear_stiffness_y_N_per_m": 4.0e6})
    front, rear = tree["structure"]["mount"]["front"], tree["structure"]["mount"]["rear"]
    assert "stiffness_N_per_m" not in front and (front["kxx"], front["kyy"]) == (3.0e6, 3.0e6)
    assert (rear["kxx"], rear["kyy"]) == (2.0e6, 4.0e6)
    again = architecture_from_dict(tree, "written.toml", "sha").on_structure()
    mounts = {m.name: m for m in again.rotor.casing.mounts}
    assert float(mounts["front"].stiffness_N_per_m) == pytest.approx(3.0e6, rel=1e-15)
    assert float(mounts["rear"].stiffness_y_N_per_m) == pytest.approx(4.0e6, rel=1e-15)


def test_an_isotropic_mount_is_written_as_one_stiffness(repo_root):
    arch = load_architecture(repo_root / "architectures/coupled/nsa_2hpt_on_pylon.toml").on_structure()
    tree = arch.design_tree({"mount_front_stiffness_N_per_m": 3.0e6})
    front = tree["structure"]["mount"]["front"]
    assert front["stiffness_N_per_m"] == 3.0e6 and "kxx" not in front
    architecture_from_dict(tree, "written.toml", "sha")
