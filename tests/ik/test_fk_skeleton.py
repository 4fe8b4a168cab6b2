"""Forward kinematics and the IK skeleton: zero pose, rotation order, reduction, chains."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumtutor.core.ik.fk import euler_to_matrix
from drumtutor.core.ik.skeleton import RootTransform, Skeleton

from .conftest import TESTDATA


def _rot(axis: int, a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    if axis == 0:
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == 1:
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _reference_fk(skel: Skeleton, angles: np.ndarray, root: RootTransform):
    """Plain numpy FK, written independently of the numba kernels."""
    pos = np.zeros((len(skel), 3))
    rot = np.zeros((len(skel), 3, 3))
    centers = skel.zero_centers()
    for j, p in enumerate(skel.parent):
        local = _rot(1, angles[j, 1]) @ _rot(0, angles[j, 0]) @ _rot(2, angles[j, 2])
        if p < 0:
            rot[j] = root.rotation @ local
            pos[j] = root.rotation @ centers[j] + root.position
        else:
            rot[j] = rot[p] @ local
            pos[j] = pos[p] + rot[p] @ (centers[j] - centers[p])
    return pos, rot


def test_euler_order_is_z_then_x_then_y():
    a = np.array([0.3, -0.7, 1.1])
    expected = _rot(1, a[1]) @ _rot(0, a[0]) @ _rot(2, a[2])
    assert np.allclose(euler_to_matrix(a), expected, atol=1e-15)


def test_zero_pose_reproduces_joint_centres(full_humanoid):
    pos, rot = full_humanoid.forward()
    assert np.abs(pos - full_humanoid.zero_centers()).max() < 1e-12
    assert np.allclose(rot, np.eye(3))


def test_fk_matches_reference_on_random_poses(full_humanoid):
    rng = np.random.default_rng(3)
    root = RootTransform(euler_to_matrix(np.array([0.2, 1.0, -0.4])), np.array([0.5, 0.1, -2.0]))
    for _ in range(3):
        angles = rng.uniform(-1.5, 1.5, size=(len(full_humanoid), 3))
        pos, rot = full_humanoid.forward(angles, root)
        rpos, rrot = _reference_fk(full_humanoid, angles, root)
        assert np.abs(pos - rpos).max() < 1e-12
        assert np.abs(rot - rrot).max() < 1e-12


@pytest.mark.parametrize("name,joints", [("nancy_h-anim.wrl", 17), ("dork-proto.wrl", 41)])
def test_real_humanoid_zero_pose(name, joints):
    path = TESTDATA / name
    if not path.exists():
        pytest.skip("../shared/testdata is absent")
    from drumtutor.core.hanim import load_humanoid

    h = load_humanoid(path)
    skel = Skeleton.from_humanoid(h)
    assert len(skel) == joints
    pos, _ = skel.forward()
    centers = np.array([h.joint(n).center for n in skel.names])
    assert np.abs(pos - centers).max() < 1e-12
    # The H-Anim default stiffness 0 0 0 means free.
    assert np.all(skel.stiffness == 1.0)
    reduced = Skeleton.from_humanoid(h, "thesis")
    assert {"l_shoulder", "r_elbow", "l_wrist", "r_knee", "l_ankle", "HumanoidRoot"} <= set(
        reduced.names)
    rpos, _ = reduced.forward()
    for i, n in enumerate(reduced.names):
        assert np.allclose(rpos[i], h.joint(n).center, atol=1e-12)


def test_reduction_keeps_sites_and_centres(full_humanoid, thesis_humanoid):
    assert len(full_humanoid) >= 70
    assert len(thesis_humanoid) == 16
    full_sites = full_humanoid.site_positions()
    red_sites = thesis_humanoid.site_positions()
    assert set(full_sites) == set(red_sites)
    for name, p in full_sites.items():
        assert np.abs(red_sites[name] - p).max() < 1e-12
    centres = dict(zip(full_humanoid.names, full_humanoid.zero_centers()))
    for name, c in zip(thesis_humanoid.names, thesis_humanoid.zero_centers()):
        assert np.abs(centres[name] - c).max() < 1e-12
    # Parents come first and point to the nearest kept ancestor.
    i = thesis_humanoid.index
    assert thesis_humanoid.parent[i("l_shoulder")] == i("vt1")
    assert thesis_humanoid.site("l_toe_tip")[0] == i("l_ankle")


def test_reduced_pose_moves_sites_like_full_pose(full_humanoid, thesis_humanoid):
    """A pose of the kept joints gives the same site positions on both skeletons."""
    rng = np.random.default_rng(5)
    red = thesis_humanoid.clamp(rng.uniform(-1, 1, size=(len(thesis_humanoid), 3)))
    full = np.zeros((len(full_humanoid), 3))
    for k, name in enumerate(thesis_humanoid.names):
        full[full_humanoid.index(name)] = red[k]
    a = full_humanoid.site_positions(full)
    b = thesis_humanoid.site_positions(red)
    for name in a:
        assert np.abs(a[name] - b[name]).max() < 1e-12


def test_chain_is_the_joint_path(thesis_humanoid):
    ch = thesis_humanoid.chain("r_shoulder", "r_stick_tip")
    assert [thesis_humanoid.names[j] for j in ch.joints] == ["r_shoulder", "r_elbow", "r_wrist"]
    with pytest.raises(ValueError, match="not above"):
        thesis_humanoid.chain("l_shoulder", "r_stick_tip")
    with pytest.raises(KeyError):
        thesis_humanoid.chain("r_shoulder", "nose_tip")


def test_from_joints_validates():
    with pytest.raises(ValueError, match="before"):
        Skeleton.from_joints([{"name": "a", "parent": "b"}, {"name": "b"}])
    with pytest.raises(ValueError, match="llimit"):
        Skeleton.from_joints([{"name": "a", "llimit": [1, 0, 0], "ulimit": [0, 0, 0]}])
    with pytest.raises(ValueError, match="stiffness"):
        Skeleton.from_joints([{"name": "a", "stiffness": [2, 1, 1]}])
    s = Skeleton.from_joints([{"name": "a", "llimit": [0, 0, 0], "ulimit": [1, 1, 1],
                               "rest": [5, -5, 0.5]}])
    assert np.allclose(s.rest, [[1, 0, 0.5]])  # the rest pose is clamped into the limits
