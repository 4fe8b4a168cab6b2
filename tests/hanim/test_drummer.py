"""The project's default drummer."""
from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.hanim import drummer as D
from drumtutor.core.hanim.check import describe
from drumtutor.core.hanim.drummer import DRUMMER_DIR, DRUMMER_PATH, load_default_drummer
from drumtutor.core.hanim.drummer.generate import drummer_files

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def h():
    return load_default_drummer()


def test_required_joints_and_sites(h) -> None:
    for name in D.JOINTS:
        assert h.has_joint(name), name
    for name in D.SITES:
        h.site(name)
    assert h.version == "1.1" and h.name == "drummer"
    assert len(h.joints) == len(D.JOINTS)
    assert h.warnings == []


def test_hierarchy(h) -> None:
    def parent(n: str) -> str:
        return h.joint(n).parent.name

    assert parent("l_knee") == "l_hip" and parent("l_hip") == "sacroiliac"
    assert parent("r_ankle") == "r_knee"
    assert parent("l_wrist") == "l_elbow" and parent("l_elbow") == "l_shoulder"
    assert parent("l_shoulder") == "l_sternoclavicular"
    assert parent("r_sternoclavicular") == "vt1"
    assert parent("skullbase") == "vc4" and parent("vc4") == "vt1"
    assert parent("vt1") == "vt6" and parent("vt6") == "vl5"
    assert parent("vl5") == "HumanoidRoot" and parent("sacroiliac") == "HumanoidRoot"
    assert h.site("l_stick_tip").joint.name == "l_wrist"
    assert h.site("r_toe_tip").joint.name == "r_ankle"


def test_proportions(h) -> None:
    lo, hi = h.bounds()
    assert hi[1] == pytest.approx(1.75, abs=0.005)
    assert lo[1] == pytest.approx(0.0, abs=0.01)
    # origin between the feet, facing +Z: toes in front of heels, left side on +X
    assert h.site_position("l_toe_tip")[2] > h.site_position("l_heel")[2]
    assert h.joint("l_hip").center[0] > 0 > h.joint("r_hip").center[0]
    assert h.site_position("skull_tip")[1] == pytest.approx(1.75, abs=0.005)
    c = {j.name: j.center for j in h.joints}
    upper = np.linalg.norm(c["l_elbow"] - c["l_shoulder"])
    fore = np.linalg.norm(c["l_wrist"] - c["l_elbow"])
    thigh = np.linalg.norm(c["l_knee"] - c["l_hip"])
    shank = np.linalg.norm(c["l_ankle"] - c["l_knee"])
    assert upper == pytest.approx(0.186 * 1.75, rel=0.03)
    assert fore == pytest.approx(0.146 * 1.75, rel=0.03)
    assert thigh == pytest.approx(0.245 * 1.75, rel=0.03)
    assert shank == pytest.approx(0.246 * 1.75, rel=0.03)
    # symmetric
    for j in h.joints:
        if j.name.startswith("l_"):
            m = h.joint("r_" + j.name[2:]).center
            np.testing.assert_allclose(m, j.center * [-1, 1, 1], atol=1e-9)
    total = sum(s.mass for s in h.segments)
    assert total == pytest.approx(75.0, abs=0.1)


def test_sticks(h) -> None:
    for side, inward in (("l", -1), ("r", 1)):
        tip = h.site_position(f"{side}_stick_tip")
        butt = h.site_position(f"{side}_stick_butt")
        assert np.linalg.norm(tip - butt) == pytest.approx(0.41, abs=1e-3)
        d = (tip - butt) / np.linalg.norm(tip - butt)
        # Matched grip: forward, 20 degrees down (arm hanging), slightly inward.
        assert d[2] > 0.7 and d[1] == pytest.approx(-np.sin(np.radians(20)), abs=1e-3)
        assert d[0] * inward > 0.1
        stick = [m for m in h.segment(f"{side}_hand").meshes if m.name.endswith("stick_shape")]
        assert len(stick) == 1
        p = stick[0].positions.astype(float)
        along = (p - butt) @ d
        assert along.min() == pytest.approx(0.0, abs=1e-3)
        assert along.max() == pytest.approx(0.41, abs=1e-3)
        assert stick[0].diffuse == D.generate.WOOD
        # the fist is around the stick's grip point
        wrist = h.joint(f"{side}_wrist").center
        grip = butt + 0.13 * d
        assert 0.05 < np.linalg.norm(grip - wrist) < 0.12


def test_limits_present_and_sane(h) -> None:
    for j in h.joints:
        if j.name == "HumanoidRoot":
            assert j.llimit == [] and j.ulimit == []
            continue
        assert len(j.llimit) == 3 and len(j.ulimit) == 3, j.name
        assert all(lo <= hi for lo, hi in zip(j.llimit, j.ulimit, strict=True)), j.name
        assert all(0.0 <= s <= 1.0 for s in j.stiffness), j.name
    elbow = h.joint("l_elbow")
    assert elbow.llimit[0] == pytest.approx(-math.radians(145), abs=1e-3)
    assert elbow.ulimit[1] == elbow.llimit[1] == 0.0  # hinge: X only
    knee = h.joint("r_knee")
    assert knee.ulimit[0] == pytest.approx(math.radians(135), abs=1e-3)
    ls, rs = h.joint("l_shoulder"), h.joint("r_shoulder")
    assert ls.ulimit[2] == pytest.approx(-rs.llimit[2]) and ls.llimit[1] == -rs.ulimit[1]
    # thesis: the shoulder turns most freely about X and least about Y
    assert ls.freedom[0] > ls.freedom[2] > ls.freedom[1]
    assert any("AAOS" in line for line in h.info)
    assert any("Drillis" in line for line in h.info)


def test_triangle_budget_and_outward_faces(h) -> None:
    assert 1500 < h.triangle_count < 6000
    assert all(seg.meshes for seg in h.segments)
    for seg, m in h.meshes():
        assert np.all(np.isfinite(m.normals))
        np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-4)


def test_segment_bodies_are_inline_files() -> None:
    text = DRUMMER_PATH.read_text()
    assert text.startswith("#VRML V2.0 utf8")
    for name in ("PROTO Humanoid", "PROTO Joint", "PROTO Segment", "PROTO Site"):
        assert name in text
    assert text.count("Inline {") == 20
    assert "IndexedFaceSet" not in text
    assert (DRUMMER_DIR / "segments" / "l_hand.wrl").is_file()


def test_generator_matches_committed_files() -> None:
    for rel, data in drummer_files().items():
        assert (DRUMMER_DIR / rel).read_text() == data, rel
    on_disk = {p.relative_to(DRUMMER_DIR).as_posix() for p in DRUMMER_DIR.rglob("*.wrl")}
    assert on_disk == set(drummer_files())


def test_script_writes_byte_identical_files(tmp_path) -> None:
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "make_drummer.py"),
                        str(tmp_path)], capture_output=True, text=True, check=True)
    assert "wrote 21 files" in r.stdout
    for p in tmp_path.rglob("*.wrl"):
        rel = p.relative_to(tmp_path)
        assert p.read_bytes() == (DRUMMER_DIR / rel).read_bytes(), rel
    assert len(list(tmp_path.rglob("*.wrl"))) == 21


def test_describe_drummer() -> None:
    assert describe(DRUMMER_PATH).startswith(
        "drummer: H-Anim 1.1, 21 joints, 20 segments, 9 sites, ")
