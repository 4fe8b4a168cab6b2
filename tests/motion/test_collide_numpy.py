"""The collision model's numpy kernels (drumtutor.core.motion.collide_np, used while numba is not
loaded) give the numba kernels' numbers bit for bit: forward kinematics of every frame,
the capsules' ends, every pair's penetration and the per-group deepest pairs, on demo
songs with tip, rim and cymbal-edge strokes."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.compiled import lazyjit
from drumtutor.core.ik import fk
from drumtutor.core.motion import collide
from drumtutor.core.motion.check import GROUPS, _crossing_pairs, _limb_pairs, collision_model
from drumtutor.core.motion.performance import Performance
from drumtutor.core.song.files import load_song

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def numpy_paths(monkeypatch):
    """Switch the callers that have a numpy path onto it (as in a process without numba)."""
    def use(numpy: bool):
        monkeypatch.setattr(lazyjit, "_LOADED", not numpy)
    yield use
    lazyjit.materialize()


@pytest.mark.parametrize("song_name", ["tom-fill", "funk-16ths", "jazz-ride"])
def test_numpy_kernels_equal_numba(song_name, numpy_paths):
    song, kit = load_song(ROOT / "songs" / f"{song_name}.toml")
    perf = Performance.build(kit, song)
    lazyjit.materialize()
    model = collision_model(perf)
    times = np.arange(0.0, perf.length, 1.0 / 60.0)
    poses = perf.angles_many(times)
    part, trim = model.contacts(perf.strokes, times)
    assert (trim > 0).any() or song_name != "funk-16ths"  # edge strokes are in the test
    limbs = _limb_pairs(model)
    groups = [limbs[g] for g in GROUPS[:4]] + [
        _crossing_pairs(model), model.pairs_where(body_kinds=("thigh",), kit_roles="*")]

    def run():
        ends = model.endpoints(poses)
        pen = model.penetrations(poses, part, trim, ends)
        return (collide.forward_many(perf.rig, poses), ends, pen, model.group_max(pen, groups),
                perf.rig.forward(poses[len(poses) // 2]))

    numpy_paths(False)
    ref = run()
    numpy_paths(True)
    got = run()
    for a, b in zip(ref, got):
        for x, y in zip(a, b):
            assert x.dtype == y.dtype and x.shape == y.shape
            assert np.array_equal(x, y)
    pen = ref[2]
    assert (pen > -collide.CULL).sum() > 100  # pairs near each other were measured


def test_segment_distance_branches_equal_numba(numpy_paths):
    """Degenerate segments (points), parallel ones and the clamped ends, against the
    numba function one pair at a time."""
    from drumtutor.core.motion import collide_np

    lazyjit.materialize()
    rng = np.random.default_rng(7)
    p, q, r, s = (rng.normal(size=(400, 3)) for _ in range(4))
    q[:50] = p[:50]  # first a point
    s[50:100] = r[50:100]  # second a point
    q[100:120], s[100:120] = p[100:120], r[100:120]  # both points
    s[120:160] = r[120:160] + (q[120:160] - p[120:160]) * 0.5  # parallel
    got = collide_np.segment_distance(p, q, r, s)
    want = np.array([collide.segment_distance(*p[k], *q[k], *r[k], *s[k]) for k in range(400)])
    assert np.array_equal(got, want)


def test_forward_batch_equals_kernel():
    from drumtutor.core.motion.figure import default_figure

    lazyjit.materialize()
    sk = default_figure().skel
    rng = np.random.default_rng(3)
    poses = rng.uniform(-1.5, 1.5, size=(50, len(sk), 3))
    rot = fk.euler_to_matrix(np.array([0.1, -0.4, 0.2]))
    pos, rts = fk.forward_batch(sk.parent, sk.offset, poses, rot, np.array([0.1, 0.5, -0.2]))
    for f in range(len(poses)):
        p1 = np.empty((len(sk), 3))
        r1 = np.empty((len(sk), 3, 3))
        fk.fk_all(sk.parent, sk.offset, poses[f], rot, np.array([0.1, 0.5, -0.2]), p1, r1)
        assert np.array_equal(pos[f], p1) and np.array_equal(rts[f], r1)
