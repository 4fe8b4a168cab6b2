"""IK on the default drummer, whole frames, the live FrameSolver and stiffness."""
from __future__ import annotations

import numpy as np
import pytest

from drumtutor.core.ik import FrameSolver, Goal, Skeleton, solve, solve_batch, solve_frames

from .conftest import random_reachable


@pytest.fixture(scope="module")
def drummer() -> Skeleton:
    from drumtutor.core.hanim.drummer import load_default_drummer

    return Skeleton.from_humanoid(load_default_drummer())


@pytest.mark.parametrize("side", ["l", "r"])
def test_drummer_arms_reach_stick_targets(drummer, side):
    ch = drummer.chain(f"{side}_shoulder", f"{side}_stick_tip")
    targets = random_reachable(drummer, ch, 150, seed=21 if side == "l" else 22)
    poses = solve_batch(drummer, ch, targets)
    tips = np.array([drummer.site_positions(p)[f"{side}_stick_tip"] for p in poses])
    err = np.linalg.norm(tips - targets, axis=1)
    # Poses drawn from the whole limit box include a few isolated islands (see
    # test_solvers); in the drumming workspace every target is reached (next test).
    assert np.mean(err >= 1e-3) <= 0.02, f"{(err >= 1e-3).sum()} missed"
    for p in poses:
        assert drummer.within_limits(p)
    # Joints outside the chain never move.
    others = np.setdiff1d(np.arange(len(drummer)), ch.joints)
    assert np.array_equal(poses[:, others], np.broadcast_to(drummer.rest[others],
                                                             poses[:, others].shape))


# Drum and cymbal hitpoints of the default kit (kit frame, stool 0.55 m at the origin), as
# plain vectors so this test does not depend on the kit file.
HITPOINTS = {
    "snare": [0.06, 0.646, 0.30], "tom1": [0.067, 0.764, 0.616], "tom2": [-0.206, 0.762, 0.611],
    "hihat": [0.33, 0.92, 0.48], "floortom": [-0.38, 0.62, 0.26], "ride": [-0.481, 1.015, 0.473],
    "crash": [0.301, 1.214, 0.538],
}


@pytest.mark.parametrize("method", ["hybrid", "dls", "ccd"])
def test_seated_drummer_reaches_every_drum_with_both_sticks(drummer, method):
    from drumtutor.core.motion.sitting import seat

    sp = seat(drummer, 0.55, np.array([-0.15, 0.08, 0.62]), np.array([0.30, 0.08, 0.55]))
    for side in ("l", "r"):
        ch = drummer.chain(f"{side}_shoulder", f"{side}_stick_tip")
        for name, t in HITPOINTS.items():
            sol = solve(drummer, Goal(ch, target=np.array(t)), pose=sp.angles, root=sp.root,
                        method=method)
            tip = drummer.site_positions(sol.angles, sp.root)[f"{side}_stick_tip"]
            assert np.linalg.norm(tip - t) < 1e-3, (side, name)
            assert drummer.within_limits(sol.angles)
            # The legs keep their seated pose.
            legs = [drummer.index(f"{s}_{j}") for s in "lr" for j in ("hip", "knee", "ankle")]
            assert np.array_equal(sol.angles[legs], sp.angles[legs])


def test_rigid_axes_never_move(drummer):
    """Stiffness 0 (H-Anim stiffness 1) holds an axis: the elbow turns only about X."""
    ch = drummer.chain("r_shoulder", "r_stick_tip")
    targets = random_reachable(drummer, ch, 50, seed=3)
    poses = solve_batch(drummer, ch, targets)
    rigid = drummer.stiffness[ch.joints] == 0.0
    start = drummer.rest[ch.joints]
    for p in poses:
        assert np.array_equal(p[ch.joints][rigid], start[rigid])


