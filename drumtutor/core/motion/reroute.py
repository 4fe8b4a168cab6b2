"""The last pass over each hand's keys: what still goes through the kit or the body.

Key poses are chosen clear (``ArmPlanner.impact`` and ``above`` weigh the collision model)
and moves between drums get via keys (``ArmPlanner.clear_path``), but the eased path
between two clear keys can still swing the hand into a cymbal above the drum it plays (the
left hand on the rack tom under the hi-hat) or a stick through a shell on the way. This
pass samples each hand's track as check-motion will (``drumtutor.core.motion.check``: the arm and
stick against the body and the kit, the stick allowed on the part it strikes around its
impact), and where something is deeper than ``LIMIT``:

* an air key next to it (upswing, rebound) is solved again lower, higher, further back or
  aside, whichever leaves its two moves the least deep;
* a move between two keys that are not impacts gets a via key at the deepest instant,
  lifted up and back from where the hand was;
* a via key next to an impact (the move off a stroke cannot change) is solved again with
  the tip a little up, back or down;
* a move whose tip swings faster than ``MAX_TIP_SPEED`` gets a via key halfway with the tip
  midway (``_straighten``).

Where the two arms still pass through each other on a move, the hand over the other goes
higher and the one under it lower (via keys), or one of them hurries ahead or waits: a
via at the crossing that is already its next air key's pose, or still its last one's.

Impacts are never touched (the stick is on its hitpoint at its time), nor the other arm
(``drumtutor.core.motion.clearance`` keeps the two apart, and runs before this).
"""
from __future__ import annotations

import numpy as np

from drumtutor.core.motion.arms import EASE_SMOOTH, ArmPlanner, ArmTrack
from drumtutor.core.motion.clearance import MARGIN, crossing_depth, situation
from drumtutor.core.motion.collide import forward_many
from drumtutor.core.timeline.strokes import Stroke

LIMIT = 0.003  # m: repair a little before check-motion's 5 mm would fail
FPS = 60.0  # check-motion's rate
ROUNDS = 3
SEGMENT_SAMPLES = 10  # poses checked per move when comparing a key's variants
# Air key variants: (height factor, extra back m, spread factor, cock factor), tried in
# this order. The last ones cock the stick further up and lift it higher: off an edge
# stroke (the left hand's crash at the start of a song) the stick leaves over the rim,
# and a rebound that only rises grazes the cymbal before it has lifted clear.
AIR_VARIANTS = ((0.7, 0.0, 1.0, 1.0), (0.5, 0.0, 1.0, 1.0), (1.0, 0.06, 1.0, 1.0),
                (0.7, 0.06, 1.0, 1.0), (1.35, 0.0, 1.0, 1.0), (1.0, 0.0, 1.6, 1.0),
                (0.7, 0.0, 0.5, 1.0), (1.35, 0.06, 1.0, 1.0), (0.5, 0.06, 1.0, 1.0),
                (0.5, 0.0, 0.5, 1.0), (1.0, 0.12, 1.0, 1.0), (0.7, 0.12, 0.5, 1.0),
                (1.0, 0.0, 1.0, 1.6), (1.0, 0.0, 0.5, 2.0), (1.35, -0.03, 1.0, 2.0))
# Crossed arms: (up m, back m) of the via key of the hand over the other, and of the one
# under it.
OVER_MOVES = ((0.06, 0.0), (0.12, 0.0), (0.12, 0.06), (0.18, 0.0), (0.2, 0.1))
UNDER_MOVES = ((-0.05, 0.06), (-0.08, 0.1), (0.0, 0.12), (-0.12, 0.05), (-0.1, 0.16))
UNCROSS_ROUNDS = 5
MAX_TIP_SPEED = 14.0  # m/s: a via key must not make the tip faster (check-motion: 15 at 60 fps;
# this is measured at twice that rate, so it is the stricter figure)
VIA_LIFTS = ((0.06, 0.0), (0.06, 0.08), (0.12, 0.0), (0.12, 0.1), (0.0, 0.12), (0.2, 0.05))
# A via key next to a stroke may also have to drop: the hand rising off a rack tom into
# the hi-hat above it.
NUDGES = ((0.0, 0.05), (-0.03, 0.05), (0.04, 0.04), (-0.05, 0.0), (0.0, 0.1), (0.06, 0.0),
          (-0.05, 0.1), (0.1, 0.05))


