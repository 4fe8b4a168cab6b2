"""Feet: seated on the pedals by IK (drumtutor.core.motion.sitting), resting on the boards in their up
position; pedal strokes by ankle rotation only (SPEC §7) — the toe lifts a little before
the stroke (as far as the ankle allows; more for louder strokes), presses the board down
onto the pedal's hitpoint at the stroke's exact time, and comes back up with the board."""
from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from drumtutor.core.motion.arms import EASE_IN, EASE_OUT, EASE_SMOOTH, ArmTrack, step32_seconds
from drumtutor.core.motion.rig import SIDE_PREFIX, DrummerRig
from drumtutor.core.timeline.strokes import Stroke


def foot_lift(velocity: int) -> float:
    """Ankle dorsiflexion (radians) at the top of a pedal stroke."""
    return math.radians(6.0 + 16.0 * min(max(velocity, 1), 128) / 128.0)


def build_foot_track(rig: DrummerRig, foot: str, strokes: list[tuple[int, Stroke]],
                     tempo: float, length: float,
                     hihat_strokes: list[Stroke] | None = None,
                     block_tempos: Sequence[float] | None = None) -> ArmTrack:
    """An ankle track (same easing machinery as the arms); X is plantarflexion (+).

    ``hihat_strokes``: for the foot on a hi-hat pedal, every stroke on that hi-hat. This
    foot keeps its pedal down (hi-hat closed) except to play it and to open the hi-hat
    for an open (edge) stroke, which stays open until the next closed stroke or a pedal
    stroke chokes it — as the sound does. ``block_tempos``: each block's tempo as played
    (the lift and rebound of a stroke in a block with a tempo of its own follow it).
    """
    j = rig.skel.index(f"{SIDE_PREFIX[foot]}_ankle")
    # The ankle alone, or (a fitted figure's foot, drumtutor.core.motion.figure.press_legs) the
    # ankle first, then knee and hip: rows of (n, 3) angles either way.
    joints, leg = rig.foot_press_leg.get(foot, (np.array([j]), None))
    a0 = rig.seated[joints].copy()  # resting on the board in its up position
    if leg is None:
        pressed = a0.copy()
        pressed[0, 0] = rig.foot_press.get(foot, a0[0, 0])
    else:
        pressed = leg.copy()
    lo = rig.skel.llimit[j, 0]
    home = pressed if hihat_strokes is not None else a0
    keys: list[tuple[float, np.ndarray, int]] = [(min(0.0, strokes[0][1].time - 1.0)
                                                   if strokes else -1.0, home, EASE_SMOOTH)]
    impacts = []

    def add(t, a, e):
        if t <= keys[-1][0] + 1e-9:
            t = keys[-1][0] + 1e-6
        keys.append((t, a, e))

    def lifted(amount):
        a = a0.copy()
        a[0, 0] = max(lo, a0[0, 0] - amount)
        return a

    events: list[tuple[float, str, int, Stroke | None]] = []
    for idx, s in strokes:
        events.append((s.time, "pedal", idx, s))
    for s in hihat_strokes or []:
        if s.kind == "shoulder":
            events.append((s.time, "open", -1, s))
        elif s.kind == "tip":
            events.append((s.time, "close", -1, s))
    events.sort(key=lambda e: (e[0], e[1] != "pedal"))
    is_open = False
    prev = -math.inf
    for n, (t, what, idx, s) in enumerate(events):
        nxt = events[n + 1][0] if n + 1 < len(events) else math.inf
        step32 = step32_seconds(s, tempo, block_tempos)
        if what == "pedal":
            # The foot starts its motion ahead of the pedal: the lift begins a 1/16 early.
            up = min(2.0 * step32, 0.45 * (t - prev), 0.15)
            # Hold still until the lift begins: eased over a long gap, the toe would creep
            # up for seconds (and a hi-hat foot would open its hi-hat under closed notes).
            add(max(keys[-1][0], t - 2.0 * up), keys[-1][1], EASE_SMOOTH)
            add(t - up, lifted(foot_lift(s.velocity)), EASE_SMOOTH)
            add(t, pressed, EASE_IN)
            impacts.append((t, idx, s.hitpoint))
            reb = min(step32, 0.3 * (nxt - t))
            if hihat_strokes is None:
                add(t + reb, a0, EASE_OUT)
            is_open = False
        elif what == "open" and not is_open:
            add(max(keys[-1][0], t - min(2.0 * step32, 0.45 * (t - prev))), pressed, EASE_SMOOTH)
            add(t - min(step32, 0.2 * (t - prev)), a0, EASE_SMOOTH)
            is_open = True
            # Left open, the hi-hat closes again by itself a quarter note later.
            if nxt > t + 8 * step32:
                add(t + 8 * step32, a0, EASE_SMOOTH)
                add(t + 10 * step32, pressed, EASE_SMOOTH)
                is_open = False
        elif what == "close" and is_open:
            add(max(keys[-1][0], t - min(step32, 0.3 * (t - prev))), a0, EASE_SMOOTH)
            add(t, pressed, EASE_IN)
            is_open = False
        prev = t
    if keys[-1][0] < length:
        add(length, keys[-1][1], EASE_SMOOTH)
    return ArmTrack(foot, np.asarray(joints), np.array([k[0] for k in keys]),
                    np.stack([k[1] for k in keys]),
                    np.array([k[2] for k in keys[1:]], np.int8), impacts)
