"""Posture and between-frames rules: how a drum teacher looks at the arms, as numbers
(so every kit and groove is held to them). Pure numpy over sampled frames: world joint centres ``pos``
(F, J, 3), world joint rotations ``rot`` (F, J, 3, 3) and the stick tips (F, 3) per hand,
at ``POSTURE_FPS`` -- four times check-motion's 60 fps, the rate ``export-motion --fps
240`` shows snaps at -- so a 12 ms drop spans three samples instead of hiding between two.

The trunk's frame per frame (``trunk_frame``): *left* from the right shoulder to the left,
*up* from the lower spine (vl5) to the top of the thoracic spine (vt1) made square to
*left*, *forward* = left x up (the drummer faces +Z). The frontal plane is the plane of
left and up through the shoulder joints.

Bounds (``BOUNDS``); "project" marks a bound that is the project's choice, not a figure
from a study (docs/decisions/0015-motion-gate.md gives the sources and the reasoning):

=====================  ============  ==========================================================
rule                   bound         why
=====================  ============  ==========================================================
elbow_behind           <= 40 mm      Upper arms hang near the sides and slightly forward: the
                       behind        elbow sits in front of or in the trunk's frontal plane
                                     through the shoulder. A few cm behind is a relaxed arm
                                     swinging back; more is the elbow pulled back (project).
upper_arm_raised       <= 90 deg     The upper arm from hanging (along -up): above horizontal
                                     the elbow is over the shoulder -- a flail, never taught,
                                     even for a high crash (project).
hand_over_shoulder     <= 0 mm       The wrist stays below the shoulder's height (world Y),
                                     except on the way to or from a hitpoint set higher, where
                                     it may rise to HIGH_TARGET_LIFT above that hitpoint.
hand_below_surface     > 0 / > -50   At the impact the hand (wrist and fist) is above the
                       mm            surface it strikes, along its normal: a tip stroke comes
                                     from above; a shoulder stroke (rim, edge) lies flatter,
                                     so up to 50 mm below the plane (project).
shoulder_speed         <= 1200 deg/s Angular speed of the upper arm relative to the collarbone,
elbow_speed            <= 1800 deg/s of the forearm relative to the upper arm, of the hand
wrist_speed            <= 2500 deg/s relative to the forearm: a stroke is driven mostly by the
                                     wrist, less by the elbow, least by the shoulder (motion-
                                     capture of drummers, Dahl); the bounds are several times
                                     what taps at the fastest drummer's rates need and well
                                     below throwing (decision 0015).
tip_speed              <= 15 m/s     Stick tip in the air (check-motion's threshold),
                                     now at POSTURE_FPS; the intervals that hold an impact are
                                     the bounce, not flight.
snap                   <= 6 m/s      The wrist or elbow as a point: a hand does not jump; at
                                     240 fps a 44 cm jump in 1/240 s reads 105 m/s (project).
joint_limits           0             Arm joints inside the figure's limits, every sample.
=====================  ============  ==========================================================
"""
from __future__ import annotations

import numpy as np

POSTURE_FPS = 240.0
BOUNDS = {
    "elbow_behind_m": 0.040,
    "upper_arm_deg": 90.0,
    "hand_over_shoulder_m": 0.0,
    "tip_hand_height_m": 0.0,
    "shoulder_hand_height_m": -0.050,
    "shoulder_speed_dps": 1200.0,
    "elbow_speed_dps": 1800.0,
    "wrist_speed_dps": 2500.0,
    "tip_speed_mps": 15.0,
    "snap_mps": 6.0,
    "collision_mm": 5.0,
}
HIGH_TARGET_LIFT = 0.10  # m a wrist may rise above a hitpoint that is above the shoulder
# The rules a hand stroke is measured by, in the order reports list them.
RULES = ("collision", "elbow_behind", "upper_arm_raised", "hand_over_shoulder",
         "hand_below_surface", "shoulder_speed", "elbow_speed", "wrist_speed", "tip_speed",
         "snap", "joint_limits", "unreachable")


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-12, n, 1.0)