def reroute(planner: ArmPlanner, arms: dict[str, ArmTrack], strokes: list[Stroke],
            length: float) -> int:
    """Repair every hand's track in place; returns the keys changed or added."""
    changed = 0
    for side, track in arms.items():
        own = [s for s in strokes if s.limb == side]
        changed += _reroute_hand(planner, side, track, own, length)
        changed += _straighten(planner, arms, side, own)
    if len(arms) == 2:
        times = np.arange(0.0, length + 0.5 / FPS, 1.0 / FPS)
        for _ in range(UNCROSS_ROUNDS):
            n, bad = _uncross(planner, arms, strokes, times)
            if not n:
                break
            changed += n
            times = _around(times, bad)
    return changed


def _around(times: np.ndarray, at: np.ndarray, reach: float = 0.6) -> np.ndarray:
    """The ``times`` within ``reach`` of any of ``at`` (both sorted)."""
    i = np.clip(np.searchsorted(at, times), 1, max(len(at) - 1, 1)) if len(at) > 1 else None
    if i is None:
        return times[np.abs(times - at[0]) <= reach] if len(at) else times[:0]
    near = np.minimum(np.abs(times - at[i - 1]), np.abs(times - at[i]))
    return times[near <= reach]


def _both(planner: ArmPlanner, arms: dict[str, ArmTrack], times: np.ndarray) -> np.ndarray:
    poses = np.repeat(planner.rig.seated[None], len(times), axis=0)
    for track in arms.values():
        poses[:, track.joints] = track.sample(times)
    return poses


def _tips(planner: ArmPlanner, side: str, poses: np.ndarray) -> np.ndarray:
    """(F, 3) the stick tip of ``side`` in poses (F, J, 3)."""
    j, off = planner.rig.skel.site(f"{'r' if side == 'RH' else 'l'}_stick_tip")
    pos, rot = forward_many(planner.rig, poses)
    return pos[:, j] + rot[:, j] @ off


