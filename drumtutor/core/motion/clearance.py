"""Keeping the two arms and sticks apart.

Key poses are chosen per hand; where the two hands work close together (alternating on
one drum, the right hand crossing over to the hi-hat above the left on the snare) the
eased paths between keys can bring a stick into the other arm. ``repair`` sweeps the
performance, and where anything interpenetrates it re-solves the nearby *air* keys
(never an impact): further to each hand's own side and lower, or higher, or less aside
(crossed arms), whichever leaves the moves around the key farthest apart and this arm
clear of the kit, a few rounds at most. ``drumtutor.core.motion.reroute`` then mends what remains.

The test of interpenetration is the one check-motion applies (drumtutor.core.motion.check): the
upper arm, forearm and stick of each side as capsules.
"""
from __future__ import annotations

import bisect

import numpy as np

from drumtutor.core.motion.arms import MAX_SPREAD, ArmPlanner, ArmTrack
from drumtutor.core.motion.collide import forward_many
from drumtutor.core.motion.rig import SIDE_PREFIX, DrummerRig
from drumtutor.core.timeline.strokes import Stroke

RADII = {"upper": 0.045, "fore": 0.04, "stick": 0.0072}  # see drumtutor.core.motion.check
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


def repair(planner: ArmPlanner, arms: dict[str, ArmTrack], sample, length: float,
           strokes: list[Stroke] = ()) -> int:
    """Push air keys apart until the sweep finds no interpenetration (or ROUNDS pass).
    ``sample(times) -> poses`` evaluates the whole body; ``strokes`` (by time): where the
    sticks touch what they strike. Returns the keys re-solved."""
    frames = np.arange(0.0, length + 1.0 / SWEEP_FPS, 1.0 / SWEEP_FPS)
    # Only where the two hands' keys come near each other is worth a full sweep.
    frames = frames[_near(planner, arms, frames)]
    own = {side: [s for s in strokes if s.limb == side] for side in arms}
    changed = 0
    for _ in range(ROUNDS):
        if not len(frames):
            break
        poses = sample(frames)
        bad = crossing_mask(planner.rig, poses, MARGIN)
        if not bad.any():
            break
        # The hand over the other first (on a mirrored kit the same hand as on the kit
        # itself, not the same name): it is the one that goes higher.
        wrists = {side: forward_many(planner.rig, poses[bad])[0][
            :, planner.rig.skel.index(f"{SIDE_PREFIX[side]}_wrist"), 1]
            for side in arms} if len(arms) == 2 else None
        touched = set()
        moved = 0
        for n, t in enumerate(frames[bad]):
            order = list(arms.items())
            if wrists is not None and wrists["LH"][n] > wrists["RH"][n]:
                order.reverse()
            for side, track in order:
                k = int(np.searchsorted(track.times, t, side="right")) - 1
                for kk in (k, k + 1):
                    if (side, kk) in touched or kk not in track.air:
                        continue
                    touched.add((side, kk))
                    moved += _resolve(planner, arms, side, kk, own[side])
        if not moved:
            break
        changed += moved
    return changed


# Air key variants (height factor, spread factor, extra back m). Side by side on a drum
# the hands go apart to their own sides and lower; crossed (the right hand on the hi-hat
# or crash, the left coming back from the floor tom) that brings them together, and one
# goes over the other instead.
VARIANTS = ((0.85, 1.6, 0.0), (1.3, 1.0, 0.0), (0.75, 1.0, 0.0), (1.0, 0.6, 0.0),
            (1.3, 0.6, 0.0), (0.75, 1.6, 0.0), (1.6, 1.0, 0.0), (1.0, 1.0, 0.08))
KIT_FREE = 0.003  # m: an arm this deep in the kit or body is not worse for it


_TIMES: dict[int, tuple[list, list[float]]] = {}


def _stroke_times(strokes: list[Stroke]) -> list[float]:
    """The strokes' times (sorted), computed once per list."""
    hit = _TIMES.get(id(strokes))
    if hit is None or hit[0] is not strokes:
        _TIMES.clear()  # one performance at a time: keep no list alive past its build
        hit = _TIMES[id(strokes)] = (strokes, [s.time for s in strokes])
    return hit[1]


