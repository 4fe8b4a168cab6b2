"""The torso turns and leans toward a drum the arm alone would reach badly.

The arm planner (drumtutor.core.motion.arms) solves every key pose from the seated trunk. Where
that leaves the arm straight or raised above the shoulder (a ride moved far out and up),
a drummer turns the upper body toward it instead. This module:

1. measures, per hand and hitpoint, how much the upright trunk's impact pose strains the
   arm (``need`` 0..1: the elbow nearly straight, the upper arm raised toward the
   horizontal or above);
2. per hand and hitpoint, a turn toward a straining one (about the vertical through the
   spine's base, a share of its azimuth; a lean for one that lies low), kept only where
   the turned trunk's own impact pose strains the arm clearly less (``EASE_MIN``);
3. a torso track from the strokes: keys at the strokes, the turn complete ``LEAD``
   before a turned stroke (the hands' targets lead it), held through a passage of such
   strokes, reached and left over ``RAMP`` seconds with a smooth step; both hands' turns
   add, within the spine's limits; exactly upright away from them (no gratuitous motion);
4. re-solves every arm key that falls where the trunk is turned with a planner whose
   seated trunk is turned so (``turned_planner``): the arms' IK starts from the turned
   shoulders, the elbow hangs from them, so the arm bends instead of reaching.

The turn and lean are spread over the spine joints the figure has (H-Anim ``vl5`` ..
``vt1`` or whatever subset, in proportion to each joint's range); a figure without spine
joints keeps its trunk still.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from drumtutor.core.motion.rig import DIRECTION_WEIGHT, SIDE_PREFIX, DrummerRig

# The spine joints that turn the trunk, lowest first, by H-Anim name (any subset).
SPINE = ("vl5", "vl4", "vl3", "vl2", "vl1", "vt12", "vt11", "vt10", "vt9", "vt8", "vt7",
         "vt6", "vt5", "vt4", "vt3", "vt2", "vt1")
FLEX_OK = math.radians(55.0)  # an elbow bent this much or more is no strain
RAISE_OK = math.radians(75.0)  # upper arm this far up from hanging is no strain ...
RAISE_SPAN = math.radians(40.0)  # ... and this much more is the full strain
REACH_MISS = 5e-4  # m: a turned impact pose may miss by this much (or the upright's)
NEED_MIN = 0.6  # the trunk turns only for a clear strain (the default kit's hi-hat, crash
# and floor tom strain the arm less: see docs/decisions/0009 for what turning them did)
YAW_SHARE = 0.5  # of the hitpoint's azimuth (from the spine's base) the trunk turns
YAW_MAX = math.radians(25.0)  # seated trunk rotation used at most
LEAN_MAX = math.radians(10.0)  # forward lean added at most, for a low far hitpoint
LOW = 0.25  # m below the shoulder where a hitpoint gets the whole lean
LEAD = 0.15  # s: the turn is complete this long before the stroke ...
HOLD = 0.10  # s: ... and held this long after it
RAMP = 0.35  # s: reached and left over this long (smoothstep) ...
TURN_SPEED = math.radians(80.0)  # ... and between keys at most this fast on average
STEP = math.radians(2.5)  # the trunk's pose at a stroke, on this grid (solves are shared)
PASSAGE = 2.0  # s: strokes this close that want the same turn hold it between them
TURN_COST = 0.3  # strain per radian of turn: a turn must earn its keep ...
EASE_MIN = 0.1  # ... and ease the strain by this much at least
PIN_GAP = 0.05  # s: no pinning key this close to another key
# A drummer also turns a little toward a drum well off to the side that the arm reaches
# without strain (the floor tom, the ride, a crash): a share of the azimuth beyond
# NATURAL_FREE, at most NATURAL_MAX, where it strains the arm no more and reaches it as
# well. Such turns are then kept only where the whole turned passage plays clean
# (drumtutor.core.motion.performance: ``verified`` runs).
NATURAL_FREE = math.radians(25.0)
NATURAL_SHARE = 0.5
NATURAL_MAX = math.radians(12.5)
NATURAL_SLACK = 0.05  # strain the natural turn may add at most
CLEAR_DEPTH = 1e-3  # m: an upright impact pose this deep into the kit tries CLEAR_TURNS
CLEAR_TURNS = (math.radians(5.0), math.radians(10.0))
DEPTH_COST = 100.0  # strain per metre of the impact pose in the kit
AIR_WEIGHT = 0.04  # as drumtutor.core.motion.arms.AIR_DIRECTION_WEIGHT: in the air the tip matters


@dataclass
class TorsoTrack:
    """Yaw (+ to the left) and extra forward lean (radians) of the trunk over time: keys
    eased into each other with a smooth step (the value at a key is exact: the arm keys of
    a stroke are solved with the trunk as it is at the stroke)."""

    times: np.ndarray  # (K,) key times, ascending
    yaw: np.ndarray  # (K,)
    lean: np.ndarray  # (K,)
    joints: np.ndarray  # spine joint indices
    yaw_share: np.ndarray  # per joint, summing to 1
    lean_share: np.ndarray

    def at(self, times) -> tuple[np.ndarray, np.ndarray]:
        """(yaw, lean) at ``times`` (F,)."""
        t = np.atleast_1d(np.asarray(times, float))
        if len(self.times) < 2:
            v = (self.yaw[0], self.lean[0]) if len(self.times) else (0.0, 0.0)
            return np.full(len(t), v[0]), np.full(len(t), v[1])
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 2)
        t0, t1 = self.times[k], self.times[k + 1]
        u = np.clip((t - t0) / np.maximum(t1 - t0, 1e-12), 0.0, 1.0)
        w = u * u * (3.0 - 2.0 * u)
        return (self.yaw[k] + (self.yaw[k + 1] - self.yaw[k]) * w,
                self.lean[k] + (self.lean[k + 1] - self.lean[k]) * w)

    def apply(self, rig: DrummerRig, poses: np.ndarray, times) -> np.ndarray:
        """``poses`` (F, J, 3) with the trunk turned and leant as at ``times``: the spine
        joints' Y and X moved from the seated pose by their shares, within limits."""
        if not len(self.joints) or not (np.any(self.yaw) or np.any(self.lean)):
            return poses
        yaw, lean = self.at(times)
        return _turned(rig, poses, self.joints, self.yaw_share, self.lean_share, yaw, lean)

    def degrees_at(self, times) -> np.ndarray:
        """(F, 2): the trunk's yaw and extra lean in degrees."""
        yaw, lean = self.at(times)
        return np.degrees(np.stack([yaw, lean], axis=1))


