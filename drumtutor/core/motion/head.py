"""The head looks at the midpoint of the two stick tips, with a lag so it does not
twitch (SPEC §7). Computed on the fixed 50 ms clock of SPEC §4 from the start of the song,
so the result is a pure function of time."""
from __future__ import annotations

import math

import numpy as np

HEAD_CLOCK = 0.05  # s
LAG = 0.25  # s: time constant of the head following its target


def head_angles(times: np.ndarray, tips_mid: np.ndarray, eye: np.ndarray,
                limits: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """(yaw, pitch) per sample. ``tips_mid`` (N, 3) at ``times`` (N,) on the 50 ms clock,
    ``eye`` (3,) the head's pivot; limits: (low, high) for (yaw, pitch)."""
    d = tips_mid - eye
    yaw_goal = np.arctan2(d[:, 0], np.maximum(d[:, 2], 1e-3))  # + turns to the left (+X)
    pitch_goal = np.arctan2(-d[:, 1], np.hypot(d[:, 0], d[:, 2]))  # + chin down
    goal = np.stack([yaw_goal, pitch_goal], axis=1)
    goal = np.clip(goal, limits[0], limits[1])
    out = np.empty_like(goal)
    alpha = 1.0 - math.exp(-HEAD_CLOCK / LAG)
    cur = np.zeros(2)  # the song starts with the head level and straight
    for i in range(len(goal)):
        cur += (goal[i] - cur) * alpha
        out[i] = cur
    return out