def situation(planner: ArmPlanner, arms: dict[str, ArmTrack], side: str, k: int,
              times: np.ndarray, strokes: list[Stroke], what: str) -> tuple:
    """What a repair of key ``k`` of ``side`` over ``times`` depends on, relative to the
    key's time: its neighbouring keys, the other arm there, the strokes there. Equal in
    every loop of a song and every repeat of a bar, so a repair is decided once."""
    track = arms[side]
    t = track.times[k]
    js = range(max(k - 1, 0), min(k + 1, len(track.times) - 1) + 1)
    other = np.zeros(0)
    for s, tr in arms.items():
        if s != side:
            other = tr.sample(times)
    air = track.air.get(k)
    at = _stroke_times(strokes)
    return (what, side, k - js.start, tuple(round(float(track.times[j] - t), 6) for j in js),
            b"".join(np.round(track.angles[j], 6).tobytes() for j in js),
            tuple(int(track.ease[j - 1]) for j in js if j > 0),
            None if air is None else (air[0], *(round(float(x), 6) for x in air[1:])),
            round(float(times[0] - t), 6), round(float(times[-1] - t), 6), len(times),
            np.round(other, 5).tobytes(),
            tuple((round(s.time - t, 6), s.hitpoint, s.kind)
                  for s in strokes[bisect.bisect_left(at, float(times[0]) - 0.05):
                                   bisect.bisect_right(at, float(times[-1]) + 0.05)]))


def variant_poses(planner: ArmPlanner, arms: dict[str, ArmTrack], side: str, k: int,
                  keys: list[np.ndarray], times: np.ndarray) -> np.ndarray:
    """Both arms at ``times`` (F,) with key ``k`` of ``side`` replaced by each of ``keys``
    in turn: (len(keys) * F, J, 3), the variants one after the other."""
    base = np.repeat(planner.rig.seated[None], len(times), axis=0)
    for other, tr in arms.items():
        if other != side:
            base[:, tr.joints] = tr.sample(times)
    track = arms[side]
    saved = track.angles[k].copy()
    out = np.repeat(base[None], len(keys), axis=0)
    for v, key in enumerate(keys):
        track.angles[k] = key
        out[v][:, track.joints] = track.sample(times)
    track.angles[k] = saved
    return out.reshape(-1, *base.shape[1:])


def _resolve(planner: ArmPlanner, arms: dict[str, ArmTrack], side: str, k: int,
             strokes: list[Stroke]) -> int:
    """Re-solve air key ``k`` of ``side`` as the variant that leaves the moves into and out
    of it the farthest from the other arm and clear of the kit; 1 when it changed."""
    track = arms[side]
    hid, h, back, cock, sp = track.air[k]
    lo = track.times[max(k - 1, 0)]
    hi = track.times[min(k + 1, len(track.times) - 1)]
    times = np.linspace(lo, hi, 18)[1:-1]
    args = [[hid, h * fh, back + fb, cock, min(MAX_SPREAD, sp * fs)] for fh, fs, fb in VARIANTS]
    # A song's loops and repeated bars meet the same situation again: decided once.
    memo = situation(planner, arms, side, k, times, strokes, "resolve")
    v = planner.memo.get(memo)
    if v is None:
        keys = [track.angles[k].copy()] + [planner.above(side, hid, a[1], a[2], cock, a[4])
                                           for a in args]
        poses = variant_poses(planner, arms, side, k, keys, times)
        cross = crossing_depth(planner.rig, poses, MARGIN).reshape(len(keys), -1).max(axis=1)
        kit = planner.depth_along(side, poses, times, strokes, len(keys)).reshape(
            len(keys), -1).max(axis=1)
        score = np.maximum(cross, kit - KIT_FREE)
        score[0] -= 5e-4  # the key as it is, unless a variant is clearly better
        v = planner.memo[memo] = int(np.argmin(score))
    if v == 0:
        return 0
    a = args[v - 1]
    keys = [None] * v + [planner.above(side, hid, a[1], a[2], cock, a[4])]
    track.angles[k] = keys[v]
    track.air[k] = args[v - 1]
    return 1


def crossing_depth(rig: DrummerRig, poses: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """(F,) how far the arms and sticks of the two sides are inside each other (their
    radii plus ``margin`` minus their distance; negative: apart)."""
    seg = limb_segments(rig, poses)
    out = np.full(len(poses), -np.inf)
    for nr, (p1, q1) in seg["RH"].items():
        for nl, (p2, q2) in seg["LH"].items():
            out = np.maximum(out, RADII[nr] + RADII[nl] + margin
                             - segment_distances(p1, q1, p2, q2))
    return out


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