def _turned(rig, poses, joints, ys, ls, yaw, lean) -> np.ndarray:
    sk = rig.skel
    j = joints
    base = rig.seated[j]
    poses[:, j, 1] = np.clip(base[None, :, 1] + np.asarray(yaw)[:, None] * ys[None],
                             sk.llimit[j, 1], sk.ulimit[j, 1])
    poses[:, j, 0] = np.clip(base[None, :, 0] + np.asarray(lean)[:, None] * ls[None],
                             sk.llimit[j, 0], sk.ulimit[j, 0])
    return poses


def spine_joints(rig: DrummerRig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(joint indices, yaw shares, lean shares) of the figure's spine: each joint takes a
    share of a turn in proportion to its range that way (of a lean: what is left of its
    flexion range above the seated lean)."""
    sk = rig.skel
    joints = [sk.index(n) for n in SPINE if sk.has_joint(n)]
    if not joints:
        return np.zeros(0, int), np.zeros(0), np.zeros(0)
    j = np.array(joints)
    turn = np.minimum(-sk.llimit[j, 1], sk.ulimit[j, 1]).clip(0.0, None)
    bend = (sk.ulimit[j, 0] - rig.seated[j, 0]).clip(0.0, None)
    turn = np.where(np.isfinite(turn), turn, 0.0)
    bend = np.where(np.isfinite(bend), bend, 0.0)
    ts, bs = float(turn.sum()), float(bend.sum())
    return (j, turn / ts if ts > 0 else np.zeros(len(j)), bend / bs if bs > 0 else np.zeros(len(j)))


def strain(planner, side: str, hid: str) -> float:
    """0..1: how much the trunk's impact pose of ``side`` on ``hid`` strains the arm (a
    nearly straight elbow, or the upper arm raised toward the horizontal)."""
    rig = planner.rig
    _, ang, _ = planner.impact(side, hid)
    full = rig.seated.copy()
    full[rig.arms[side].chain.joints] = ang
    p = SIDE_PREFIX[side]
    sk = rig.skel
    pos, _ = rig.forward(full)
    sh, el = pos[sk.index(f"{p}_shoulder")], pos[sk.index(f"{p}_elbow")]
    u = (el - sh) / max(float(np.linalg.norm(el - sh)), 1e-9)
    raised = math.acos(max(-1.0, min(1.0, -float(u[1]))))
    flex = abs(float(full[sk.index(f"{p}_elbow"), 0]))
    return max(min(max((FLEX_OK - flex) / FLEX_OK, 0.0), 1.0),
               min(max((raised - RAISE_OK) / RAISE_SPAN, 0.0), 1.0))


def plan_torso(planner, strokes, length: float) -> TorsoTrack:
    """The torso track for the hand strokes of ``strokes`` (see the module docstring)."""
    rig = planner.rig
    joints, ys, ls = spine_joints(rig)
    hand = [s for s in strokes if s.limb in ("RH", "LH") and s.hitpoint in planner.points]
    still = TorsoTrack(np.array([0.0]), np.zeros(1), np.zeros(1), joints, ys, ls)
    if not len(joints) or not (ys.any() or ls.any()) or not hand:
        return still
    goals = {key: _goal(planner, still, *key)
             for key in dict.fromkeys((s.limb, s.hitpoint) for s in hand)}
    if not any(g != (0.0, 0.0) for g in goals.values()):
        return still
    # Per hand, its strokes' goals in time order; at a time it does not strike, a hand in
    # a passage of strokes that all want the same turn (a ride pattern) holds it.
    per = {h: [(s.time, goals[(h, s.hitpoint)]) for s in hand if s.limb == h]
           for h in ("RH", "LH")}

    def share(h: str, t: float) -> tuple[float, float]:
        seq = per[h]
        i = int(np.searchsorted([x[0] for x in seq], t - 1e-6))
        if i < len(seq) and abs(seq[i][0] - t) < 1e-6:
            return seq[i][1]
        before = seq[i - 1] if i > 0 else None
        after = seq[i] if i < len(seq) else None
        if before and after and before[1] == after[1] and after[0] - before[0] <= PASSAGE:
            return before[1]
        return (0.0, 0.0)

    times = sorted({float(s.time) for s in hand})
    keys: dict[float, tuple[float, float]] = {}
    for t in times:
        a, b = share("RH", t), share("LH", t)
        keys[t] = (quantize(max(-YAW_MAX, min(YAW_MAX, a[0] + b[0]))), max(a[1], b[1]))
    # Turn in over RAMP before the first stroke of a turned run (ahead of the hands'
    # targets) and back out over RAMP after its last; where another stroke is nearer, the
    # turn runs from it (played upright: turning it too put the other arm into the snare
    # on the waltz at 200 BPM).
    for n, t in enumerate(times):
        if keys[t] == (0.0, 0.0):
            continue
        if n == 0 or (keys[times[n - 1]] == (0.0, 0.0) and times[n - 1] < t - LEAD - RAMP):
            keys.setdefault(t - LEAD - RAMP, (0.0, 0.0))
            keys.setdefault(t - LEAD, keys[t])
        if n + 1 == len(times) or (keys[times[n + 1]] == (0.0, 0.0)
                                   and times[n + 1] > t + HOLD + RAMP):
            keys.setdefault(t + HOLD, keys[t])
            keys.setdefault(t + HOLD + RAMP, (0.0, 0.0))
    kt = np.array(sorted(keys))
    yaw = _slope_limited(kt, np.array([keys[t][0] for t in kt]))
    lean = _slope_limited(kt, np.array([keys[t][1] for t in kt]))
    kt, yaw, lean = _upright_between(kt, yaw, lean)
    return TorsoTrack(kt, yaw, lean, joints, ys, ls)


def _upright_between(times: np.ndarray, yaw: np.ndarray, lean: np.ndarray):
    """An upright key where the turn goes from one side to the other between two keys (the
    floor tom, then a crash on the left): the passages either side are then separate
    (``runs``), each kept or dropped on its own, and the arms are as planned upright as
    the trunk passes through."""
    t_out, y_out, l_out = [float(times[0])], [float(yaw[0])], [float(lean[0])]
    for n in range(1, len(times)):
        y0, y1 = float(yaw[n - 1]), float(yaw[n])
        if y0 * y1 < 0.0 and lean[n - 1] == 0.0 and lean[n] == 0.0:
            t0, t1 = float(times[n - 1]), float(times[n])
            t_out.append(t0 + (t1 - t0) * abs(y0) / (abs(y0) + abs(y1)))
            y_out.append(0.0)
            l_out.append(0.0)
        t_out.append(float(times[n]))
        y_out.append(y1)
        l_out.append(float(lean[n]))
    return np.array(t_out), np.array(y_out), np.array(l_out)


def _slope_limited(times: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Key values changed so the trunk never turns faster than TURN_SPEED between keys:
    of two keys too far apart, the one turned less is turned more (a stroke next to a
    turned one is played partly turned, not the turned one less), on the STEP grid."""
    v = v.copy()
    for _ in range(3):
        for order in (range(1, len(v)), range(len(v) - 1, 0, -1)):
            for n in order:
                allowed = TURN_SPEED * float(times[n] - times[n - 1])
                d = float(v[n] - v[n - 1])
                if abs(d) <= allowed + 1e-12:
                    continue
                if abs(v[n]) < abs(v[n - 1]):
                    v[n] = _toward(v[n - 1], v[n - 1] + math.copysign(allowed, d))
                else:
                    v[n - 1] = _toward(v[n], v[n] - math.copysign(allowed, d))
    # Where keys pull both ways (the floor tom turned right just before a crash turned
    # left), the above cannot settle: a last pass from the end brings each key within
    # reach of the next, so the trunk never turns faster than TURN_SPEED.
    for n in range(len(v) - 1, 0, -1):
        allowed = TURN_SPEED * float(times[n] - times[n - 1])
        d = float(v[n] - v[n - 1])
        if abs(d) > allowed + 1e-12:
            v[n - 1] = _toward(v[n], v[n] - math.copysign(allowed, d))
    return v


