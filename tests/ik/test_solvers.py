"""The IK solvers: reach, limits, orientation goals, unreachable targets, batch and starts."""
from __future__ import annotations

import numpy as np
import pytest

from drumtutor.core.ik.skeleton import RootTransform
from drumtutor.core.ik.solver import Goal, solve, solve_batch
from drumtutor.core.ik.synthetic import FOREARM, UPPER_ARM

from .conftest import random_reachable

METHODS = ["hybrid", "dls", "ccd"]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("limited", [False, True])
def test_reaches_random_targets_within_1mm(method, limited, arm_limited, arm_free):
    skel = arm_limited if limited else arm_free
    ch = skel.chain("shoulder", "tip")
    targets = random_reachable(skel, ch, 200, seed=11 if limited else 12)
    poses, info = solve_batch(skel, ch, targets, method=method, return_info=True)
    tips = np.array([skel.effector_position(ch, p) for p in poses])
    err = np.linalg.norm(tips - targets, axis=1)
    assert np.all(np.isfinite(poses))
    assert np.allclose(err, info[:, 0], atol=1e-9)  # the reported error is the real one
    # Without limits every target converges.  With limits a few targets lie in small
    # islands of the limit box (e.g. arm overhead with the Euler angles near +-180 deg)
    # that no start pose leads to; plain DLS also stops in the pockets the limits make
    # (measured: ~1 % and ~5 %, docs/decisions/0004-ik-solver.md).
    allowed = 0.0 if not limited else (0.08 if method == "dls" else 0.02)
    missed = float(np.mean(err >= 1e-3))
    assert missed <= allowed, f"{(err >= 1e-3).sum()} targets missed"
    for p in poses:
        assert skel.within_limits(p)


@pytest.mark.parametrize("method", ["hybrid", "ccd"])
def test_never_leaves_limits_even_for_far_targets(method, arm_limited):
    rng = np.random.default_rng(2)
    ch = arm_limited.chain("shoulder", "tip")
    targets = rng.normal(size=(100, 3)) * 2.0  # many beyond reach, some behind the back
    poses = solve_batch(arm_limited, ch, targets, method=method)
    assert np.all(np.isfinite(poses))
    for p in poses:
        assert arm_limited.within_limits(p)


@pytest.mark.parametrize("method", METHODS)
def test_unreachable_target_ends_at_the_closest_point(method, arm_free):
    ch = arm_free.chain("shoulder", "tip")
    reach = UPPER_ARM + FOREARM
    for target in ([0.0, 0.0, 2.0], [1.0, 1.0, -1.0], [0.0, -5.0, 0.0], [1e6, 0.0, 0.0]):
        t = np.array(target, float)
        sol = solve(arm_free, Goal(ch, target=t), method=method)
        tip = arm_free.effector_position(ch, sol.angles)
        assert np.all(np.isfinite(sol.angles))
        closest = t / np.linalg.norm(t) * reach  # arm stretched straight toward the target
        assert np.linalg.norm(tip - closest) < 2e-3
        assert abs(sol.position_error[0] - (np.linalg.norm(t) - reach)) < 2e-3


@pytest.mark.parametrize("method", ["hybrid", "ccd"])
def test_unreachable_target_with_limits_stretches_toward_it(method, arm_limited):
    """Straight ahead is inside the shoulder's range and the elbow's straight limit."""
    ch = arm_limited.chain("shoulder", "tip")
    t = np.array([0.0, -0.1, 1.5])
    sol = solve(arm_limited, Goal(ch, target=t), method=method)
    tip = arm_limited.effector_position(ch, sol.angles)
    closest = t / np.linalg.norm(t) * (UPPER_ARM + FOREARM)
    assert np.linalg.norm(tip - closest) < 2e-3
    assert arm_limited.within_limits(sol.angles)


@pytest.mark.parametrize("method", METHODS)
def test_orientation_goal_is_honoured(thesis_humanoid, method):
    """Stick tip on a point AND the stick along a given direction (both reachable)."""
    skel = thesis_humanoid
    ch = skel.chain("r_shoulder", "r_stick_tip")
    stick_axis = np.array([0.0, 0.0, 1.0])  # the stick points along +Z in the zero pose
    rng = np.random.default_rng(4)
    hits = 0
    for _ in range(30):
        pose = skel.rest.copy()
        pose[ch.joints] = rng.uniform(skel.llimit[ch.joints], skel.ulimit[ch.joints])
        _, rot = skel.forward(pose)
        target = skel.effector_position(ch, pose)
        direction = rot[ch.eff_joint] @ stick_axis
        sol = solve(skel, Goal(ch, target=target, direction=direction, axis=stick_axis,
                               weight=0.2), method=method)
        _, rot2 = skel.forward(sol.angles)
        got = rot2[ch.eff_joint] @ stick_axis
        ang = np.degrees(np.arccos(np.clip(got @ direction, -1, 1)))
        tip_err = np.linalg.norm(skel.effector_position(ch, sol.angles) - target)
        hits += tip_err < 1e-3 and ang < 0.5
        assert skel.within_limits(sol.angles)
    # A few random two-goal poses sit in pockets no start pose leads to.  Plain DLS gets
    # no retry for a missed direction and CCD turns one axis at a time: both miss more.
    assert hits >= {"hybrid": 27, "dls": 25, "ccd": 24}[method]


