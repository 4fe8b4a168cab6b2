"""Keeping the two arms and sticks apart.

Key poses are chosen per hand; where the two hands work close together (alternating on
one drum, the right hand crossing over to the hi-hat above the left on the snare) the
eased paths between keys can bring a stick into the other arm. ``repair`` sweeps the
performance, and where anything interpenetrates it re-solves the nearby *air* keys
(never an impact) further to each hand's own side and lower, a few rounds at most.

The test of interpenetration is the one check-motion applies (core.motion.check): the
upper arm, forearm and stick of each side as capsules.
"""
from __future__ import annotations

import numpy as np

from core.motion.arms import ArmPlanner, ArmTrack
from core.motion.collide import forward_many
from core.motion.rig import SIDE_PREFIX, DrummerRig

RADII = {"upper": 0.045, "fore": 0.04, "stick": 0.0072}  # see core.motion.check
MARGIN = 0.004  # m: repair a little before the check would fail
SWEEP_FPS = 96.0
ROUNDS = 4


def limb_segments(rig: DrummerRig, poses: np.ndarray) -> dict[str, dict[str, tuple]]:
    """Per side, per segment: (start (F, 3), end (F, 3)) for poses (F, J, 3)."""
    sk = rig.skel
    out: dict[str, dict[str, tuple]] = {}
    names = {}
    for side in ("RH", "LH"):
        p = SIDE_PREFIX[side]
        names[side] = (sk.index(f"{p}_shoulder"), sk.index(f"{p}_elbow"), sk.index(f"{p}_wrist"),
                       sk.site(f"{p}_stick_butt"), sk.site(f"{p}_stick_tip"))
    pos, rot = forward_many(rig, poses)  # one compiled loop over the frames
    for side in ("RH", "LH"):
        sh, el, wr, (jb, ob), (jt, ot) = names[side]
        seg = out[side] = {}
        seg["upper"] = (pos[:, sh], pos[:, el])
        seg["fore"] = (pos[:, el], pos[:, wr])
        seg["stick"] = (pos[:, jb] + rot[:, jb] @ ob, pos[:, jt] + rot[:, jt] @ ot)
    return out


def segment_distances(p1, q1, p2, q2) -> np.ndarray:
    """Shortest distances between segment pairs, row by row: (F, 3) each -> (F,)."""
    d1, d2, r = q1 - p1, q2 - p2, p1 - p2
    a = np.einsum("ij,ij->i", d1, d1)
    e = np.einsum("ij,ij->i", d2, d2)
    f = np.einsum("ij,ij->i", d2, r)
    c = np.einsum("ij,ij->i", d1, r)
    b = np.einsum("ij,ij->i", d1, d2)
    den = a * e - b * b
    safe_a = np.maximum(a, 1e-12)
    safe_e = np.maximum(e, 1e-12)
    s = np.where(den > 1e-12, np.clip((b * f - c * e) / np.maximum(den, 1e-12), 0.0, 1.0), 0.0)
    t = (b * s + f) / safe_e
    s = np.where(t < 0.0, np.clip(-c / safe_a, 0.0, 1.0), np.where(t > 1.0, np.clip((b - c) / safe_a, 0.0, 1.0), s))
    t = np.clip(t, 0.0, 1.0)
    return np.linalg.norm((p1 + d1 * s[:, None]) - (p2 + d2 * t[:, None]), axis=1)


def crossing_mask(rig: DrummerRig, poses: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """(F,) True where the arms or sticks interpenetrate (closer than their radii)."""
    seg = limb_segments(rig, poses)
    bad = np.zeros(len(poses), bool)
    for nr, (p1, q1) in seg["RH"].items():
        for nl, (p2, q2) in seg["LH"].items():
            bad |= segment_distances(p1, q1, p2, q2) < RADII[nr] + RADII[nl] + margin
    return bad


def repair(planner: ArmPlanner, arms: dict[str, ArmTrack], sample, length: float) -> int:
    """Push air keys apart until the sweep finds no interpenetration (or ROUNDS pass).
    ``sample(times) -> poses`` evaluates the whole body. Returns the keys re-solved."""
    frames = np.arange(0.0, length + 1.0 / SWEEP_FPS, 1.0 / SWEEP_FPS)
    # Only where the two hands' keys come near each other is worth a full sweep.
    frames = frames[_near(planner, arms, frames)]
    changed = 0
    for _ in range(ROUNDS):
        if not len(frames):
            break
        bad = crossing_mask(planner.rig, sample(frames), MARGIN)
        if not bad.any():
            break
        touched = set()
        for t in frames[bad]:
            for side, track in arms.items():
                k = int(np.searchsorted(track.times, t, side="right")) - 1
                for kk in (k, k + 1):
                    if (side, kk) not in touched and track.resolve_air(planner, kk, 1.6, 0.85):
                        touched.add((side, kk))
        if not touched:
            break
        changed += len(touched)
    return changed


def _near(planner: ArmPlanner, arms: dict[str, ArmTrack], frames: np.ndarray,
          reach: float = 0.45) -> np.ndarray:
    """Frames at which the two hands' nearest impact points are within ``reach``."""
    pts = {}
    for side, tr in arms.items():
        if not tr.impacts:
            return np.zeros(len(frames), bool)
        times = np.array([t for t, _, _ in tr.impacts])
        where = np.array([planner.points[h] for _, _, h in tr.impacts])
        idx = np.clip(np.searchsorted(times, frames), 0, len(times) - 1)
        prev = np.clip(idx - 1, 0, len(times) - 1)
        pts[side] = (where[idx], where[prev])
    r, l = pts["RH"], pts["LH"]
    near = np.zeros(len(frames), bool)
    for a in r:
        for b in l:
            near |= np.linalg.norm(a - b, axis=1) < reach
    return near