def _toward(big: float, want: float) -> float:
    """``want`` on the STEP grid, rounded toward ``big`` (so the slope stays within)."""
    q = want / STEP
    q = math.ceil(q - 1e-9) if big > want else math.floor(q + 1e-9)
    return q * STEP


def _goal(planner, still: TorsoTrack, side: str, hid: str) -> tuple[float, float]:
    """(yaw, lean) of the trunk for ``side`` striking ``hid``: toward it by a share of its
    azimuth where the upright trunk strains the arm, and only as far as that eases the
    strain (the turned trunk's own impact pose measured the same way); (0, 0) where it
    does not."""
    rig = planner.rig
    need = strain(planner, side, hid)
    pos, _ = rig.forward(rig.seated)
    p = planner.points[hid]
    d = p - pos[still.joints[0]]
    az = math.atan2(float(d[0]), float(d[2]))
    if need < NEED_MIN:
        return _natural_goal(planner, still, side, hid, az, need)
    sh = planner.shoulder(side)
    low = min(max((float(sh[1]) - float(p[1])) / LOW, 0.0), 1.0)
    full = (need * max(-YAW_MAX, min(YAW_MAX, YAW_SHARE * az)), need * LEAN_MAX * low)
    best, best_cost = (0.0, 0.0), need
    for f in (1.0, 0.5):
        q = (quantize(full[0] * f), quantize(full[1] * f))
        if q == (0.0, 0.0):
            continue
        tp = turned_planner(planner, still, *q)
        if tp.impact(side, hid)[2] > max(REACH_MISS, planner.impact(side, hid)[2]):
            continue  # the turned trunk does not reach it as well
        if _impact_depth(tp, side, hid) > _impact_depth(planner, side, hid) + 1e-3:
            continue  # ... or puts the arm into the body or the kit
        cost = strain(tp, side, hid) + TURN_COST * (abs(q[0]) + abs(q[1]))
        if cost < best_cost - EASE_MIN:
            best, best_cost = q, cost
    return best


