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

import bisect
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from drumtutor.core.base.vec3 import cross
from drumtutor.core.kit.model import Kit
from drumtutor.core.motion.rig import (
    RIMSHOT_TIP_TO_CONTACT,
    SHOULDER_TO_TIP_CONTACT,
    SIDE_PREFIX,
    DrummerRig,
    rim_error,
    tip_to_contact,
)
from drumtutor.core.timeline.strokes import Stroke

TIP_ANGLE = (8.0, 28.0)  # degrees between stick and head for tip strokes (SPEC: 5..30)
# Edge strokes come from above too (docs/decisions/0009): on a cymbal the shaft crosses
# the edge with the tip past it, outside the cymbal; on a drum's rim it is a rimshot, the
# shaft on the rim and the tip on the head at once.
SHOULDER_ANGLE = (8.0, 24.0)
# A rimshot's stick lies nearly flat: the rim stands about a centimetre over the head, and
# the tip is on the head RIMSHOT_TIP_TO_CONTACT inside it.
RIMSHOT_ANGLE = (3.0, 20.0)
AZIMUTHS = (0.0, -20.0, 20.0, -40.0, 40.0, -60.0, 60.0)  # degrees around the reach line
EDGE_TURNS = (0.0, 15.0, 30.0, 45.0, 60.0)  # cymbal edge: from the tangent toward outward
HAND_CLEAR = 0.06  # m: the wrist this far above the struck surface (or more) costs nothing
HAND_WEIGHT = 30.0
HANG_WEIGHT = 2.0  # cost per metre of elbow away from where it hangs at ease
CYMBALS = ("crash", "ride", "hihat", "splash", "china")
COLLIDE_WEIGHT = 60.0  # cost per metre of arm or stick inside the body or the kit
COLLIDE_FREE = 0.002  # m of penetration that costs nothing (the model's own slack)
COLLIDE_NEAR = 0.008  # m: clearance under this costs at COLLIDE_WEIGHT already ...
COLLIDE_DEEP = 300.0  # ... and penetration past COLLIDE_FREE at this much more per metre
PATH_SAMPLES = 9  # poses checked along a move between two keys (ends excluded)
PATH_FREE = 0.003  # m: a move this close to something needs no lift
EASE_SMOOTH, EASE_IN, EASE_OUT = 0, 1, 2
AIR_DIRECTION_WEIGHT = 0.04
ELBOW_WEIGHT = 20.0  # cost per metre of elbow above the hitpoint
FLARE_WEIGHT = 10.0  # cost per metre of elbow out past FLARE_FREE (a chicken wing)
FLARE_FREE = 0.12
SIDE_WEIGHT = 10.0  # cost per metre of the hand short of OWN_SIDE on its own side
OWN_SIDE = 0.07  # m: the wrist this far to its own side of the hitpoint (or more)
# A hand crossed over to a cymbal on the other side (the right hand on the hi-hat) plays
# over the other hand on the snare, at once on a backbeat: its impact keeps its arm and
# stick this far (m) clear of the other's impact on the snare, however low the cymbal.
CROSS_MARGIN = 0.04
CROSS_WEIGHT = 300.0
MAX_SPREAD = 3.0  # clearance may push an air key at most this many SPREADs aside
SPREAD = 0.05  # m: above a drum, each stick tip keeps to its own side of the hitpoint
REST_HEIGHT = 0.06  # m: the stick tip over the hand's home drum at rest
MAX_DOWN = 0.22  # s: the longest downstroke
MAX_REBOUND = 0.12  # s: the longest rebound
MIN_REBOUND_HEIGHT = 0.05  # m
TRAVEL_SPEED = 3.0  # m/s: the tip's average speed on a move between drums, at most
# m/s: the tip's peak speed on the eased move from a rebound to the next upswing, at most,
# as estimated on that move alone before the repairs: from the hi-hat's edge to its bow
# the wrist turns over, and a short move there swings the tip however near its two ends
# are. The estimate runs high (18 where check-motion measures under 15 at 40 BPM, where the
# rebound is needed to lift the stick off the cymbal; 44 at 96 BPM, measured 16.8).
PEAK_TRAVEL_SPEED = 25.0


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
    return (v * math.cos(ang) + cross(axis, v) * math.sin(ang)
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
    _collide: object = None
    memo: dict = field(default_factory=dict)  # repairs decided once (drumtutor.core.motion.clearance)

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
        what, centre, _radius = self._edge(hid)
        radial = p - centre
        radial -= n * float(radial @ n)
        radial /= max(np.linalg.norm(radial), 1e-9)
        if what == "drum":
            # Rimshot: the stick across the rim toward the centre, the tip on the head. The
            # shaft crosses the rim where the hand comes from (the hitpoint marks one place
            # on the rim: on the default kit, right of the middle, where the left hand
            # reached across its own belly for it), so the rim point turns round the drum
            # toward this hand's shoulder, and a little either way.
            rim_h = float((p - centre) @ n)
            r_rim = float(np.linalg.norm((p - centre) - n * rim_h))
            toward = self.shoulder(side) - centre
            toward -= n * float(toward @ n)
            toward /= max(np.linalg.norm(toward), 1e-9)
            el = math.degrees(math.asin(min(0.5, max(rim_h, 0.004) / RIMSHOT_TIP_TO_CONTACT)))
            th = math.radians(el)
            for turn in (0.0, -15.0, 15.0, -30.0, 30.0, -45.0, 45.0):
                radial_t = _rotate(toward, n, math.radians(turn * own_sign))
                rim = centre + radial_t * r_rim + n * rim_h
                d = math.cos(th) * -radial_t - math.sin(th) * n
                yield d, rim + d * RIMSHOT_TIP_TO_CONTACT, el, 0.005 * abs(turn)
            return
        # Cymbal edge: the shaft meets the edge with the stick running from the tangent to
        # straight out, the tip beyond the edge; the hand is where it is for the bow.
        tangent = cross(n, radial)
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

    def _under_crossed(self, side: str, hid: str) -> tuple[str, np.ndarray] | None:
        """When cymbal ``hid`` lies across the body from ``side`` (past the midline toward
        the other shoulder), the hand crosses over the other one on the snare: (the other
        side, its chain angles at impact on the snare); else None."""
        mid = 0.5 * float(self.shoulder("RH")[0] + self.shoulder("LH")[0])
        own_sign = 1.0 if side == "LH" else -1.0
        if (float(self.points[hid][0]) - mid) * own_sign > -0.10:
            return None
        snares = [h for h, r in self.refs.items() if r.part.role == "snare"
                  and self.kinds[h] == "tip"]
        if not snares:
            return None
        other = "LH" if side == "RH" else "RH"
        return other, self.impact(other, snares[0])[1]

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
        contact = tip_to_contact(self.kinds[hid], self.refs[hid].part.role)
        rimshot = shoulder_stroke and contact == RIMSHOT_TIP_TO_CONTACT
        rim_centre = self._edge(hid)[1] if rimshot else None
        pre = SIDE_PREFIX[side]
        sk = self.rig.skel
        elbow_j, wrist_j, shoulder_j = (sk.index(f"{pre}_{j}") for j in ("elbow", "wrist", "shoulder"))
        lo_ok, hi_ok = sorted(TIP_ANGLE if not shoulder_stroke else SHOULDER_ANGLE
                              if contact == SHOULDER_TO_TIP_CONTACT else RIMSHOT_ANGLE)
        hang = self.rig.elbow_hang(side)
        # Two sticks share a drum (each keeps to its side of it: a V, not an X); a cymbal
        # is one hand's, and that hand plays it from where it is.
        cymbal = self.refs[hid].part.role in CYMBALS
        found = []
        for d, tip, el, extra in self._candidates(side, hid):
            elbow = self.rig.elbow_goal(side, tip, d)
            ang, pe, ae = self.rig.solve_arm(side, tip, d, elbow=elbow)
            self.solves += 1
            if pe > 2e-4:  # the held shoulder fell short: finish with the whole arm free
                ang2, pe2, ae2 = self.rig.solve_arm(side, tip, d, pose=self._full(side, ang))
                self.solves += 1
                if pe2 < pe:
                    ang, pe, ae = ang2, pe2, ae2
            full = self._full(side, ang)
            pos, _ = self.rig.forward(full)
            butt, tip_now = self.rig.stick(full, side)
            got = stick_angle_deg(tip_now - butt, n)
            q = p  # where the stick meets the part
            if shoulder_stroke:  # what touches is the shoulder, where the stick ends up
                d_now = (tip_now - butt) / np.linalg.norm(tip_now - butt)
                touch = tip_now - d_now * contact
                if rimshot:  # anywhere along the rim
                    q = tip - d * contact
                    pe = rim_error(touch, rim_centre, n, p) + float(np.linalg.norm(touch - q))
                else:
                    pe = float(np.linalg.norm(touch - p))
            else:
                pe = float(np.linalg.norm(tip_now - p))
            outside = max(0.0, lo_ok - 1.0 - got, got - hi_ok - 1.0)  # SPEC: 5..30
            wrist = pos[wrist_j]
            own = (wrist[0] - q[0]) * (1.0 if side == "LH" else -1.0)
            above = float((wrist - q) @ n)
            fore = wrist - pos[elbow_j]
            fore /= max(np.linalg.norm(fore), 1e-9)
            flare = (pos[elbow_j][0] - pos[shoulder_j][0]) * (1.0 if side == "LH" else -1.0)
            cost = (200.0 * pe + 5.0 * ae + extra + 10.0 * outside
                    + HANG_WEIGHT * float(np.linalg.norm(pos[elbow_j] - hang))
                    + HAND_WEIGHT * max(0.0, HAND_CLEAR - above)
                    + 0.5 * max(0.0, abs(float(fore @ n)) - 0.35)
                    + (0.0 if cymbal else SIDE_WEIGHT * max(0.0, OWN_SIDE - own))
                    + FLARE_WEIGHT * max(0.0, flare - FLARE_FREE))
            # A locked-straight elbow and a wrist twisted to its end are a reach, not a
            # stroke (and the arm's twist is undefined when straight: poses flip).
            flex = -float(full[elbow_j, 0])
            cost += 10.0 * max(0.0, math.radians(25.0) - flex) + 0.3 * abs(float(full[wrist_j, 1]))
            found.append((cost, Contact(q, n, d, tip, el), ang, pe, full))
        # Through the body or the kit costs most: the arm and stick of this hand against
        # everything but the other arm (which is elsewhere), the stick's own contact
        # with the struck part allowed.
        deep = self.depth(side, np.stack([f[4] for f in found]), hid,
                          contact)
        # Near counts too: eased paths into and out of the impact swing the hand and stick
        # a little past the pose, so an impact grazing a cymbal above is grazed deeper.
        costs = [f[0] + COLLIDE_WEIGHT * max(0.0, float(x) + COLLIDE_NEAR)
                 + COLLIDE_DEEP * max(0.0, float(x) - COLLIDE_FREE)
                 for f, x in zip(found, deep)]
        under = self._under_crossed(side, hid) if cymbal else None
        if under is not None:
            from drumtutor.core.motion.clearance import (
                crossing_depth,  # clearance builds on this module
            )
            poses = np.stack([f[4] for f in found])
            poses[:, self.rig.arms[under[0]].chain.joints] = under[1]
            inside = crossing_depth(self.rig, poses, CROSS_MARGIN)
            costs = [c + CROSS_WEIGHT * max(0.0, float(x)) for c, x in zip(costs, inside)]
        best = found[int(np.argmin(costs))]
        self._impact[key] = (best[1], best[2], best[3])
        return self._impact[key]

    def clear_path(self, side: str, t0: float, a0: np.ndarray, t1: float, a1: np.ndarray,
                   depth: int = 0) -> list[tuple[float, np.ndarray]]:
        """Via keys (time, chain angles) that lift the hand's straight path from key a0 to
        key a1 over whatever it would pass through; [] when that path is clear."""
        u = np.linspace(0.0, 1.0, PATH_SAMPLES)[1:-1]
        chain = self.rig.arms[side].chain.joints
        poses = np.repeat(self.rig.seated[None], len(u), axis=0)
        poses[:, chain] = a0[None] + (a1 - a0)[None] * u[:, None, None]
        deep = self.depth(side, poses)
        if float(deep.max()) <= PATH_FREE or depth >= 3 or t1 - t0 < 0.04:
            return []
        b0, p0 = self.rig.stick(self._full(side, a0), side)
        b1, p1 = self.rig.stick(self._full(side, a1), side)
        d = (p0 - b0) / np.linalg.norm(p0 - b0) + (p1 - b1) / np.linalg.norm(p1 - b1)
        d /= max(np.linalg.norm(d), 1e-9)
        best = None
        # Up, or back toward the drummer (out from under a cymbal), or both.
        for lift, back in ((0.08, 0.0), (0.05, 0.12), (0.15, 0.0), (0.15, 0.12), (0.0, 0.18),
                           (0.24, 0.0)):
            target = 0.5 * (p0 + p1) + np.array([0.0, lift, -back])
            key = ("via", side, tuple(np.round(target, 2)), tuple(np.round(d, 1)))
            if key not in self._keys:
                elbow = self.rig.elbow_goal(side, target, d)
                self._keys[key], _, _ = self.rig.solve_arm(side, target, d,
                                                           weight=AIR_DIRECTION_WEIGHT,
                                                           elbow=elbow)
                self.solves += 1
            via = self._keys[key]
            x = float(self.depth(side, self._full(side, via)[None])[0])
            if best is None or x < best[0]:
                best = (x, via)
            if x <= PATH_FREE:
                break
        tm = 0.5 * (t0 + t1)
        via = best[1]
        return (self.clear_path(side, t0, a0, tm, via, depth + 1) + [(tm, via)]
                + self.clear_path(side, tm, via, t1, a1, depth + 1))

    def collision(self):
        """The collision model of this rig at this kit (drumtutor.core.motion.collide), and per
        hand the pairs of its arm and stick against the body and the kit."""
        if self._collide is None:
            from drumtutor.core.motion.collide import ARM_PARTS, CollisionModel

            model = CollisionModel.build(self.rig, self.kit)
            own = {}
            for side in ("RH", "LH"):
                sel = []
                for k, (i, j) in enumerate(model.pairs):
                    b = model.body[i]
                    if b.kind not in ARM_PARTS or b.side != side:
                        continue
                    if model.pair_kind[k] == 1 and model.body[j].kind in ARM_PARTS \
                            and model.body[j].side != side:
                        continue
                    sel.append(k)
                own[side] = np.array(sel, np.int64)
            self._collide = (model, own)
        return self._collide

    def depth(self, side: str, poses: np.ndarray, hid: str | None = None,
              trim: float = 0.0) -> np.ndarray:
        """(F,) the deepest penetration (m) of this hand's arm and stick, for poses (F, J, 3)
        whose other arm is ignored; ``hid``: the stick rests on that hitpoint's part."""
        model, own = self.collision()
        n = len(poses)
        part = np.full((n, 2), -1, np.int32)
        trims = np.zeros((n, 2))
        if hid is not None:
            pid = hid.split("/", 1)[0]
            if pid in model.kit_parts:
                part[:, 0 if side == "RH" else 1] = model.kit_parts.index(pid)
                trims[:, 0 if side == "RH" else 1] = trim
        if not len(own[side]):
            return np.zeros(n)
        return model.penetrations(poses, part, trims, only=own[side]).max(axis=1).astype(float)

    def depth_along(self, side: str, poses: np.ndarray, times: np.ndarray,
                    strokes: list[Stroke], repeat: int = 1) -> np.ndarray:
        """(repeat * F,) the deepest penetration of this hand's arm and stick in poses
        (repeat * F, J, 3) taken at ``times`` (F,, sorted; the poses are ``repeat`` variants
        of those frames one after the other), each stick allowed on the part it strikes
        around its impacts as check-motion allows it (``strokes``: sorted by time)."""
        model, own = self.collision()
        if not len(own[side]) or not len(poses):
            return np.zeros(len(poses))
        at = [s.time for s in strokes]
        lo = bisect.bisect_left(at, float(times[0]) - 0.05)
        hi = bisect.bisect_right(at, float(times[-1]) + 0.05)
        part, trim = model.contacts(strokes[lo:hi], times)  # loops over what it is given
        pen = model.penetrations(poses, np.tile(part, (repeat, 1)), np.tile(trim, (repeat, 1)),
                                 only=own[side])
        return pen.max(axis=1).astype(float)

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
        side_axis = cross(d, contact.normal)
        if np.linalg.norm(side_axis) < 1e-6:
            side_axis = np.array([1.0, 0.0, 0.0])
        d_up = _rotate(d, side_axis, cq)
        flat = d - contact.normal * float(d @ contact.normal)
        flat /= max(np.linalg.norm(flat), 1e-9)
        own = np.array([-SPREAD if side == "RH" else SPREAD, 0.0, 0.0]) * sq
        target = contact.tip + contact.normal * hq - flat * bq + own
        # In the air the tip's place matters; the stick's exact angle hardly does. Solved
        # from the impact pose, so the stroke is the same arm (wrist and forearm moving),
        # never another of the arm's configurations that reach the same point.
        _, impact_angles, _ = self.impact(side, hid)
        start = self._full(side, impact_angles)
        ang, _, _ = self.rig.solve_arm(side, target, d_up, pose=start,
                                       weight=AIR_DIRECTION_WEIGHT)
        self.solves += 1
        ang = self._clear_air(side, ang, target, d_up, start)
        self._keys[key] = ang
        return ang

    def _clear_air(self, side: str, ang: np.ndarray, target: np.ndarray, d: np.ndarray,
                   start: np.ndarray) -> np.ndarray:
        """An air key whose arm or stick is inside the body or the kit (a hi-hat set low
        brings the crossing forearm into the belly when the wrist cocks) is solved again
        with the elbow placed first, the stick less or more cocked, the tip a little
        higher; the least deep wins, the warm solve when it is clear."""
        deep = float(self.depth(side, self._full(side, ang)[None])[0])
        if deep <= PATH_FREE:
            return ang
        side_axis = cross(d, [0.0, 1.0, 0.0])
        if np.linalg.norm(side_axis) < 1e-6:
            side_axis = np.array([1.0, 0.0, 0.0])
        tries = []
        for lift, turn in ((0.0, 0.0), (0.0, -0.25), (0.04, 0.0), (0.04, 0.25), (0.08, -0.25),
                           (0.0, 0.25)):
            dd = _rotate(d, side_axis, turn) if turn else d
            tt = target + np.array([0.0, lift, 0.0])
            elbow = self.rig.elbow_goal(side, tt, dd, start)
            a, pe, _ = self.rig.solve_arm(side, tt, dd, pose=start, weight=AIR_DIRECTION_WEIGHT,
                                          elbow=elbow)
            self.solves += 1
            tries.append((a, 2.0 * lift + 0.05 * abs(turn) + pe))
        x = self.depth(side, np.stack([self._full(side, a) for a, _ in tries]))
        best, best_cost = ang, deep
        for (a, extra), xx in zip(tries, x):
            c = max(float(xx), PATH_FREE) + 0.1 * extra
            if c < best_cost:
                best, best_cost = a, c
        return best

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
    # The chain's first joint (the shoulder) turns along the shortest way between keys
    # (quaternions), not angle by angle: an arm raised forward is near the gimbal of its
    # three angles, where two close poses can have far apart angles (a swing).
    ball_limits: tuple[np.ndarray, np.ndarray] | None = None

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
        out = a0 + (a1 - a0) * w[:, None, None]
        if self.ball_limits is not None:
            lo, hi = self.ball_limits
            ball = _ball_between(a0[:, 0], a1[:, 0], w, out[:, 0])
            # Where the shortest turn's angles leave the joint's box (near the gimbal, the
            # other two angles trade off), the angle-by-angle blend stays: it is inside.
            inside = np.all((ball >= lo - 1e-9) & (ball <= hi + 1e-9), axis=1)
            out[inside, 0] = ball[inside]
        return out


def _quat(e: np.ndarray) -> np.ndarray:
    """(F, 3) angles (Ry @ Rx @ Rz) -> (F, 4) quaternions (w, x, y, z)."""
    h = 0.5 * e
    cx, sx, cy, sy, cz, sz = (np.cos(h[:, 0]), np.sin(h[:, 0]), np.cos(h[:, 1]),
                              np.sin(h[:, 1]), np.cos(h[:, 2]), np.sin(h[:, 2]))
    # qy * qx
    w1, x1, y1, z1 = cy * cx, cy * sx, sy * cx, -sy * sx
    # (qy qx) * qz
    return np.stack([w1 * cz - z1 * sz, x1 * cz + y1 * sz, y1 * cz - x1 * sz,
                     w1 * sz + z1 * cz], axis=1)


def _ball_between(e0: np.ndarray, e1: np.ndarray, w: np.ndarray, near: np.ndarray) -> np.ndarray:
    q0, q1 = _quat(e0), _quat(e1)
    q1 = np.where((np.sum(q0 * q1, axis=1) < 0.0)[:, None], -q1, q1)
    q = q0 + (q1 - q0) * w[:, None]
    q /= np.maximum(np.linalg.norm(q, axis=1), 1e-12)[:, None]
    qw, qx, qy, qz = q.T
    m12 = 2.0 * (qy * qz - qw * qx)
    m10 = 2.0 * (qx * qy + qw * qz)
    m11 = 1.0 - 2.0 * (qx * qx + qz * qz)
    m02 = 2.0 * (qx * qz + qw * qy)
    m22 = 1.0 - 2.0 * (qx * qx + qy * qy)
    a = np.stack([np.arcsin(np.clip(-m12, -1.0, 1.0)), np.arctan2(m02, m22),
                  np.arctan2(m10, m11)], axis=1)
    b = np.stack([np.pi - a[:, 0], a[:, 1] + np.pi, a[:, 2] + np.pi], axis=1)
    out = []
    for c in (a, b):  # the triple nearest the angle-by-angle blend, unwrapped next to it
        c = near + (c - near + np.pi) % (2.0 * np.pi) - np.pi
        out.append(c)
    da = np.sum(np.abs(out[0] - near), axis=1)
    db = np.sum(np.abs(out[1] - near), axis=1)
    return np.where((da <= db)[:, None], out[0], out[1])


def step32_seconds(stroke: Stroke, tempo: float,
                   block_tempos: Sequence[float] | None = None) -> float:
    """A 1/32 step in seconds where ``stroke`` is played: at its block's tempo as played
    (``block_tempos``, one per block of the song) or, without them, at ``tempo``."""
    if block_tempos and stroke.block < len(block_tempos):
        tempo = block_tempos[stroke.block]
    return 60.0 / tempo / 8.0


def build_arm_track(planner: ArmPlanner, side: str, strokes: list[tuple[int, Stroke]],
                    tempo: float, bar: float, length: float,
                    block_tempos: Sequence[float] | None = None) -> ArmTrack:
    """Keys for one hand. ``strokes``: (index in the song's stroke list, stroke), in time
    order, all for this hand. ``block_tempos``: each block's tempo as played (a block
    with a tempo of its own times its strokes' approach and rebound by it); None: all at
    ``tempo``."""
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
        down = min(2.0 * step32_seconds(s, tempo, block_tempos), 0.45 * gap, MAX_DOWN)
        # The tip cannot fall faster than about 3.5 m/s on average.
        return down, min(stroke_height(s.velocity), 3.5 * down)

    def tip_of(ang):
        full = planner.rig.seated.copy()
        full[planner.rig.arms[side].chain.joints] = ang
        return planner.rig.stick(full, side)[1]

    chain = planner.rig.arms[side].chain.joints
    ball = (planner.rig.skel.llimit[chain[0]].copy(), planner.rig.skel.ulimit[chain[0]].copy())

    def peak_speed(a0, a1, t0, t1, samples=12):
        """The tip's fastest (m/s) on the smooth move from ``a0`` at ``t0`` to ``a1``."""
        move = ArmTrack(side, chain, np.array([t0, t1]), np.stack([a0, a1]),
                        np.array([EASE_SMOOTH], np.int8), [], {}, ball)
        ts = np.linspace(t0, t1, samples + 1)
        tips = np.array([tip_of(a) for a in move.sample(ts)])
        return float((np.linalg.norm(np.diff(tips, axis=0), axis=1) / np.diff(ts)).max())

    for n, (idx, s) in enumerate(strokes):
        down, h = approach(n)
        cock = math.radians(10.0 + 30.0 * min(s.velocity, 128) / 128.0)
        up = planner.above(side, s.hitpoint, h, 0.02, cock)
        if at_rest:  # leave the rest pose a quarter note (at most 0.6 s) before the upswing
            add(max(keys[-1][0], s.time - down - min(bar / 4.0, 0.6)), rest, EASE_SMOOTH)
            if s.hitpoint != home:
                for t_via, a_via in planner.clear_path(side, keys[-1][0], keys[-1][1],
                                                       s.time - down, up):
                    add(t_via, a_via, EASE_SMOOTH)
        if n > 0 and strokes[n - 1][1].hitpoint != s.hitpoint and not at_rest:
            # A move between drums: when the rebound leaves too little time to travel at a
            # drummer's pace, the hand goes straight from the last impact to this upswing.
            t_prev, a_prev = keys[-1][0], keys[-1][1]
            dist = float(np.linalg.norm(tip_of(up) - tip_of(a_prev)))
            span = max(s.time - down - t_prev, 1e-3)
            if (dist / span > TRAVEL_SPEED
                    or peak_speed(a_prev, up, t_prev, t_prev + span) > PEAK_TRAVEL_SPEED) \
                    and len(keys) >= 2 and (len(keys) - 1) in air:
                del air[len(keys) - 1]
                keys.pop()
        if n > 0 and strokes[n - 1][1].hitpoint != s.hitpoint:
            # A move between drums: lifted over what lies between, where the straight
            # path (in joint angles) would pass through a shell, a cymbal or the body.
            for t_via, a_via in planner.clear_path(side, keys[-1][0], keys[-1][1],
                                                   s.time - down, up):
                add(t_via, a_via, EASE_SMOOTH)
        add(s.time - down, up, EASE_SMOOTH, (s.hitpoint, h, 0.02, cock))
        _, impact_angles, _ = planner.impact(side, s.hitpoint)
        add(s.time, impact_angles, EASE_IN)
        impacts.append((s.time, idx, s.hitpoint))
        gap_next = strokes[n + 1][1].time - s.time if n + 1 < len(strokes) else math.inf
        rebound = min(step32_seconds(s, tempo, block_tempos), 0.3 * gap_next, MAX_REBOUND)
        # The rebound lifts the tip clear of the head at once (a ghost note too), and only
        # a little back toward the drummer, so its arc does not graze the head.
        rh = max(0.6 * h, MIN_REBOUND_HEIGHT)
        add(s.time + rebound, planner.above(side, s.hitpoint, rh, 0.03, 0.6 * cock),
            EASE_OUT, (s.hitpoint, rh, 0.03, 0.6 * cock))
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
                for t_via, a_via in planner.clear_path(side, keys[-1][0], keys[-1][1],
                                                       s.time + rebound + back_in, rest):
                    add(t_via, a_via, EASE_SMOOTH)
                add(s.time + rebound + back_in, rest, EASE_SMOOTH)
            else:
                add(s.time + bar, keys[-1][1], EASE_SMOOTH)
                add(s.time + 1.5 * bar, rest, EASE_SMOOTH)
    if keys[-1][0] < length:
        add(max(length, keys[-1][0] + 1e-3), keys[-1][1], EASE_SMOOTH)
    times = np.array([k[0] for k in keys])
    angles = np.stack([k[1] for k in keys])
    ease = np.array([k[2] for k in keys[1:]], dtype=np.int8)
    joints = planner.rig.arms[side].chain.joints
    sk = planner.rig.skel
    return ArmTrack(side, joints, times, angles, ease, impacts, air,
                    (sk.llimit[joints[0]].copy(), sk.ulimit[joints[0]].copy()))
