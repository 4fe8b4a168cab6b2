"""Inverse kinematics: the parallel IK skeleton (flat arrays) and numba solvers (SPEC §9).

Public API::

    from drumtutor.core.ik import Skeleton, Goal, solve, solve_batch, solve_frames
    skel = Skeleton.from_humanoid(humanoid, "thesis")
    arm = skel.chain("r_shoulder", "r_stick_tip")
    sol = solve(skel, Goal(arm, target=(x, y, z)))      # sol.angles (J, 3)
    poses = solve_batch(skel, arm, targets)             # (F, J, 3)
    live = FrameSolver(skel, [arm, ...])                # per-frame calls, little overhead
    pose = live.solve(targets_for_this_frame)           # (J, 3)

Methods: "hybrid" (default: a few CCD sweeps, then damped least squares), "dls", and the
thesis's "ccd"; the choice is recorded in docs/decisions/0004-ik-solver.md.
"""
from __future__ import annotations

from drumtutor.core.ik.skeleton import THESIS_JOINTS, Chain, RootTransform, Skeleton
from drumtutor.core.ik.solver import (
    DEFAULT_METHOD,
    METHODS,
    FrameSolver,
    Goal,
    Solution,
    solve,
    solve_batch,
    solve_frames,
)

__all__ = [
    "DEFAULT_METHOD",
    "METHODS",
    "THESIS_JOINTS",
    "Chain",
    "FrameSolver",
    "Goal",
    "RootTransform",
    "Skeleton",
    "Solution",
    "solve",
    "solve_batch",
    "solve_frames",
]