def _natural_goal(planner, still: TorsoTrack, side: str, hid: str, az: float,
                  need: float) -> tuple[float, float]:
    """The small turn toward a drum that the arm reaches without clear strain: its share
    of the azimuth beyond NATURAL_FREE (a drum off to the side) or, where that leaves the
    arm straighter (a crash at the end of the reach), the most the natural turn allows;
    and where the upright impact pose itself goes into the kit (a hi-hat lowered beside
    the snare), the smallest turn toward it that halves that (CLEAR_TURNS). (0, 0) where
    none strains the arm no more, reaches as well and goes no deeper."""
    from drumtutor.core.motion.arms import CYMBALS

    want = min(NATURAL_MAX, NATURAL_SHARE * max(abs(az) - NATURAL_FREE, 0.0))
    share, most = quantize(math.copysign(want, az)), quantize(math.copysign(NATURAL_MAX, az))
    depth0 = _impact_depth(planner, side, hid)
    # (yaw, the strain it may leave, the depth it may leave)
    tries = []
    if share:
        tries.append((share, need + NATURAL_SLACK, depth0 + 1e-3))
    if want and most != share:
        tries.append((most, need - EASE_MIN, depth0 + 1e-3))
    rimshot = planner.kinds[hid] == "shoulder" and planner.refs[hid].part.role not in CYMBALS
    if depth0 > CLEAR_DEPTH and not rimshot:  # (a rimshot's stick lies on its own rim)
        tries += [(math.copysign(y, az or 1.0), need + NATURAL_SLACK, 0.5 * depth0)
                  for y in CLEAR_TURNS]
    best, best_cost = (0.0, 0.0), math.inf
    for yaw, strain_ok, depth_ok in tries:
        tp = turned_planner(planner, still, yaw, 0.0)
        if tp.impact(side, hid)[2] > max(REACH_MISS, planner.impact(side, hid)[2]):
            continue
        depth = _impact_depth(tp, side, hid)
        if depth > depth_ok:
            continue
        s = strain(tp, side, hid)
        if s > strain_ok:
            continue
        cost = s + TURN_COST * abs(yaw) + DEPTH_COST * max(depth, 0.0)
        if cost < best_cost:
            best, best_cost = (yaw, 0.0), cost
    return best