def _uncross(planner: ArmPlanner, arms: dict[str, ArmTrack], strokes: list[Stroke],
             times: np.ndarray) -> tuple[int, np.ndarray]:
    """Where the two arms still pass through each other on a move (the left hand back from
    the floor tom while the right comes down from the crash to the hi-hat), the hand that
    is over the other goes higher and the one under it lower and nearer the body, by via
    keys at the deepest instant, whichever clears it (and keeps each arm off the kit).
    Returns the via keys added and the times found crossed."""
    if not len(times):
        return 0, times
    deep = crossing_depth(planner.rig, _both(planner, arms, times), MARGIN)
    bad = np.flatnonzero(deep > 0.0)
    if not len(bad):
        return 0, times[:0]
    # One repair per run of frames, at its deepest.
    runs = np.split(bad, np.flatnonzero(np.diff(bad) > 1) + 1)
    impacts = {side: np.array([t for t, _, _ in tr.impacts]) for side, tr in arms.items()}
    own = {side: [s for s in strokes if s.limb == side] for side in arms}
    changed = 0
    for run in runs:
        f = run[int(np.argmax(deep[run]))]
        tm = float(times[f])
        pose = _both(planner, arms, np.array([tm]))[0]
        wrist = {side: planner.rig.joint_world(pose, f"{'r' if side == 'RH' else 'l'}_wrist")
                 for side in arms}
        over = "RH" if wrist["RH"][1] >= wrist["LH"][1] else "LH"
        moves = {over: OVER_MOVES, ("LH" if over == "RH" else "RH"): UNDER_MOVES}
        for side in (over, "LH" if over == "RH" else "RH"):
            track = arms[side]
            k = int(np.clip(np.searchsorted(track.times, tm, side="right") - 1, 0,
                            len(track.times) - 2))
            if _is_impact(track, k, impacts[side]) or _is_impact(track, k + 1, impacts[side]):
                continue
            t0, t1 = track.times[k], track.times[k + 1]
            if min(tm - t0, t1 - tm) < 0.015:
                continue
            grid = _grid(t0, t1)
            memo = situation(planner, arms, side, k, grid, own[side],
                             ("uncross", round(tm - t0, 6), over, _phase(t0)))
            if memo in planner.memo:
                via = planner.memo[memo]
                if via is not None:
                    _insert(track, k, tm, via[1])
                    changed += 1
                    if via[0]:
                        break
                continue
            planner.memo[memo] = None
            at = planner._full(side, track.sample(np.array([tm]))[0])
            butt, tip = planner.rig.stick(at, side)
            d = (tip - butt) / np.linalg.norm(tip - butt)
            vias = []
            for lift, back in moves[side]:
                ang, _, _ = planner.rig.solve_arm(side, tip + np.array([0.0, lift, -back]), d,
                                                  pose=at, weight=0.04)
                planner.solves += 1
                vias.append(ang)
            # Or the hand hurries ahead of the other, or waits for it to pass: already at
            # one of its next air keys (up to its next stroke), or still at its last.
            vias.extend(track.angles[j] for j in _air_around(track, k, impacts[side]))
            # The move as it is, then with each via; all measured in one go.
            poses = [_both(planner, arms, grid)]
            for ang in vias:
                _insert(track, k, tm, ang)
                poses.append(_both(planner, arms, grid))
                _remove(track, k + 1)
            poses = np.concatenate(poses)
            n = len(vias) + 1
            cross = crossing_depth(planner.rig, poses, MARGIN).reshape(n, -1).max(axis=1)
            kit = planner.depth_along(side, poses, grid, own[side], n).reshape(n, -1).max(axis=1)
            tips = _tips(planner, side, poses).reshape(n, len(grid), 3)
            speed = (np.linalg.norm(np.diff(tips, axis=1), axis=2) / np.diff(grid)[None]).max(
                axis=1, initial=0.0)
            # A via that puts this arm into the body or the kit, or snaps the tip, is no
            # answer, however far apart it takes the arms.
            score = cross + ((kit > LIMIT) | (speed > MAX_TIP_SPEED))
            v = int(np.argmin(score[1:])) + 1
            if score[v] < score[0] - 5e-4:
                _insert(track, k, tm, vias[v - 1])
                planner.memo[memo] = (bool(score[v] <= 0.0), vias[v - 1])
                changed += 1
                if score[v] <= 0.0:
                    break
    return changed, times[bad]


def _air_around(track: ArmTrack, k: int, impact_times: np.ndarray) -> list[int]:
    """The keys after key ``k`` up to the hand's next impact and those from ``k`` back to
    its last one (impacts left out), nearest first."""
    ahead, back = [], []
    for j in range(k + 1, len(track.times)):
        if _is_impact(track, j, impact_times):
            break
        ahead.append(j)
    for j in range(k, -1, -1):
        if _is_impact(track, j, impact_times):
            break
        back.append(j)
    return ahead + back


def _depths(planner: ArmPlanner, side: str, track: ArmTrack, times: np.ndarray,
            strokes: list[Stroke]) -> np.ndarray:
    """(F,) the deepest penetration of this hand's arm and stick at ``times``."""
    if not len(times):
        return np.zeros(0)
    poses = np.repeat(planner.rig.seated[None], len(times), axis=0)
    poses[:, track.joints] = track.sample(times)
    return planner.depth_along(side, poses, times, strokes)


