"""Arm motion: stroke paths as key poses solved by IK, interpolated in joint space.

For each hand's strokes (SPEC §7) we place keys: *up* above the target before the
downstroke (higher for louder strokes), *impact* with the stick on the hitpoint at the
stroke's exact time, *rebound* up and back toward the drummer, and *rest* when the hand has
been idle for a bar (reached over half a bar). Each key pose is solved by IK **from rest**
(SPEC §9), so the same key always gives the same pose and poses are cached per kit; between
keys the joint angles are eased (accelerating into the head, decelerating out of it), which
makes the stick tip travel in arcs, never leaves the joint limits (every in-between angle
lies between two in-limit keys) and lands exactly on the hitpoint at the impact time.

Measured against per-frame IK (warm start and from rest) in bench/bench_motion.py: the key
poses give the same impact accuracy at a fraction of the cost, and no frame-to-frame
flips, because the solver is never asked to follow the tip through the rebound.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from core.kit.model import Kit
from core.motion.rig import SHOULDER_TO_TIP_CONTACT, SIDE_PREFIX, DrummerRig
from core.timeline import Stroke

TIP_ANGLE = (8.0, 28.0)  # degrees between stick and head for tip strokes (SPEC: 5..30)
# Edge strokes come from above too (docs/decisions/0009): on a cymbal the shaft crosses
# the edge with the tip past it, outside the cymbal; on a drum's rim it is a rimshot, the
# shaft on the rim and the tip on the head at once.
SHOULDER_ANGLE = (8.0, 24.0)
AZIMUTHS = (0.0, -20.0, 20.0, -40.0, 40.0, -60.0, 60.0)  # degrees around the reach line
EDGE_TURNS = (0.0, 15.0, 30.0, 45.0, 60.0)  # cymbal edge: from the tangent toward outward
HAND_CLEAR = 0.06  # m: the wrist this far above the struck surface (or more) costs nothing
HAND_WEIGHT = 30.0
HANG_WEIGHT = 2.0  # cost per metre of elbow away from where it hangs at ease
CYMBALS = ("crash", "ride", "hihat", "splash", "china")
EASE_SMOOTH, EASE_IN, EASE_OUT = 0, 1, 2
AIR_DIRECTION_WEIGHT = 0.04
ELBOW_WEIGHT = 20.0  # cost per metre of elbow above the hitpoint
FLARE_WEIGHT = 10.0  # cost per metre of elbow out past FLARE_FREE (a chicken wing)
FLARE_FREE = 0.12
SIDE_WEIGHT = 10.0  # cost per metre of the hand short of OWN_SIDE on its own side
OWN_SIDE = 0.07  # m: the wrist this far to its own side of the hitpoint (or more)
MAX_SPREAD = 3.0  # clearance may push an air key at most this many SPREADs aside
SPREAD = 0.05  # m: above a drum, each stick tip keeps to its own side of the hitpoint
REST_HEIGHT = 0.06  # m: the stick tip over the hand's home drum at rest
MAX_DOWN = 0.22  # s: the longest downstroke
MAX_REBOUND = 0.12  # s: the longest rebound
TRAVEL_SPEED = 3.0  # m/s: the tip's average speed on a move between drums, at most


def stroke_height(velocity: int) -> float:
    """Stick-tip height above the head before a stroke: taps low, accents from high."""
    v = min(max(velocity, 1), 128) / 128.0
    return 0.035 + 0.23 * v ** 1.4


@dataclass(frozen=True)
class Contact:
    """Where and how the stick meets a hitpoint."""

    point: np.ndarray  # the hitpoint (kit frame)
    normal: np.ndarray  # the head's / cymbal's surface normal
    direction: np.ndarray  # stick butt -> tip at impact
    tip: np.ndarray  # where the tip is at impact (beyond the point for shoulder strokes)
    angle_deg: float  # stick to the head plane (+ from above)


def _rotate(v: np.ndarray, axis: np.ndarray, ang: float) -> np.ndarray:
    axis = axis / np.linalg.norm(axis)
    return (v * math.cos(ang) + np.cross(axis, v) * math.sin(ang)
            + axis * float(axis @ v) * (1 - math.cos(ang)))


def stick_angle_deg(direction: np.ndarray, normal: np.ndarray) -> float:
    """Angle between the stick and the head plane; positive when the tip points into it."""
    d = direction / np.linalg.norm(direction)
    return math.degrees(math.asin(max(-1.0, min(1.0, -float(d @ normal)))))


@dataclass
class ArmPlanner:
    """Solves and caches the key poses of one rig at one kit."""

    rig: DrummerRig
    kit: Kit
    _impact: dict = field(default_factory=dict)
    _keys: dict = field(default_factory=dict)
    solves: int = 0

    def __post_init__(self) -> None:
        m = self.kit.world_matrices()
        refs = {r.id: r for r in self.kit.hitpoints()}
        self.points = {h: self.kit.hitpoint_world(h, m) for h in refs}
        self.normals = {h: self.kit.hitpoint_normal(h, m) for h in refs}
        self.kinds = {h: r.hitpoint.kind for h, r in refs.items()}
        self.refs = refs

    def shoulder(self, side: str) -> np.ndarray:
        return self.rig.joint_world(self.rig.seated, f"{SIDE_PREFIX[side]}_shoulder")

    def _edge(self, hid: str) -> tuple[str, np.ndarray, float]:
        """(what the hitpoint's part is: "cymbal"/"drum", its centre, radius) for edges."""
        ref = self.refs[hid]
        part = ref.part
        m = self.kit.world_matrices()[part.id]
        return ("cymbal" if part.role in CYMBALS else "drum"), m[:3, 3].copy(), part.diameter / 2

    def _candidates(self, side: str, hid: str):
        """Stick directions (and the tip place) to try for a stroke on ``hid``, most
        natural first: (direction, tip, elevation, azimuth cost)."""
        p, n = self.points[hid], self.normals[hid]
        own_sign = 1.0 if side == "LH" else -1.0
        if self.kinds[hid] != "shoulder":
            a0 = p - self.shoulder(side)
            a0 = a0 - n * float(a0 @ n)
            a0 /= np.linalg.norm(a0)
            lo, hi = TIP_ANGLE
            for az in AZIMUTHS:
                # Azimuths count toward the hand's own side (+X is the drummer's left), so a
                # mirrored kit gets the mirrored search and the mirrored pose.
                a = _rotate(a0, n, math.radians(az * own_sign))
                for f in (0.3, 0.6, 0.0, 1.0):
                    el = lo + (hi - lo) * f
                    th = math.radians(el)
                    yield math.cos(th) * a - math.sin(th) * n, p, el, 0.01 * abs(az)
            return
        what, centre, radius = self._edge(hid)
        radial = p - centre
        radial -= n * float(radial @ n)
        radial /= max(np.linalg.norm(radial), 1e-9)
        if what == "drum":
            # Rimshot: the stick across the rim toward the centre, the tip on the head.
            rim_h = float((p - centre) @ n)
            el = math.degrees(math.asin(min(0.5, max(rim_h, 0.004) / SHOULDER_TO_TIP_CONTACT)))
            for az in (0.0, -15.0, 15.0, -30.0, 30.0):
                a = _rotate(-radial, n, math.radians(az * own_sign))
                th = math.radians(el)
                d = math.cos(th) * a - math.sin(th) * n
                yield d, p + d * SHOULDER_TO_TIP_CONTACT, el, 0.01 * abs(az)
            return
        # Cymbal edge: the shaft meets the edge with the stick running from the tangent to
        # straight out, the tip beyond the edge; the hand is where it is for the bow.
        tangent = np.cross(n, radial)
        if float(tangent @ (p - self.shoulder(side))) < 0:
            tangent = -tangent
        lo, hi = SHOULDER_ANGLE
        for sign in (1.0, -1.0):
            t = tangent * sign
            for turn in EDGE_TURNS:
                a = math.cos(math.radians(turn)) * t + math.sin(math.radians(turn)) * radial
                for f in (0.4, 0.0, 0.8):
                    el = lo + (hi - lo) * f
                    th = math.radians(el)
                    d = math.cos(th) * a - math.sin(th) * n
                    tip = p + d * SHOULDER_TO_TIP_CONTACT
                    yield d, tip, el, 0.005 * turn + (0.3 if sign < 0 else 0.0)

    def impact(self, side: str, hid: str) -> tuple[Contact, np.ndarray, float]:
        """The impact pose of ``side`` on ``hid``: (contact, chain angles, position error).
        Tries stick directions and keeps the most natural one that reaches: on target,
        stick at its angle, elbow hanging near the side, hand above the surface, forearm
        along the drum, each stick on its own side of the drum."""
        key = (side, hid)
        if key in self._impact:
            return self._impact[key]
        p, n = self.points[hid], self.normals[hid]
        shoulder_stroke = self.kinds[hid] == "shoulder"
        pre = SIDE_PREFIX[side]
        sk = self.rig.skel
        elbow_j, wrist_j, shoulder_j = (sk.index(f"{pre}_{j}") for j in ("elbow", "wrist", "shoulder"))
        lo_ok, hi_ok = sorted(SHOULDER_ANGLE if shoulder_stroke else TIP_ANGLE)
        hang = self.rig.elbow_hang(side)
        best = None
        for d, tip, el, extra in self._candidates(side, hid):
            elbow = self.rig.elbow_goal(side, tip, d)
            ang, pe, ae = self.rig.solve_arm(side, tip, d, elbow=elbow)
            self.solves += 1
            full = self._full(side, ang)
            pos, _ = self.rig.forward(full)
            butt, tip_now = self.rig.stick(full, side)
            got = stick_angle_deg(tip_now - butt, n)
            if shoulder_stroke:  # what touches is the shoulder, where the stick ends up
                d_now = (tip_now - butt) / np.linalg.norm(tip_now - butt)
                pe = float(np.linalg.norm(tip_now - d_now * SHOULDER_TO_TIP_CONTACT - p))
            else:
                pe = float(np.linalg.norm(tip_now - p))
            outside = max(0.0, lo_ok - 1.0 - got, got - hi_ok - 1.0)  # SPEC: 5..30
            wrist = pos[wrist_j]
            own = (wrist[0] - p[0]) * (1.0 if side == "LH" else -1.0)
            above = float((wrist - p) @ n)
            fore = wrist - pos[elbow_j]
            fore /= max(np.linalg.norm(fore), 1e-9)
            flare = (pos[elbow_j][0] - pos[shoulder_j][0]) * (1.0 if side == "LH" else -1.0)
            cost = (200.0 * pe + 5.0 * ae + extra + 10.0 * outside
                    + HANG_WEIGHT * float(np.linalg.norm(pos[elbow_j] - hang))
                    + HAND_WEIGHT * max(0.0, HAND_CLEAR - above)
                    + 0.5 * max(0.0, abs(float(fore @ n)) - 0.35)
                    + SIDE_WEIGHT * max(0.0, OWN_SIDE - own)
                    + FLARE_WEIGHT * max(0.0, flare - FLARE_FREE))
            if best is None or cost < best[0]:
                best = (cost, Contact(p, n, d, tip, el), ang, pe)
        self._impact[key] = (best[1], best[2], best[3])
        return self._impact[key]

    def reach(self, tolerance: float = 0.005) -> dict[tuple[str, str], bool]:
        """Which hand reaches which stick hitpoint (within ``tolerance`` m)."""
        return {(side, h): self.impact(side, h)[2] <= tolerance
                for h, k in self.kinds.items() if k in ("tip", "shoulder")
                for side in ("RH", "LH")}

    def _full(self, side: str, chain_angles: np.ndarray) -> np.ndarray:
        full = self.rig.seated.copy()
        full[self.rig.arms[side].chain.joints] = chain_angles
        return full

    def above(self, side: str, hid: str, height: float, back: float, cock: float,
              spread: float = 1.0) -> np.ndarray:
        """A key pose with the tip ``height`` above the hitpoint and ``back`` toward the
        drummer, ``spread`` × SPREAD to the hand's own side, the stick cocked up by
        ``cock`` radians from its impact direction."""
        hq, bq, cq, sq = round(height, 2), round(back, 2), round(cock, 2), round(spread, 1)
        key = (side, hid, hq, bq, cq, sq)
        if key in self._keys:
            return self._keys[key]
        contact, _, _ = self.impact(side, hid)
        d = contact.direction
        side_axis = np.cross(d, contact.normal)
        if np.linalg.norm(side_axis) < 1e-6:
            side_axis = np.array([1.0, 0.0, 0.0])
        d_up = _rotate(d, side_axis, cq)
        flat = d - contact.normal * float(d @ contact.normal)
        flat /= max(np.linalg.norm(flat), 1e-9)
        own = np.array([-SPREAD if side == "RH" else SPREAD, 0.0, 0.0]) * sq
        target = contact.tip + contact.normal * hq - flat * bq + own
        # In the air the tip's place matters; the stick's exact angle hardly does. The
        # elbow follows the same rule as at impact, so a stroke is wrist and forearm.
        elbow = self.rig.elbow_goal(side, target, d_up)
        ang, _, _ = self.rig.solve_arm(side, target, d_up, weight=AIR_DIRECTION_WEIGHT,
                                       elbow=elbow)
        self.solves += 1
        self._keys[key] = ang
        return ang

    def rest(self, side: str, home: str | None = None) -> np.ndarray:
        """The rest pose: with ``home`` (the hand's usual drum), the stick low over it
        (SPEC §7's ready position: sticks over the snare and the hi-hat); else the seated
        rest of the rig, elbows at the sides."""
        if home is None or home not in self.points:
            return self.rig.seated[self.rig.arms[side].chain.joints].copy()
        return self.above(side, home, REST_HEIGHT, 0.04, math.radians(8.0))


@dataclass
class ArmTrack:
    """Key poses of one arm over time; ``sample`` eases between them."""

    side: str
    joints: np.ndarray  # chain joint indices into the skeleton
    times: np.ndarray  # (K,)
    angles: np.ndarray  # (K, n, 3)
    ease: np.ndarray  # (K - 1,) how to go from key k to k + 1
    impacts: list[tuple[float, int, str]]  # (time, stroke index, hitpoint)
    air: dict[int, list] = field(default_factory=dict)  # key index -> above() arguments

    def resolve_air(self, planner: ArmPlanner, k: int, spread: float, lower: float) -> bool:
        """Re-solve air key ``k`` further to the hand's own side and lower (clearance);
        False when it is not an air key or is already as far as it goes."""
        args = self.air.get(k)
        if args is None or args[4] >= MAX_SPREAD:
            return False
        hid, h, back, cock, sp = args
        args[:] = [hid, h * lower, back, cock, min(MAX_SPREAD, sp * spread)]
        self.angles[k] = planner.above(self.side, hid, args[1], back, cock, args[4])
        return True

    def sample(self, t: np.ndarray) -> np.ndarray:
        """Chain angles at times ``t`` (F,) -> (F, n, 3)."""
        t = np.atleast_1d(np.asarray(t, float))
        if len(self.times) == 1:
            return np.repeat(self.angles[:1], len(t), axis=0)
        k = np.clip(np.searchsorted(self.times, t, side="right") - 1, 0, len(self.times) - 2)
        t0, t1 = self.times[k], self.times[k + 1]
        u = np.clip((t - t0) / np.maximum(t1 - t0, 1e-12), 0.0, 1.0)
        e = self.ease[k]
        w = np.where(e == EASE_IN, u * u, np.where(e == EASE_OUT, u * (2.0 - u),
                                                    u * u * (3.0 - 2.0 * u)))
        a0, a1 = self.angles[k], self.angles[k + 1]
        return a0 + (a1 - a0) * w[:, None, None]


def build_arm_track(planner: ArmPlanner, side: str, strokes: list[tuple[int, Stroke]],
                    tempo: float, bar: float, length: float) -> ArmTrack:
    """Keys for one hand. ``strokes``: (index in the song's stroke list, stroke), in time
    order, all for this hand."""
    step32 = 60.0 / tempo / 8.0
    keys: list[tuple[float, np.ndarray, int]] = []  # (time, angles, ease INTO this key)
    tips = [s.hitpoint for _, s in strokes if planner.kinds.get(s.hitpoint) == "tip"]
    home = max(set(tips), key=tips.count) if tips else None
    rest = planner.rest(side, home)
    impacts = []

    air: dict[int, list] = {}

    def add(t, ang, ease, air_args=None):
        if keys and t <= keys[-1][0] + 1e-9:
            t = keys[-1][0] + 1e-6
        if air_args is not None:
            air[len(keys)] = list(air_args) + [1.0]
        keys.append((t, ang, ease))

    add(min(0.0, strokes[0][1].time - bar) if strokes else 0.0, rest, EASE_SMOOTH)
    at_rest = True

    def approach(n: int) -> tuple[float, float]:
        """(downstroke duration, tip height) of stroke ``n``."""
        s = strokes[n][1]
        gap = s.time - strokes[n - 1][1].time if n > 0 else math.inf
        # The approach shortens when strokes are close: a 1/16 at most, 45 % of the gap,
        # and never longer than a drummer's downstroke (a slow song is not played in
        # slow motion: the time left goes to the move from the last drum).
        down = min(2.0 * step32, 0.45 * gap, MAX_DOWN)
        # The tip cannot fall faster than about 3.5 m/s on average.
        return down, min(stroke_height(s.velocity), 3.5 * down)

    def tip_of(ang):
        full = planner.rig.seated.copy()
        full[planner.rig.arms[side].chain.joints] = ang
        return planner.rig.stick(full, side)[1]

    for n, (idx, s) in enumerate(strokes):
        down, h = approach(n)
        if at_rest:  # leave the rest pose a quarter note (at most 0.6 s) before the upswing
            add(max(keys[-1][0], s.time - down - min(bar / 4.0, 0.6)), rest, EASE_SMOOTH)
        cock = math.radians(10.0 + 30.0 * min(s.velocity, 128) / 128.0)
        up = planner.above(side, s.hitpoint, h, 0.02, cock)
        if n > 0 and strokes[n - 1][1].hitpoint != s.hitpoint and not at_rest:
            # A move between drums: when the rebound leaves too little time to travel at a
            # drummer's pace, the hand goes straight from the last impact to this upswing.
            t_prev, a_prev = keys[-1][0], keys[-1][1]
            dist = float(np.linalg.norm(tip_of(up) - tip_of(a_prev)))
            if dist / max(s.time - down - t_prev, 1e-3) > TRAVEL_SPEED and len(keys) >= 2 \
                    and (len(keys) - 1) in air:
                del air[len(keys) - 1]
                keys.pop()
        add(s.time - down, up, EASE_SMOOTH, (s.hitpoint, h, 0.02, cock))
        _, impact_angles, _ = planner.impact(side, s.hitpoint)
        add(s.time, impact_angles, EASE_IN)
        impacts.append((s.time, idx, s.hitpoint))
        gap_next = strokes[n + 1][1].time - s.time if n + 1 < len(strokes) else math.inf
        rebound = min(step32, 0.3 * gap_next, MAX_REBOUND)
        add(s.time + rebound, planner.above(side, s.hitpoint, 0.6 * h, 0.06, 0.6 * cock),
            EASE_OUT, (s.hitpoint, 0.6 * h, 0.06, 0.6 * cock))
        # Idle for a bar: back to rest over half a bar, if that is over before the next
        # stroke has to start from there. Away from its home drum (a crash, a ride far
        # out) the hand does not wait there: it comes back as soon as the stroke is done.
        next_leave = math.inf
        if n + 1 < len(strokes):
            nd, _ = approach(n + 1)
            next_leave = strokes[n + 1][1].time - nd - min(bar / 4.0, 0.6)
        away = home is not None and s.hitpoint != home
        back_in = min(bar / 2.0, 0.6) if away else 1.5 * bar
        at_rest = s.time + rebound + back_in <= next_leave and (
            away or s.time + 1.5 * bar <= next_leave)
        if at_rest:
            if away:
                add(s.time + rebound + back_in, rest, EASE_SMOOTH)
            else:
                add(s.time + bar, keys[-1][1], EASE_SMOOTH)
                add(s.time + 1.5 * bar, rest, EASE_SMOOTH)
    if keys[-1][0] < length:
        add(max(length, keys[-1][0] + 1e-3), keys[-1][1], EASE_SMOOTH)
    times = np.array([k[0] for k in keys])
    angles = np.stack([k[1] for k in keys])
    ease = np.array([k[2] for k in keys[1:]], dtype=np.int8)
    return ArmTrack(side, planner.rig.arms[side].chain.joints, times, angles, ease, impacts,
                    air)