def runs(track: TorsoTrack) -> list[tuple[float, float]]:
    """The passages where the trunk is turned or leant: (start, end) from the upright key
    before to the upright key after (the arms are as planned upright at both ends)."""
    moving = (np.abs(track.yaw) > 0.0) | (np.abs(track.lean) > 0.0)
    out, n = [], 0
    while n < len(moving):
        if not moving[n]:
            n += 1
            continue
        m = n
        while m + 1 < len(moving) and moving[m + 1]:
            m += 1
        t0 = float(track.times[n - 1]) if n > 0 else float(track.times[n])
        t1 = float(track.times[m + 1]) if m + 1 < len(moving) else float(track.times[m])
        out.append((t0, t1))
        n = m + 1
    return out


def scaled(track: TorsoTrack, passages: list[tuple[float, float]],
           factors: list[float]) -> TorsoTrack:
    """``track`` with the turn and lean of each passage (of ``runs``) scaled by its factor,
    on the STEP grid (0: upright through it)."""
    yaw, lean = track.yaw.copy(), track.lean.copy()
    for (t0, t1), f in zip(passages, factors):
        inside = (track.times > t0) & (track.times < t1)
        yaw[inside] = [quantize(v * f) for v in yaw[inside]]
        lean[inside] = [quantize(v * f) for v in lean[inside]]
    return replace(track, yaw=yaw, lean=lean)


def _impact_depth(planner, side: str, hid: str) -> float:
    """How deep (m) the impact pose's arm and stick go into the body or the kit."""
    from drumtutor.core.motion.rig import tip_to_contact

    _, ang, _ = planner.impact(side, hid)
    full = planner.rig.seated.copy()
    full[planner.rig.arms[side].chain.joints] = ang
    trim = tip_to_contact(planner.kinds[hid], planner.refs[hid].part.role)
    return float(planner.depth(side, full[None], hid, trim)[0])


def quantize(a: float) -> float:
    return round(a / STEP) * STEP


def turned_planner(planner, track: TorsoTrack, yaw: float, lean: float):
    """An ArmPlanner for the same kit whose seated trunk is turned by ``yaw`` and leant
    by ``lean``: every key it solves starts from the turned shoulders."""
    from drumtutor.core.ik import FrameSolver
    from drumtutor.core.motion.arms import ArmPlanner

    cache = planner.__dict__.setdefault("_turned_planners", {})
    if (yaw, lean) in cache:
        return cache[(yaw, lean)]
    rig = planner.rig
    base = _turned(rig, rig.seated[None].copy(), track.joints, track.yaw_share,
                   track.lean_share, [yaw], [lean])[0]
    arms = {side: replace(arm, solver=FrameSolver(rig.skel, [arm.chain], [arm.axis],
                                                  [DIRECTION_WEIGHT], root=rig.root,
                                                  rest=base))
            for side, arm in rig.arms.items()}
    turned = replace(rig, seated=base, arms=arms, _solvers={})
    # Same zero-pose geometry: share what does not depend on the trunk.
    turned._solvers["zero_dirs"] = rig._zero_dirs()
    out = ArmPlanner(turned, planner.kit)
    out._collide = planner.collision()
    cache[(yaw, lean)] = out
    return out