def _reroute_hand(planner: ArmPlanner, side: str, track: ArmTrack, strokes: list[Stroke],
                  length: float) -> int:
    if len(track.times) < 2:
        return 0
    impact_times = np.array([t for t, _, _ in track.impacts])
    changed = 0
    times = np.arange(0.0, length + 0.5 / FPS, 1.0 / FPS)
    for _ in range(ROUNDS):
        deep = _depths(planner, side, track, times, strokes)
        bad = times[deep > LIMIT]
        if not len(bad):
            break
        times = _around(times, bad)  # a repair changes the moves around it, nothing else
        intervals = sorted(set(np.clip(np.searchsorted(track.times, bad, side="right") - 1,
                                       0, len(track.times) - 2).tolist()))
        done_keys: set[int] = set()
        inserted = 0
        for k in intervals:
            k += inserted
            air = [kk for kk in (k, k + 1) if kk in track.air and kk not in done_keys]
            for kk in air:
                done_keys.add(kk)
                changed += _reroute_air(planner, side, track, kk, strokes)
            if _is_impact(track, k, impact_times) or _is_impact(track, k + 1, impact_times):
                # A move off or onto a stroke: only its other key, a via, can give way.
                for kk in (k, k + 1):
                    inner = 0 < kk < len(track.times) - 1
                    if (inner and kk not in track.air and kk not in done_keys
                            and not _is_impact(track, kk, impact_times)):
                        done_keys.add(kk)
                        changed += _nudge(planner, side, track, kk, strokes)
                continue
            if air and _segment_depth(planner, side, track, k, strokes) <= LIMIT:
                continue
            if _via(planner, side, track, k, strokes):
                inserted += 1
                changed += 1
    return changed


def _is_impact(track: ArmTrack, k: int, impact_times: np.ndarray) -> bool:
    if not len(impact_times):
        return False
    i = int(np.clip(np.searchsorted(impact_times, track.times[k]), 0, len(impact_times) - 1))
    return any(abs(impact_times[j] - track.times[k]) < 1e-9
               for j in (i - 1, i) if 0 <= j < len(impact_times))


def _segment_depth(planner: ArmPlanner, side: str, track: ArmTrack, k: int,
                   strokes: list[Stroke]) -> float:
    times = _grid(track.times[k], track.times[k + 1])
    return float(_depths(planner, side, track, times, strokes).max())


def _span(track: ArmTrack, k: int) -> np.ndarray:
    """Sample times over the moves into and out of key ``k`` (ends excluded)."""
    lo = track.times[max(k - 1, 0)]
    hi = track.times[min(k + 1, len(track.times) - 1)]
    return _grid(lo, hi)


def _grid(lo: float, hi: float) -> np.ndarray:
    """Times strictly between ``lo`` and ``hi``: every frame check-motion samples there
    and the frames halfway between, at least SEGMENT_SAMPLES of them."""
    step = 0.5 / FPS
    grid = np.arange(np.ceil(lo / step) * step, hi, step)
    grid = grid[(grid > lo + 1e-9) & (grid < hi - 1e-9)]
    if len(grid) >= SEGMENT_SAMPLES:
        return grid
    return lo + (hi - lo) * np.linspace(0.0, 1.0, SEGMENT_SAMPLES + 2)[1:-1]


def _phase(t: float) -> float:
    """Where ``t`` falls between two of check-motion's frames: a repair's samples depend
    on it, so a memo of repairs keys on it too."""
    return round(float(t * FPS) % 1.0, 3)


