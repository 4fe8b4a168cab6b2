"""The posture and between-frames rules (drumtutor.core.motion.posture, check-motion's
posture pass): each rule on a hand-built frame sequence whose breach is known, and the
stroke verdicts check-motion draws from the figures."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumtutor.core.motion import posture as P
from drumtutor.core.motion.check import StrokeCheck, stroke_rules

FPS = P.POSTURE_FPS


def _upright(n: int):
    """A trunk facing +Z: shoulders 36 cm apart at 1.2 m, spine from 0.7 m to 1.15 m."""
    ls = np.tile([0.18, 1.2, 0.0], (n, 1))
    rs = np.tile([-0.18, 1.2, 0.0], (n, 1))
    low = np.tile([0.0, 0.7, 0.0], (n, 1))
    high = np.tile([0.0, 1.15, 0.0], (n, 1))
    return ls, rs, low, high


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def test_the_trunk_frame_of_an_upright_drummer_faces_forward():
    left, up, fwd = P.trunk_frame(*_upright(3))
    assert np.allclose(left, [1, 0, 0]) and np.allclose(up, [0, 1, 0])
    assert np.allclose(fwd, [0, 0, 1])  # the drummer faces +Z


def test_an_elbow_pulled_back_past_the_bound_is_behind_and_a_hanging_one_is_not():
    ls, rs, low, high = _upright(3)
    left, up, fwd = P.trunk_frame(ls, rs, low, high)
    # hanging slightly forward, 6 cm behind (a breach), level with the shoulder out front
    elbow = ls + np.array([[0.03, -0.28, 0.05], [0.03, -0.27, -0.06], [0.0, 0.0, 0.29]])
    forward, out, raised = P.elbow_offsets(ls, elbow, left, up, fwd, "LH")
    assert forward == pytest.approx([0.05, -0.06, 0.29])
    assert out[:2] == pytest.approx([0.03, 0.03])  # out to the drummer's left
    behind = -forward > P.BOUNDS["elbow_behind_m"]
    assert behind.tolist() == [False, True, False]
    assert raised[2] == pytest.approx(90.0)
    assert raised[0] < 20.0
    # the right arm's "out" is toward -X
    _, out_r, _ = P.elbow_offsets(rs, rs + [[-0.04, -0.28, 0.0]] * 3, left, up, fwd, "RH")
    assert out_r == pytest.approx([0.04] * 3)


def test_a_wrist_over_the_shoulder_breaches_unless_it_plays_a_cymbal_set_higher():
    times = np.arange(4) / FPS
    shoulder_y = np.full(4, 1.2)
    wrist_y = np.array([1.0, 1.25, 1.25, 1.0])  # 5 cm over the shoulder in the middle
    low = P.hand_over_shoulder(wrist_y, shoulder_y, times, np.array([0.0, times[3]]),
                               np.array([0.7, 0.75]))  # snare, tom: below the shoulder
    assert low[1] == pytest.approx(0.05) and low[0] < 0
    # the next stroke is on a crash 4 cm over the shoulder: the wrist may rise above it
    high = P.hand_over_shoulder(wrist_y, shoulder_y, times, np.array([0.0, times[3]]),
                                np.array([0.7, 1.24]))
    assert high[1] == pytest.approx(1.25 - (1.24 + P.HIGH_TARGET_LIFT))
    assert (high <= 0).all()


def test_relative_angular_speed_is_the_child_against_its_parent():
    """The parent turns at 100°/s, the child with it plus 900°/s about its own Z: 900."""
    times = np.arange(6) / FPS
    parent = np.array([_rz(math.radians(100.0) * t) for t in times])
    child = np.array([parent[i] @ _rz(math.radians(900.0) * t) for i, t in enumerate(times)])
    w = P.relative_angular_speed(child, parent, times)
    assert w == pytest.approx([900.0] * 5, rel=1e-6)
    assert P.relative_angular_speed(parent, parent, times) == pytest.approx([0.0] * 5, abs=1e-6)


def test_a_12_ms_drop_hides_between_60_fps_frames_but_not_at_the_posture_rate():
    """The issue's snap: the wrist drops 22 cm in 12.5 ms, between two 60 fps frames. At
    60 fps the point seems to move at most 13 m/s; at 240 fps it reads over 17 m/s, past
    the snap bound either way, but only the posture rate sees how fast."""
    def wrist(t):
        # still, a 22 cm drop from 20 ms to 32.5 ms, still again
        return np.stack([np.zeros_like(t), 1.0 - 0.22 * np.clip((t - 0.020) / 0.0125, 0, 1),
                         np.zeros_like(t)], axis=1)
    t60 = np.arange(0, 0.1, 1 / 60)
    t240 = np.arange(0, 0.1, 1 / FPS)
    v60 = P.point_speed(wrist(t60), t60).max()
    v240 = P.point_speed(wrist(t240), t240).max()
    assert v60 == pytest.approx(0.22 * 60, rel=1e-6)  # spread over a whole 1/60 s
    assert v240 >= 0.22 / 0.0125 * 0.95  # 17.6 m/s: the drop's own speed
    assert v240 > P.BOUNDS["snap_mps"]


def test_intervals_holding_an_impact_are_the_bounce():
    times = np.arange(5) / FPS
    impacts = np.array([1.5 / FPS, 4.0 / FPS])
    held = P.held_intervals(times, impacts)
    assert held.tolist() == [False, True, False, False]  # the end of the last is its impact
    assert P.into(times, impacts).tolist() == [0, 1, 1, 1]
    assert P.nearest(times, impacts).tolist() == [0, 0, 0, 1, 1]


def test_per_stroke_max_and_frame_max():
    keys = np.array([0, 0, 2, 2])
    vals = np.array([1.0, 3.0, -2.0, -1.0])
    best, where = P.per_stroke_max(keys, vals, 3)
    assert best[0] == 3.0 and best[2] == -1.0 and best[1] == -np.inf
    assert where.tolist() == [1, -1, 3]
    # stroke 1 has no frame nearest it: it gets its own
    assert P.frame_max(keys, vals, np.array([0, 1, 3])).tolist() == [3.0, 3.0, -1.0]


@pytest.mark.parametrize("h, kind, breached", [
    (0.01, "tip", False), (0.0, "tip", True), (-0.02, "tip", True),
    (-0.03, "shoulder", False), (-0.06, "shoulder", True), (None, "tip", False)])
def test_the_hand_over_its_surface(h, kind, breached):
    assert P.hand_height_breach(h, kind) is breached


def _clean_stroke(**change) -> StrokeCheck:
    c = StrokeCheck(1.0, "snare/head", "tip", "LH", 90, 0.0, 12.0, 0, 0, False,
                    hand_height_m=0.05, elbow_forward_mm=10.0, upper_arm_deg=40.0,
                    hand_over_shoulder_mm=-200.0, shoulder_speed_dps=300.0,
                    elbow_speed_dps=400.0, wrist_speed_dps=800.0, air_tip_speed_mps=6.0,
                    snap_mps=2.0, sub_collision_mm=1.0, arm_limit_violations=0)
    for k, v in change.items():
        setattr(c, k, v)
    return c


@pytest.mark.parametrize("change, rule", [
    ({"sub_collision_mm": 5.1}, "collision"),
    ({"elbow_forward_mm": -41.0}, "elbow_behind"),
    ({"upper_arm_deg": 95.0}, "upper_arm_raised"),
    ({"hand_over_shoulder_mm": 3.0}, "hand_over_shoulder"),
    ({"hand_height_m": -0.001}, "hand_below_surface"),
    ({"shoulder_speed_dps": 1300.0}, "shoulder_speed"),
    ({"elbow_speed_dps": 1900.0}, "elbow_speed"),
    ({"wrist_speed_dps": 2600.0}, "wrist_speed"),
    ({"air_tip_speed_mps": 15.5}, "tip_speed"),
    ({"snap_mps": 6.5}, "snap"),
    ({"arm_limit_violations": 1}, "joint_limits"),
    ({"unreachable": True}, "unreachable"),
])
def test_each_rule_breaches_alone(change, rule):
    assert stroke_rules(_clean_stroke()) == []
    assert stroke_rules(_clean_stroke(**change)) == [rule]


def test_every_rule_has_a_bound_and_a_figure():
    from drumtutor.core.motion.check import RULE_FIGURE

    assert set(RULE_FIGURE) == set(P.RULES)
    assert P.BOUNDS["tip_speed_mps"] == 15.0 and P.BOUNDS["collision_mm"] == 5.0
