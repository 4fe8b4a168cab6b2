"""Shared fixtures for the IK tests: the benchmark arm, the synthetic humanoid, and the
real humanoids of ../shared/testdata when present."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.ik.skeleton import Chain, Skeleton
from drumtutor.core.ik.synthetic import bench_arm, humanoid

TESTDATA = Path(__file__).resolve().parents[2].parent / "shared" / "testdata" / "hanim"


def random_reachable(skel: Skeleton, chain: Chain, n: int, seed: int) -> np.ndarray:
    """Targets reached by random poses inside the limits (so every one is reachable)."""
    rng = np.random.default_rng(seed)
    lo = np.where(np.isfinite(skel.llimit), skel.llimit, -np.pi)
    hi = np.where(np.isfinite(skel.ulimit), skel.ulimit, np.pi)
    out = np.empty((n, 3))
    for i in range(n):
        pose = skel.rest.copy()
        pose[chain.joints] = rng.uniform(lo[chain.joints], hi[chain.joints])
        out[i] = skel.effector_position(chain, pose)
    return out


@pytest.fixture(scope="session")
def arm_limited() -> Skeleton:
    return bench_arm(limited=True)


@pytest.fixture(scope="session")
def arm_free() -> Skeleton:
    return bench_arm(limited=False)


@pytest.fixture(scope="session")
def full_humanoid() -> Skeleton:
    return humanoid(full=True)


@pytest.fixture(scope="session")
def thesis_humanoid() -> Skeleton:
    return humanoid(full=False)
