"""The real humanoid files in ../shared/testdata/hanim (skipped when absent)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.hanim import load_humanoid
from drumtutor.core.hanim.check import describe

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "testdata" / "hanim"
pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason="shared testdata absent")


def parent(h, name: str) -> str | None:
    p = h.joint(name).parent
    return p.name if p is not None else None


def test_nancy() -> None:
    h = load_humanoid(DATA / "nancy_h-anim.wrl")
    assert h.name == "nancy" and h.version == "1.1"
    assert len(h.joints) == 17
    assert len(h.segments) == 16
    assert h.root.name == "HumanoidRoot" and len(h.roots) == 1
    assert parent(h, "l_knee") == "l_hip"
    assert parent(h, "l_hip") == "sacroiliac"
    assert parent(h, "r_ankle") == "r_knee"
    assert parent(h, "l_elbow") == "l_shoulder"
    assert parent(h, "skullbase") == "vc4"
    assert parent(h, "sacroiliac") == "HumanoidRoot"
    # the joints list of the file names the same 17 joints
    assert h.joint("hanim_l_knee") is h.joint("l_knee")
    # standing on the ground, about 1.7 m tall
    lo, hi = h.bounds()
    assert abs(lo[1]) < 0.02 and 1.6 < hi[1] < 1.8
    assert h.triangle_count > 1000
    assert h.segment("l_thigh").joint is h.joint("l_hip")
    assert any("3Name3D" in line for line in h.info)
    # knees below hips, ankles below knees
    for side in "lr":
        y = [h.joint(f"{side}_{n}").center[1] for n in ("hip", "knee", "ankle")]
        assert y[0] > y[1] > y[2]


def test_dork() -> None:
    h = load_humanoid(DATA / "dork-proto.wrl")
    assert len(h.joints) == 41
    assert h.root.name == "HumanoidRoot"  # written "hanim_HumanoidRoot" in the file
    assert h.root.source_name == "hanim_HumanoidRoot"
    assert parent(h, "l_knee") == "l_hip"
    assert parent(h, "l_index2") == "l_index1"
    assert parent(h, "l_index1") == "l_wrist"
    assert parent(h, "vc7") == "vl5"
    assert len(h.sites) == 1 and h.sites[0].name == "skull_tip"
    np.testing.assert_allclose(h.site_position("skull_tip")[1], 1.86, atol=1e-6)
    assert h.triangle_count > 1000  # cylinders, spheres, boxes and face sets


def test_describe_testdata() -> None:
    assert describe(DATA / "nancy_h-anim.wrl") == (
        "nancy: H-Anim 1.1, 17 joints, 16 segments, 0 sites, 1796 triangles")
    assert describe(DATA / "dork-proto.wrl").startswith("hanim: H-Anim 1.1, 41 joints, ")


def test_no_faces_flipped_in_real_files() -> None:
    for f in ("nancy_h-anim.wrl", "dork-proto.wrl"):
        h = load_humanoid(DATA / f)
        assert not [w for w in h.warnings if "flipped" in w]