def test_frames_and_live_solver_equal_single_solves(drummer):
    chains = [drummer.chain("l_shoulder", "l_stick_tip"),
              drummer.chain("r_shoulder", "r_stick_tip"),
              drummer.chain("vc4", "skullbase")]
    axes = [None, None, np.array([0.0, 0.0, 1.0])]
    nf = 8
    targets = np.zeros((nf, 3, 3))
    targets[:, 0] = random_reachable(drummer, chains[0], nf, seed=1)
    targets[:, 1] = random_reachable(drummer, chains[1], nf, seed=2)
    look = 0.5 * (targets[:, 0] + targets[:, 1]) - np.array([0.0, 1.6, 0.0])
    dirs = np.zeros_like(targets)
    dirs[:, 2] = look / np.linalg.norm(look, axis=1, keepdims=True)
    positions = [True, True, False]
    poses, info = solve_frames(drummer, chains, targets, dirs, axes, [0.1] * 3,
                               positions=positions)
    live = FrameSolver(drummer, chains, axes, [0.1] * 3, positions)
    for f in range(nf):
        goals = [Goal(chains[0], target=targets[f, 0]), Goal(chains[1], target=targets[f, 1]),
                 Goal(chains[2], direction=dirs[f, 2], axis=axes[2])]
        single = solve(drummer, goals)
        assert np.array_equal(poses[f], single.angles)
        assert np.array_equal(live.solve(targets[f], dirs[f]), single.angles)
        assert np.allclose(live.info[:, 0], single.position_error)
    assert info[:, :2, 0].max() < 1e-3
    # The head turns toward the sticks (as far as the neck's range allows).
    _, rot = drummer.forward(poses[0])
    fwd = rot[drummer.index("skullbase")] @ np.array([0.0, 0.0, 1.0])
    assert fwd @ dirs[0, 2] > np.array([0.0, 0.0, 1.0]) @ dirs[0, 2]


def test_ccd_walks_either_way(arm_limited):
    ch = arm_limited.chain("shoulder", "tip")
    t = random_reachable(arm_limited, ch, 1, seed=9)[0]
    a = solve(arm_limited, Goal(ch, target=t), method="ccd")
    b = solve(arm_limited, Goal(ch, target=t), method="ccd", base_first=True)
    assert a.reached(1e-3) and b.reached(1e-3)


def test_live_solver_checks_its_input(drummer):
    head = drummer.chain("vc4", "skullbase")
    live = FrameSolver(drummer, [head], [np.array([0.0, 0.0, 1.0])], positions=[False])
    with pytest.raises(ValueError):
        live.solve(np.zeros((1, 3)))  # directions missing
    with pytest.raises(ValueError):
        live.solve(np.zeros((1, 3)), np.zeros((1, 3)))  # zero direction
    bad = drummer.rest.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError):
        live.solve(np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]), pose=bad, from_rest=False)
    out = live.solve(np.zeros((1, 3)), np.array([[0.3, 0.0, 1.0]]))
    assert np.all(np.isfinite(out)) and drummer.within_limits(out)
    arm = FrameSolver(drummer, [drummer.chain("r_shoulder", "r_stick_tip")])
    with pytest.raises(ValueError):
        arm.solve(np.array([[np.inf, 0.0, 0.0]]))
    assert np.all(np.isfinite(arm.solve(np.array([[0.0, 1.0, 0.4]]))))


@pytest.mark.parametrize("method", ["hybrid", "dls", "ccd"])
def test_random_goals_never_give_nan_or_leave_limits(drummer, method):
    """Targets anywhere (inside the body, far away, on a joint centre), random stick
    directions and random start poses: always finite, always inside the limits."""
    rng = np.random.default_rng(17)
    arm = drummer.chain("r_sternoclavicular", "r_stick_tip")
    leg = drummer.chain("l_hip", "l_toe_tip")
    axis = np.array([0.0, 0.0, 1.0])
    centres = drummer.zero_centers()
    for k in range(40):
        scale = [0.05, 0.5, 3.0, 100.0][k % 4]
        targets = rng.normal(size=(2, 3)) * scale + centres[drummer.index("r_shoulder")]
        if k % 10 == 9:
            targets[0] = centres[drummer.index("r_elbow")]  # exactly on a joint centre
        dirs = rng.normal(size=(2, 3))
        start = drummer.clamp(rng.uniform(-3, 3, size=(len(drummer), 3)))
        poses, info = solve_frames(drummer, [arm, leg], targets[None], dirs[None],
                                   [axis, axis], [0.2, 0.2], initial=start, warm=True,
                                   method=method, max_iter=30, restarts=2)
        assert np.all(np.isfinite(poses)) and np.all(np.isfinite(info))
        assert drummer.within_limits(poses[0])
