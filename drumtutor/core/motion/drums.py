"""Drum motion (SPEC §8): what a stroke does to the drum it hits, on the fixed 50 ms clock.

t counts 50 ms steps since the stroke, v is the velocity 1..128; the thesis's formulas are
in degrees with ``T`` counting down from the start value to 0 (T = start - t):

- crash, about X:  alpha = (T/5) cos((A - T) 18°) A/80,       A = 140 v/128, T from 80
- ride, about X:   alpha = sqrt(T/5) cos((A - T) 18°) A/100,  A = 300 v/128, T from 80
- hi-hat, about Z: alpha = sqrt(T/3) cos((A - T) 4.5°) A/20,  A = 60 v/128,  T from 40

Snare and floor tom shake (small pseudo-random turns about X and Z that die away), rack toms
tilt and return, and a kick stroke shakes the kick *and everything mounted on it*. The
latest stroke on a drum sets its motion (a new stroke restarts the swing).
"""
from __future__ import annotations

import bisect
import math

import numpy as np

from drumtutor.core.kit.model import Kit, rotation_matrix
from drumtutor.core.timeline.strokes import Stroke

CLOCK = 0.05  # s
LONGEST_MOTION = 80 * CLOCK  # the crash and ride swing for 80 steps


def _cymbal(role: str, v: int, steps: float) -> tuple[float, float]:
    """(about X, about Z) in degrees ``steps`` 50 ms steps after a stroke."""
    if role in ("crash", "splash", "china"):
        start, a = 80.0, 140.0 * v / 128.0
        t = start - steps
        return ((t / 5.0) * math.cos(math.radians((a - t) * 18.0)) * a / 80.0, 0.0) if t > 0 else (0, 0)
    if role == "ride":
        start, a = 80.0, 300.0 * v / 128.0
        t = start - steps
        return (math.sqrt(t / 5.0) * math.cos(math.radians((a - t) * 18.0)) * a / 100.0, 0.0) if t > 0 else (0, 0)
    if role == "hihat":
        start, a = 40.0, 60.0 * v / 128.0
        t = start - steps
        return (0.0, math.sqrt(t / 3.0) * math.cos(math.radians((a - t) * 4.5)) * a / 20.0) if t > 0 else (0, 0)
    return 0.0, 0.0


def _shake(seed: int, v: int, steps: float, amp_deg: float, decay_steps: float) -> tuple[float, float]:
    """A damped wobble with a per-stroke random phase and direction."""
    if steps < 0 or steps > 6 * decay_steps:
        return 0.0, 0.0
    rng = np.random.default_rng(seed)
    phase, dirn = rng.uniform(0, 2 * math.pi, 2)
    env = amp_deg * (v / 128.0) * math.exp(-steps / decay_steps)
    w = math.sin(phase + steps * 2.2)
    return env * w * math.cos(dirn), env * w * math.sin(dirn)


def part_angles(kit: Kit, strokes: list[Stroke], t: float,
                times: list[float] | None = None) -> dict[str, tuple[float, float]]:
    """Per part id: (about X, about Z) degrees of motion at time ``t``. ``times``: the
    strokes' times, when the caller keeps them (saves a pass over the song)."""
    last: dict[str, tuple[int, Stroke]] = {}
    refs = {r.id: r for r in kit.hitpoints()}
    # Strokes are in time order: only those of the last few seconds can still move a drum.
    times = times if times is not None else [s.time for s in strokes]
    hi = bisect.bisect_right(times, t)
    lo = bisect.bisect_left(times, t - LONGEST_MOTION)
    for i in range(lo, hi):
        s = strokes[i]
        ref = refs.get(s.hitpoint)
        if ref is None:
            continue
        pid = ref.part.id
        if ref.part.role == "kick" and ref.part.type == "double-pedal":
            parent = kit.parent_of(ref.part)
            pid = parent.id if parent is not None else pid
        last[pid] = (i, s)
    out = {}
    for pid, (i, s) in last.items():
        part = kit.part(pid)
        steps = (t - s.time) / CLOCK
        role = part.role
        if role in ("crash", "splash", "china", "ride", "hihat"):
            if role == "hihat" and s.kind in ("left-foot", "right-foot"):
                continue  # the pedal closes the hi-hat; it does not swing it
            ax, az = _cymbal(role, s.velocity, steps)
        elif role in ("snare", "floor-tom"):
            ax, az = _shake(i, s.velocity, steps, 0.8, 2.0)
        elif role == "rack-tom":
            ax, az = -1.5 * (s.velocity / 128.0) * math.exp(-steps / 3.0) * math.cos(steps * 0.9), 0.0
        elif role == "kick":
            ax, az = _shake(i, s.velocity, steps, 0.5, 1.5)
        else:
            continue
        if ax or az:
            out[pid] = (ax, az)
    return out


def part_transforms(kit: Kit, strokes: list[Stroke], t: float,
                    world: dict[str, np.ndarray] | None = None,
                    times: list[float] | None = None) -> dict[str, np.ndarray]:
    """Extra 4x4 per part, in the part's own frame, so that the motion of a part carries
    to everything mounted on it (a kick shake moves its toms)."""
    angles = part_angles(kit, strokes, t, times)
    if not angles:
        return {}
    world = world or kit.world_matrices()
    out: dict[str, np.ndarray] = {}

    def visit(part, moved_parent: np.ndarray | None) -> None:
        # Only parts that move, or stand on one that does, get an extra transform.
        w = None
        if moved_parent is not None:
            parent = kit.parent_of(part)
            w = moved_parent @ (np.linalg.inv(world[parent.id]) @ world[part.id])
        if part.id in angles:
            ax, az = angles[part.id]
            r = np.eye(4)
            r[:3, :3] = rotation_matrix(math.radians(ax), 0.0, math.radians(az))
            w = (world[part.id] if w is None else w) @ r
        if w is not None:
            out[part.id] = np.linalg.inv(world[part.id]) @ w
        for child in part.children:
            visit(child, w)

    for top in kit.root.children:
        visit(top, None)
    return out