def _reroute_air(planner: ArmPlanner, side: str, track: ArmTrack, k: int,
                 strokes: list[Stroke]) -> int:
    """Solve air key ``k`` again as the variant whose two moves are the least deep."""
    hid, h, back, cock, sp = track.air[k]
    times = _span(track, k)
    args = [[hid, h * fh, back + fb, cock * fc, sp * fs] for fh, fb, fs, fc in AIR_VARIANTS]
    memo = situation(planner, {side: track}, side, k, times, strokes,
                     ("air", _phase(track.times[k])))
    v = planner.memo.get(memo)
    if v is None:
        keys = [track.angles[k].copy()] + [planner.above(side, hid, a[1], a[2], a[3], a[4])
                                           for a in args]
        saved = track.angles[k].copy()
        poses = np.repeat(planner.rig.seated[None], len(keys) * len(times), axis=0)
        for n, key in enumerate(keys):
            track.angles[k] = key
            poses[n * len(times):(n + 1) * len(times), track.joints] = track.sample(times)
        track.angles[k] = saved
        deep = planner.depth_along(side, poses, times, strokes, len(keys)).reshape(
            len(keys), -1).max(axis=1)
        # The first variant that clears it (they go from the least change to the most),
        # else the least deep if clearly better than the key as it is.
        ok = np.flatnonzero(deep[1:] <= LIMIT)
        v = int(ok[0]) + 1 if len(ok) else int(np.argmin(deep))
        if deep[v] >= deep[0] - 5e-4:
            v = 0
        planner.memo[memo] = v
    if v == 0:
        return 0
    a = args[v - 1]
    track.angles[k] = planner.above(side, hid, a[1], a[2], a[3], a[4])
    track.air[k] = a
    return 1


def _straighten(planner: ArmPlanner, arms: dict[str, ArmTrack], side: str,
                strokes: list[Stroke]) -> int:
    """Moves whose tip swings faster than MAX_TIP_SPEED get a via key halfway, the tip
    midway between where it starts and ends: blending joint angles across a long move (the
    floor tom to a crash up high and across) whips the tip round an arc; through the
    midpoint it travels the straight way. Kept only where it makes the move clearly slower
    and goes no deeper into the kit or the other arm. Returns the keys added."""
    track = arms[side]
    if len(track.times) < 2:
        return 0
    step = 0.5 / FPS
    grid = np.arange(track.times[0], track.times[-1], step)
    if len(grid) < 2:
        return 0
    v = np.linalg.norm(np.diff(_tips(planner, side, _poses(planner, track, grid)), axis=0),
                       axis=1) / step
    fast = grid[:-1][v > MAX_TIP_SPEED]
    moves = sorted({int(k) for k in np.searchsorted(track.times, fast, side="right") - 1})
    added = 0
    for k in moves:
        k += added
        t0, t1 = track.times[k], track.times[k + 1]
        if t1 - t0 < 0.06:
            continue
        times = _grid(t0, t1)
        before = _move_figures(planner, arms, side, times, strokes)
        a0, a1 = planner._full(side, track.angles[k]), planner._full(side, track.angles[k + 1])
        (b0, p0), (b1, p1) = planner.rig.stick(a0, side), planner.rig.stick(a1, side)
        d = (p0 - b0) / np.linalg.norm(p0 - b0) + (p1 - b1) / np.linalg.norm(p1 - b1)
        tm = 0.5 * (t0 + t1)
        at = planner._full(side, track.sample(np.array([tm]))[0])
        best = None
        for lift in (0.0, 0.05, 0.1):
            target = 0.5 * (p0 + p1) + np.array([0.0, lift, 0.0])
            ang, _, _ = planner.rig.solve_arm(side, target, d / np.linalg.norm(d), pose=at,
                                              weight=0.04)
            planner.solves += 1
            _insert(track, k, tm, ang)
            after = _move_figures(planner, arms, side, _grid(t0, t1), strokes)
            _remove(track, k + 1)
            if (after[1] <= max(LIMIT, before[1]) and after[2] <= max(0.0, before[2])
                    and after[0] < before[0] - 1.0 and (best is None or after[0] < best[0])):
                best = (after[0], ang)
        if best is not None:
            _insert(track, k, tm, best[1])
            added += 1
    return added