def test_orientation_only_goal_turns_the_head(thesis_humanoid):
    skel = thesis_humanoid
    ch = skel.chain("vc1", "vc1")
    look = np.array([0.3, -0.5, 1.0])
    look /= np.linalg.norm(look)
    sol = solve(skel, Goal(ch, direction=look, axis=np.array([0.0, 0.0, 1.0])))
    _, rot = skel.forward(sol.angles)
    got = rot[skel.index("vc1")] @ np.array([0.0, 0.0, 1.0])
    # The neck's own range stops short of this direction; it turns as far as it can.
    assert got @ look > np.array([0.0, 0.0, 1.0]) @ look + 0.05
    assert skel.within_limits(sol.angles)
    assert sol.angle_error[0] < np.arccos(look[2])


def test_batch_equals_single_solves(arm_limited):
    ch = arm_limited.chain("shoulder", "tip")
    targets = random_reachable(arm_limited, ch, 20, seed=7)
    for method in METHODS:
        batch = solve_batch(arm_limited, ch, targets, method=method)
        for f, t in enumerate(targets):
            single = solve(arm_limited, Goal(ch, target=t), method=method).angles
            assert np.array_equal(batch[f], single)


def test_from_rest_and_warm_start(arm_limited):
    skel = arm_limited
    ch = skel.chain("shoulder", "tip")
    # A smooth path: warm starting follows it; from rest restarts every frame.
    s = np.linspace(0, 1, 40)[:, None]
    targets = np.hstack([0.2 + 0.1 * s, -0.25 + 0.0 * s, 0.3 - 0.2 * s])
    rest_poses, rest_info = solve_batch(skel, ch, targets, return_info=True)
    warm_poses, warm_info = solve_batch(skel, ch, targets, warm=True, return_info=True)
    assert rest_info[:, 0].max() < 1e-3 and warm_info[:, 0].max() < 1e-3
    # From rest: every frame equals a single solve from rest.
    single = solve(skel, Goal(ch, target=targets[25])).angles
    assert np.array_equal(rest_poses[25], single)
    # Warm: frame f equals a single solve started from frame f-1 (not from rest).
    warm_single = solve(skel, Goal(ch, target=targets[25]), pose=warm_poses[24],
                        from_rest=False).angles
    assert np.array_equal(warm_poses[25], warm_single)
    # Warm-started solves move little between frames and need fewer iterations.
    steps = np.abs(np.diff(warm_poses, axis=0)).max()
    assert steps < 0.2
    assert warm_info[1:, 2].sum() < rest_info[1:, 2].sum()


def test_root_transform_moves_the_targets(arm_limited):
    ch = arm_limited.chain("shoulder", "tip")
    t = np.array([0.2, -0.3, 0.25])
    root = RootTransform(np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),
                         np.array([1.0, 0.5, 0.0]))
    world = root.rotation @ t + root.position
    sol = solve(arm_limited, Goal(ch, target=world), root=root)
    assert sol.reached(1e-3)
    assert np.linalg.norm(arm_limited.effector_position(ch, sol.angles, root) - world) < 1e-3


def test_several_limbs_in_one_frame(thesis_humanoid):
    skel = thesis_humanoid
    goals = []
    expected = {}
    for side in ("l", "r"):
        ch = skel.chain(f"{side}_shoulder", f"{side}_stick_tip")
        t = random_reachable(skel, ch, 1, seed=1 if side == "l" else 2)[0]
        goals.append(Goal(ch, target=t))
        expected[f"{side}_stick_tip"] = t
    sol = solve(skel, goals)
    sites = skel.site_positions(sol.angles)
    for name, t in expected.items():
        assert np.linalg.norm(sites[name] - t) < 1e-3
    assert skel.within_limits(sol.angles)


def test_bad_goals_raise(arm_limited):
    ch = arm_limited.chain("shoulder", "tip")
    with pytest.raises(ValueError):
        solve(arm_limited, Goal(ch))
    with pytest.raises(ValueError):
        solve(arm_limited, Goal(ch, target=[np.nan, 0, 0]))
    with pytest.raises(ValueError):
        solve(arm_limited, Goal(ch, target=[0, 0, 0]), method="newton")
    with pytest.raises(ValueError):
        solve(arm_limited, Goal(ch, direction=[0, 0, 0], axis=[0, 0, 1]))


def test_without_ik_refuses_to_solve_on_that_thread_only(arm_limited):
    import threading

    from drumtutor.core.ik.solver import FrameSolver, IKNotHere, without_ik

    ch = arm_limited.chain("shoulder", "tip")
    target = random_reachable(arm_limited, ch, 1, seed=4)[0]
    want = solve(arm_limited, Goal(ch, target=target)).angles
    got: list = []
    with without_ik():
        with pytest.raises(IKNotHere):
            solve(arm_limited, Goal(ch, target=target))
        with pytest.raises(IKNotHere):
            FrameSolver(arm_limited, [ch]).solve(target[None])
        t = threading.Thread(target=lambda: got.append(
            solve(arm_limited, Goal(ch, target=target)).angles))
        t.start()
        t.join()
    assert len(got) == 1 and np.array_equal(got[0], want)  # another thread solves meanwhile
    assert np.array_equal(solve(arm_limited, Goal(ch, target=target)).angles, want)