def resolve_arms(planner, arms: dict, track: TorsoTrack, keep_planners: bool = False) -> int:
    """Re-solve every key of ``arms`` (side -> drumtutor.core.motion.arms.ArmTrack) where the trunk
    is turned or leant, with a planner whose trunk is turned as at that key (on the STEP
    grid): a stroke's impact and air keys as the planner makes them (its search of stick
    directions, the elbow hanging from the turned shoulder, the collision costs; an air
    key with the arguments the repairs left it), rest and via keys to the same stick tip
    and direction as planned and repaired upright. Returns the keys re-solved."""
    rig = planner.rig
    if not len(track.joints):
        return 0
    changed = 0
    _pin_upright_edges(arms, track)
    for side, tr in arms.items():
        yaw, lean = track.at(tr.times)
        qy = np.array([quantize(v) for v in yaw])
        ql = np.array([quantize(v) for v in lean])
        impacts = {t: hid for t, _, hid in tr.impacts}
        chain = rig.arms[side].chain.joints
        for k in range(len(tr.times)):
            if qy[k] == 0.0 and ql[k] == 0.0:
                continue
            tp = turned_planner(planner, track, float(qy[k]), float(ql[k]))
            t = float(tr.times[k])
            if t in impacts:
                tr.angles[k] = tp.impact(side, impacts[t])[1]
            elif k in tr.air:
                hid, h, back, cock, spread = tr.air[k]
                tr.angles[k] = tp.above(side, hid, h, back, cock, spread)
            else:
                # Rest and via keys: where they were made clear (the repairs run upright),
                # the stick's tip and direction kept in the kit's frame.
                full = rig.seated.copy()
                full[chain] = tr.angles[k]
                butt, tip = rig.stick(full, side)
                d = (tip - butt) / np.linalg.norm(tip - butt)
                elbow = tp.rig.elbow_goal(side, tip, d)
                # From the key's own arm (turned trunk): the solve stays on its branch
                # (from rest, a via next to an edge stroke flipped the wrist over).
                seed = tp.rig.seated.copy()
                seed[chain] = tr.angles[k]
                tr.angles[k] = tp.rig.solve_arm(side, tip, d, pose=seed, weight=AIR_WEIGHT,
                                                elbow=elbow)[0]
            changed += 1
    # The turned planners are for building only (a performance kept on disk holds its
    # planner: drumtutor.core.motion.cached); ``keep_planners``: the caller solves again and drops
    # them itself.
    if not keep_planners:
        planner.__dict__.pop("_turned_planners", None)
    return changed


def _pin_upright_edges(arms: dict, track: TorsoTrack) -> None:
    """Where the trunk starts or ends a turn, a key on each arm's track as it was planned
    (upright): outside the turn the hands' paths stay those the repairs made clear, inside
    it they follow keys solved for the turned trunk."""
    from drumtutor.core.motion.arms import EASE_SMOOTH

    moving = (np.abs(track.yaw) > 0.0) | (np.abs(track.lean) > 0.0)
    edges = [float(track.times[n]) for n in range(len(track.times)) if not moving[n] and (
        (n > 0 and moving[n - 1]) or (n + 1 < len(track.times) and moving[n + 1]))]
    for tr in arms.values():
        for t in edges:
            k = int(np.searchsorted(tr.times, t, side="right")) - 1
            if k < 0 or k + 1 >= len(tr.times) or min(t - tr.times[k], tr.times[k + 1] - t) < PIN_GAP:
                continue
            ang = tr.sample(np.array([t]))[0]
            tr.times = np.insert(tr.times, k + 1, t)
            tr.angles = np.insert(tr.angles, k + 1, ang, axis=0)
            tr.ease = np.insert(tr.ease, k, EASE_SMOOTH)
            tr.air = {(i if i <= k else i + 1): v for i, v in tr.air.items()}