def _move_figures(planner: ArmPlanner, arms: dict[str, ArmTrack], side: str,
                  times: np.ndarray, strokes: list[Stroke]) -> tuple[float, float, float]:
    """(peak tip speed, deepest into the kit or body, deepest into the other arm) of
    ``side`` over ``times``."""
    poses = _poses(planner, arms[side], times)
    tips = _tips(planner, side, poses)
    speed = float((np.linalg.norm(np.diff(tips, axis=0), axis=1) / np.diff(times)).max())
    deep = float(planner.depth_along(side, poses, times, strokes).max())
    cross = (float(crossing_depth(planner.rig, _both(planner, arms, times), MARGIN).max())
             if len(arms) == 2 else -1.0)
    return speed, deep, cross


def _poses(planner: ArmPlanner, track: ArmTrack, times: np.ndarray) -> np.ndarray:
    poses = np.repeat(planner.rig.seated[None], len(times), axis=0)
    poses[:, track.joints] = track.sample(times)
    return poses


def _nudge(planner: ArmPlanner, side: str, track: ArmTrack, k: int,
           strokes: list[Stroke]) -> int:
    """Via key ``k`` (next to a stroke) solved again with the tip moved up, back or down,
    whichever leaves its two moves the least deep; 1 if it changed."""
    times = _span(track, k)
    before = float(_depths(planner, side, track, times, strokes).max())
    saved = track.angles[k].copy()
    at = planner._full(side, saved)
    butt, tip = planner.rig.stick(at, side)
    d = (tip - butt) / np.linalg.norm(tip - butt)
    best = (before, saved)
    for lift, back in NUDGES:
        ang, _, _ = planner.rig.solve_arm(side, tip + np.array([0.0, lift, -back]), d,
                                          pose=at, weight=0.04)
        planner.solves += 1
        track.angles[k] = ang
        x = float(_depths(planner, side, track, times, strokes).max())
        if x < best[0] - 5e-4:
            best = (x, ang)
        if x <= LIMIT:
            break
    track.angles[k] = best[1]
    return int(best[1] is not saved)


def _via(planner: ArmPlanner, side: str, track: ArmTrack, k: int,
         strokes: list[Stroke]) -> bool:
    """A via key in the move from key ``k`` to ``k + 1``, at its deepest instant, lifted
    up and back from the path's pose there; False when no lift clears it better."""
    t0, t1 = track.times[k], track.times[k + 1]
    if t1 - t0 < 0.04:
        return False
    times = _grid(t0, t1)
    deep = _depths(planner, side, track, times, strokes)
    f = int(np.argmax(deep))
    tm = float(times[f])
    at = planner._full(side, track.sample(np.array([tm]))[0])
    butt, tip = planner.rig.stick(at, side)
    d = (tip - butt) / np.linalg.norm(tip - butt)
    best = None
    for lift, back in VIA_LIFTS:
        target = tip + np.array([0.0, lift, -back])
        ang, _, _ = planner.rig.solve_arm(side, target, d, pose=at, weight=0.04)
        planner.solves += 1
        x = float(planner.depth(side, planner._full(side, ang)[None])[0])
        if best is None or x < best[0]:
            best = (x, ang)
        if x <= LIMIT:
            break
    if best is None or best[0] >= float(deep[f]):
        return False
    _insert(track, k, tm, best[1])
    after = float(_depths(planner, side, track, _grid(t0, t1), strokes).max())
    if after >= float(deep[f]):  # the via made it no better: take it out again
        _remove(track, k + 1)
        return False
    return True


def _insert(track: ArmTrack, k: int, t: float, ang: np.ndarray) -> None:
    """A key at time ``t`` between keys ``k`` and ``k + 1``, eased smoothly both ways."""
    track.times = np.insert(track.times, k + 1, t)
    track.angles = np.insert(track.angles, k + 1, ang, axis=0)
    track.ease = np.insert(track.ease, k, EASE_SMOOTH)
    track.air = {(i if i <= k else i + 1): v for i, v in track.air.items()}


def _remove(track: ArmTrack, k: int) -> None:
    track.times = np.delete(track.times, k)
    track.angles = np.delete(track.angles, k, axis=0)
    track.ease = np.delete(track.ease, k - 1)
    track.air = {(i if i < k else i - 1): v for i, v in track.air.items() if i != k}