def trunk_frame(l_shoulder: np.ndarray, r_shoulder: np.ndarray, low_spine: np.ndarray,
                high_spine: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(left, up, forward) unit vectors (F, 3) of the trunk, from its joint centres (F, 3)."""
    left = _unit(l_shoulder - r_shoulder)
    up = high_spine - low_spine
    up = _unit(up - np.sum(up * left, axis=-1, keepdims=True) * left)
    return left, up, np.cross(left, up)


def elbow_offsets(shoulder: np.ndarray, elbow: np.ndarray, left: np.ndarray, up: np.ndarray,
                  fwd: np.ndarray, side: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per frame: the elbow's distance in front of the frontal plane through its shoulder
    (m; negative: behind), out to its own side (m) and the upper arm's angle from hanging
    (degrees: 0 hanging along -up, 90 level with the shoulder)."""
    e = elbow - shoulder
    forward = np.sum(e * fwd, axis=-1)
    out = np.sum(e * left, axis=-1) * (1.0 if side == "LH" else -1.0)
    down = -np.sum(e * up, axis=-1)
    raised = np.degrees(np.arctan2(np.hypot(forward, out), down))
    return forward, out, raised


def relative_angular_speed(rot_child: np.ndarray, rot_parent: np.ndarray,
                           times: np.ndarray) -> np.ndarray:
    """(F-1,) deg/s: the angle of the child's rotation relative to its parent between
    consecutive samples, over the time between them (exact for a constant angular velocity
    between the samples; a lower bound otherwise)."""
    local = np.einsum("fji,fjk->fik", rot_parent, rot_child)  # parent^T @ child
    d = np.einsum("fji,fjk->fik", local[:-1], local[1:])
    # atan2 of the rotation's sine and cosine: exact near zero, where arccos is not
    cos = (np.trace(d, axis1=1, axis2=2) - 1.0) / 2.0
    sin = 0.5 * np.linalg.norm(np.stack([d[:, 2, 1] - d[:, 1, 2], d[:, 0, 2] - d[:, 2, 0],
                                         d[:, 1, 0] - d[:, 0, 1]], axis=1), axis=1)
    return np.degrees(np.arctan2(sin, cos)) / np.diff(times)


def point_speed(p: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(F-1,) m/s of a point (F, 3) between consecutive samples."""
    return np.linalg.norm(np.diff(p, axis=0), axis=1) / np.diff(times)


def hand_over_shoulder(wrist_y: np.ndarray, shoulder_y: np.ndarray, times: np.ndarray,
                       impacts: np.ndarray, target_y: np.ndarray) -> np.ndarray:
    """(F,) m the wrist is above what it may be at each sample: the shoulder's height, or
    HIGH_TARGET_LIFT above the hitpoint of the hand's previous or next stroke where that
    hitpoint is higher than the shoulder (a cymbal set high). ``impacts`` (S,) sorted
    stroke times of this hand, ``target_y`` (S,) their hitpoints' heights."""
    allowed = shoulder_y.copy()
    if len(impacts):
        nxt = np.clip(np.searchsorted(impacts, times), 0, len(impacts) - 1)
        prv = np.clip(nxt - 1, 0, len(impacts) - 1)
        high = np.maximum(target_y[nxt], target_y[prv]) + HIGH_TARGET_LIFT
        allowed = np.where(np.maximum(target_y[nxt], target_y[prv]) > shoulder_y,
                           np.maximum(allowed, high), allowed)
    return wrist_y - allowed


def held_intervals(times: np.ndarray, impacts: np.ndarray) -> np.ndarray:
    """(F-1,) bool: the intervals that hold an impact strictly inside or at their end's
    start -- the stick's bounce, not its flight."""
    return np.searchsorted(impacts, times[:-1] + 1e-9) < np.searchsorted(impacts, times[1:] - 1e-9)


def nearest(times: np.ndarray, at: np.ndarray) -> np.ndarray:
    """For each of ``times``, the index of the nearest of the sorted, non-empty ``at``."""
    if len(at) == 1:
        return np.zeros(len(times), int)
    k = np.clip(np.searchsorted(at, times), 1, len(at) - 1)
    return k - ((times - at[k - 1]) < (at[k] - times))


def into(times: np.ndarray, at: np.ndarray) -> np.ndarray:
    """For each interval (times[k], times[k+1]), the index of the first of the sorted
    ``at`` at or after its end: the stroke the move goes into (the last one after it)."""
    return np.minimum(np.searchsorted(at, times[1:] - 1e-9), len(at) - 1)


def per_stroke_max(keys: np.ndarray, values: np.ndarray, n: int, initial: float = -np.inf
                   ) -> tuple[np.ndarray, np.ndarray]:
    """(n,) the largest of ``values`` by key, and (n,) the index where it is (-1: none)."""
    best = np.full(n, initial, float)
    where = np.full(n, -1, int)
    if not len(keys):
        return best, where
    order = np.lexsort((values, keys))
    last = np.r_[np.flatnonzero(np.diff(keys[order])), len(order) - 1]
    k, i = keys[order[last]], order[last]
    take = values[i] > best[k]
    best[k[take]] = values[i[take]]
    where[k[take]] = i[take]
    return best, where


def frame_max(keys: np.ndarray, values: np.ndarray, own: np.ndarray) -> np.ndarray:
    """(S,) the largest of the per-frame ``values`` over the frames charged to each stroke
    (``keys``, from ``nearest``), and at least its ``own`` frame: two strokes of a hand
    closer than a frame still each get one."""
    return np.maximum(per_stroke_max(keys, values, len(own))[0], values[own])


def hand_height_breach(hand_height_m: float | None, kind: str) -> bool:
    """The hand not above the surface at the impact (see the table)."""
    if hand_height_m is None:
        return False
    if kind == "tip":
        return hand_height_m <= BOUNDS["tip_hand_height_m"]
    return hand_height_m < BOUNDS["shoulder_hand_height_m"]
