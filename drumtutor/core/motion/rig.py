"""The drummer set up at a kit: the IK skeleton of the humanoid, seated on the throne with
the feet on the pedals, the arms' chains to the stick tips and the rest pose of SPEC §7.

Everything here is derived from (kit, humanoid) once per kit; the motion code reads it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from drumtutor.core.base.vec3 import cross
from drumtutor.core.hanim import drummer as D
from drumtutor.core.ik import Chain, FrameSolver, RootTransform, Skeleton
from drumtutor.core.kit.model import Kit
from drumtutor.core.motion.seating import fit_seat

SIDES = ("RH", "LH")
SIDE_PREFIX = {"RH": "r", "LH": "l", "RF": "r", "LF": "l"}
DIRECTION_WEIGHT = 0.3  # impact poses: the stick's angle matters almost as much as the tip
SHOULDER_TO_TIP_CONTACT = 0.06  # a shoulder stroke touches 6 cm back from the tip
# A rimshot: the tip on the head well inside the rim, the shaft across the rim. With the
# cymbal edge's 6 cm the tip landed just inside the near rim, and the hand, a stick's length
# behind it at rim height, went into the drum's shell and the drummer's belly (115 mm).
RIMSHOT_TIP_TO_CONTACT = 0.13
CYMBAL_ROLES = ("hihat", "ride", "crash", "splash", "china")


def rim_error(contact: np.ndarray, centre: np.ndarray, normal: np.ndarray,
              rim_point: np.ndarray) -> float:
    """How far (m) ``contact`` is from the rim a rimshot may strike anywhere along: the
    circle through ``rim_point`` around ``centre`` in the plane of ``normal``. The rim's
    hitpoint marks one place on it; the stick crosses the rim where the hand comes from."""
    def polar(q):
        v = np.asarray(q, float) - centre
        h = float(v @ normal)
        return float(np.linalg.norm(v - h * normal)), h

    r, h = polar(contact)
    r0, h0 = polar(rim_point)
    return math.hypot(r - r0, h - h0)


def tip_to_contact(kind: str, role: str) -> float:
    """How far back from the stick's tip it touches the hitpoint: 0 for a tip stroke, the
    rim's for a rimshot (a shoulder stroke on a drum), the edge's on a cymbal."""
    if kind != "shoulder":
        return 0.0
    return SHOULDER_TO_TIP_CONTACT if role in CYMBAL_ROLES else RIMSHOT_TIP_TO_CONTACT
PEDAL_TRAVEL = 0.035  # m: how far a pedal board's front goes down in a stroke
ARM_BASE = "shoulder"  # the collarbone stays put: free it and the IK shrugs the shoulders
LEAN = {D.LOWER_SPINE: math.radians(12.0), D.MID_SPINE: math.radians(6.0)}  # forward flexion
# Where a drummer's elbow hangs when nothing pulls it away: below the shoulder, a little
# out to the side and forward (unit direction: out, down, forward; scaled by the upper arm).
ELBOW_HANG = np.array([0.15, -0.92, 0.30]) / np.linalg.norm([0.15, -0.92, 0.30])
# The final solve of an elbow-guided pose moves the shoulder reluctantly, so the elbow
# stays where it was put and the wrist and forearm do the fine work.
SHOULDER_STIFF = 0.85
# Matched grip: the stick leaves the line of the forearm at about this angle (the wrist's
# deviation moves it some 25 degrees either way).
GRIP_ANGLE = math.radians(65.0)
_A, _B = np.meshgrid(np.radians(np.arange(40.0, 101.0, 5.0)), np.radians(np.arange(0.0, 360.0, 3.0)))
_CONE = (_A.ravel(), _B.ravel())
# The cone's trigonometry and grip-angle cost, the same for every elbow_goal: once here.
_CONE_COS_AL, _CONE_SIN_AL = np.cos(_CONE[0])[:, None], np.sin(_CONE[0])[:, None]
_CONE_COS_BE, _CONE_SIN_BE = np.cos(_CONE[1])[:, None], np.sin(_CONE[1])[:, None]
_GRIP_COST = 0.08 * np.abs(_CONE[0] - GRIP_ANGLE)


@dataclass(frozen=True)
class ArmGeometry:
    """Lengths of one arm in the zero pose, for placing the elbow before the IK solve."""

    upper: float  # shoulder -> elbow
    fore: float  # elbow -> grip (the point of the stick nearest the wrist), wrist straight
    grip: float  # grip -> stick tip


def _drummer_skeleton() -> tuple[object, Skeleton]:
    from drumtutor.core.motion.figure import default_figure

    f = default_figure()
    return f.humanoid, f.skel


@dataclass
class Arm:
    side: str  # "RH" / "LH"
    chain: Chain
    axis: np.ndarray  # stick direction (butt -> tip) in the wrist frame, zero pose
    solver: FrameSolver


@dataclass
class DrummerRig:
    humanoid: object
    skel: Skeleton
    root: RootTransform
    seated: np.ndarray  # (J, 3): legs on the pedals, arms at rest, head level
    arms: dict[str, Arm]
    foot_pedal: dict[str, np.ndarray | None]  # "RF"/"LF" -> pedal point in the kit frame
    head_joints: tuple[int, int]  # (neck, skull) joint indices that turn the head
    foot_press: dict[str, float]  # "RF"/"LF" -> ankle X angle with the pedal pressed
    geometry: dict[str, ArmGeometry] = field(default_factory=dict)
    _solvers: dict = field(default_factory=dict)
    figure: object = None  # drumtutor.core.motion.figure.Figure: which humanoid plays
    # Foot -> (joints, pressed angles) where the leg helps the ankle press (figure.py).
    foot_press_leg: dict = field(default_factory=dict)

    @classmethod
    def for_kit(cls, kit: Kit, figure=None) -> DrummerRig:
        """The rig of ``figure`` (drumtutor.core.motion.figure.Figure; None: the default drummer)."""
        from drumtutor.core.motion.figure import default_figure

        figure = figure or default_figure()
        humanoid, skel = figure.humanoid, figure.skel
        feet = _pedal_points(kit)
        sp = seated_pose(kit, figure, feet)
        pose = sp.angles.copy()
        # Drummers sit leaning slightly forward: it brings the shoulders over the kit.
        for name, lean in LEAN.items():
            if skel.has_joint(name):
                pose[skel.index(name), 0] = lean
        pose = skel.clamp(pose)
        arms = {}
        for side in SIDES:
            p = SIDE_PREFIX[side]
            chain = skel.chain(f"{p}_{ARM_BASE}", f"{p}_stick_tip")
            _, off_tip = skel.site(f"{p}_stick_tip")
            _, off_butt = skel.site(f"{p}_stick_butt")
            axis = off_tip - off_butt
            axis = axis / np.linalg.norm(axis)
            solver = FrameSolver(skel, [chain], [axis], [DIRECTION_WEIGHT], root=sp.root)
            arms[side] = Arm(side, chain, axis, solver)
        rig = cls(humanoid, skel, sp.root, pose, arms, feet,
                  (skel.index(D.NECK), skel.index(D.HEAD)), {}, figure=figure)
        rig.foot_press = {f: rig._press_angle(f, p) for f, p in feet.items() if p is not None}
        rig.geometry = {side: _arm_geometry(skel, SIDE_PREFIX[side]) for side in SIDES}
        from drumtutor.core.motion.figure import press_legs

        rig.foot_press_leg = press_legs(rig)  # fitted figures only: see figure.press_legs
        for f, (_, leg) in rig.foot_press_leg.items():
            rig.foot_press[f] = float(leg[0, 0])  # the ankle's share: pedal and hi-hat follow it
        rig.seated = rig._with_rest_arms(pose)
        for arm in rig.arms.values():
            arm.solver = FrameSolver(skel, [arm.chain], [arm.axis], [DIRECTION_WEIGHT],
                                     root=sp.root, rest=rig.seated)
        return rig

    def _press_angle(self, foot: str, pedal: np.ndarray) -> float:
        """The ankle's plantarflexion (X) that brings the toe down onto the pedal point."""
        p = SIDE_PREFIX[foot]
        j = self.skel.index(f"{p}_ankle")
        lo, hi = self.skel.llimit[j, 0], self.skel.ulimit[j, 0]
        a0 = self.seated[j, 0]
        trial = self.seated.copy()

        def miss(x: float) -> float:
            trial[j, 0] = x
            toe = self.skel.site_positions(trial, self.root)[f"{p}_toe_tip"]
            return float(np.linalg.norm(toe - pedal))

        grid = np.linspace(max(lo, a0 - 0.2), min(hi, a0 + 0.6), 81)
        return float(grid[int(np.argmin([miss(x) for x in grid]))])

    # ---- geometry of a pose ------------------------------------------------------------
    def forward(self, angles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.skel.forward(angles, self.root)

    def stick(self, angles: np.ndarray, side: str) -> tuple[np.ndarray, np.ndarray]:
        """(butt, tip) of a hand's stick in the kit frame."""
        pos, rot = self.forward(angles)
        p = SIDE_PREFIX[side]
        jt, ot = self.skel.site(f"{p}_stick_tip")
        jb, ob = self.skel.site(f"{p}_stick_butt")
        return pos[jb] + rot[jb] @ ob, pos[jt] + rot[jt] @ ot

    def joint_world(self, angles: np.ndarray, name: str) -> np.ndarray:
        pos, _ = self.forward(angles)
        return pos[self.skel.index(name)]

    # ---- rest pose ---------------------------------------------------------------------
    def rest_tip_goal(self, side: str, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """SPEC §7 rest: elbows hanging at the sides, forearms about level pointing forward
        and a little in, the sticks across them at the grip's angle and slightly up."""
        g = self.geometry[side]
        inward = -1.0 if side == "LH" else 1.0  # toward the body's midline (X is left)
        f = np.array([inward * 0.12, 0.25, 0.96])  # forearms up a little: over the snare's rim
        f /= np.linalg.norm(f)
        across = cross([0.0, 1.0, 0.0], f) * inward  # horizontal, toward the midline
        across /= np.linalg.norm(across)
        if across[0] * inward < 0:
            across = -across
        # The wrist's ulnar deviation brings the stick toward the forearm's line, so the
        # two sticks at rest point forward in a V and stay apart.
        rest_angle = GRIP_ANGLE - math.radians(38.0)
        d = math.cos(rest_angle) * f + math.sin(rest_angle) * across + np.array([0, 0.30, 0])
        d /= np.linalg.norm(d)
        grip = self.elbow_hang(side, pose) + g.fore * f
        return grip + g.grip * d, d

    def elbow_hang(self, side: str, pose: np.ndarray | None = None) -> np.ndarray:
        """Where the elbow hangs at ease in ``pose`` (default: seated)."""
        p = SIDE_PREFIX[side]
        out = ELBOW_HANG * np.array([-1.0 if side == "RH" else 1.0, 1.0, 1.0])
        if pose is None or pose is self.seated:
            return self.joint_world(self.seated, f"{p}_shoulder") + self.geometry[side].upper * out
        # A turned or leant trunk (drumtutor.core.motion.torso) carries the hang with it.
        j = self.skel.index(f"{p}_shoulder")
        par = int(self.skel.parent[j])
        pos, rot = self.forward(pose)
        if par >= 0:
            _, rot0 = self.forward(self.seated)
            if not np.allclose(rot[par], rot0[par], rtol=0.0, atol=1e-12):
                out = rot[par] @ rot0[par].T @ out
        return pos[j] + self.geometry[side].upper * out

    def elbow_goal(self, side: str, tip: np.ndarray, direction: np.ndarray,
                   pose: np.ndarray | None = None) -> np.ndarray:
        """The elbow for a stick tip at ``tip`` along ``direction``. The fist holds the
        stick across the forearm (matched grip: the stick leaves the forearm's line at
        GRIP_ANGLE, more or less as the wrist bends), so the forearm lies on a cone around
        the stick; of the elbows on that cone one upper arm from the shoulder, the one
        nearest where the elbow hangs at ease, with the grip angle nearest its middle."""
        p = SIDE_PREFIX[side]
        pose = self.seated if pose is None else pose
        sh = self.joint_world(pose, f"{p}_shoulder")
        g = self.geometry[side]
        d = direction / np.linalg.norm(direction)
        grip = tip - g.grip * d
        e1 = cross(d, [0.0, 1.0, 0.0])
        if np.linalg.norm(e1) < 1e-6:
            e1 = cross(d, [1.0, 0.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = cross(d, e1)
        f = _CONE_COS_AL * d + _CONE_SIN_AL * (_CONE_COS_BE * e1 + _CONE_SIN_BE * e2)
        elbows = grip - g.fore * f  # forearm points from the elbow to the grip
        miss = np.abs(np.linalg.norm(elbows - sh, axis=1) - g.upper)
        hang = self.elbow_hang(side, pose)
        cost = (np.linalg.norm(elbows - hang, axis=1) + _GRIP_COST
                + 4.0 * miss)
        k = int(np.argmin(cost))
        e = elbows[k] - sh
        return sh + g.upper * e / max(np.linalg.norm(e), 1e-9)

    def _with_rest_arms(self, pose: np.ndarray) -> np.ndarray:
        """The rest pose keeps the collarbones where they are: shoulder to stick only."""
        out = pose.copy()
        for side in self.arms:
            target, d = self.rest_tip_goal(side, out)
            elbow = self.elbow_goal(side, target, d, out)
            out = self._guided(side, target, d, elbow, out, 0.3)
        return out

    def _guided(self, side: str, target: np.ndarray, direction: np.ndarray,
                elbow: np.ndarray, start: np.ndarray, weight: float) -> np.ndarray:
        """Upper arm and forearm placed so the elbow is at ``elbow`` and the forearm points
        at the grip (closed form), then the stick tip and direction solved from there with
        the shoulder held stiff, so the elbow stays close to where it was put."""
        d = direction / np.linalg.norm(direction)
        grip = target - self.geometry[side].grip * d
        pose = self._place_arm(side, elbow, grip, start)
        return self._tip_solver(side, weight).solve(target[None], d[None], pose=pose,
                                                     from_rest=False)

    def _place_arm(self, side: str, elbow: np.ndarray, grip: np.ndarray,
                   start: np.ndarray) -> np.ndarray:
        p = SIDE_PREFIX[side]
        sk = self.skel
        js, je = sk.index(f"{p}_shoulder"), sk.index(f"{p}_elbow")
        pos, rot = self.forward(start)
        u = elbow - pos[js]
        f = grip - elbow
        u = u / max(np.linalg.norm(u), 1e-9)
        f = f / max(np.linalg.norm(f), 1e-9)
        u0, f0 = self._zero_dirs()[side]
        # Elbow flexion: the angle between upper arm and forearm (flexion is -X).
        bend = math.acos(max(-1.0, min(1.0, float(u @ f)))) - math.acos(
            max(-1.0, min(1.0, float(u0 @ f0))))
        flex = min(max(-bend, sk.llimit[je, 0]), sk.ulimit[je, 0])
        f0b = euler_matrix((flex, 0.0, 0.0)) @ f0
        if np.linalg.norm(cross(u, f)) < 1e-3:  # straight arm: bend plane from the zero pose
            f = f + 1e-2 * (f0b - u0 * float(f0b @ u0))
        world = _triad(u, f) @ _triad(u0, f0b).T
        par = int(sk.parent[js])
        local = rot[par].T @ world if par >= 0 else world
        out = start.copy()
        # Two angle triples give the same rotation: take the one inside the limits and
        # nearest the start pose, so neighbouring keys interpolate without a swing.
        best = None
        for a in _euler_both(local):
            lo, hi = sk.llimit[js], sk.ulimit[js]
            outside = float(np.sum(np.maximum(lo - a, 0.0) + np.maximum(a - hi, 0.0)))
            score = 10.0 * outside + float(np.sum(np.abs(a - start[js])))
            if best is None or score < best[0]:
                best = (score, a)
        out[js] = np.clip(best[1], sk.llimit[js], sk.ulimit[js])
        out[je, 0] = flex
        return out

    def _tip_solver(self, side: str, weight: float) -> FrameSolver:
        key = ("held", side, weight)
        if key not in self._solvers:
            p = SIDE_PREFIX[side]
            sk = self.skel
            stiff = sk.stiffness.copy()
            j = sk.index(f"{p}_shoulder")
            stiff[j] = np.maximum(stiff[j], SHOULDER_STIFF)
            held = replace(sk, stiffness=stiff)
            arm = self.arms[side]
            self._solvers[key] = FrameSolver(held, [arm.chain], [arm.axis], [weight],
                                             root=self.root)
        return self._solvers[key]

    def _zero_dirs(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Per side: upper-arm and forearm (elbow -> grip) directions in the zero pose."""
        if "zero_dirs" not in self._solvers:
            c = self.skel.zero_centers()
            out = {}
            for side in SIDES:
                p = SIDE_PREFIX[side]
                sh, el, _wr = (c[self.skel.index(f"{p}_{n}")] for n in ("shoulder", "elbow", "wrist"))
                grip = _grip_point(self.skel, p, c)
                out[side] = ((el - sh) / np.linalg.norm(el - sh),
                             (grip - el) / np.linalg.norm(grip - el))
            self._solvers["zero_dirs"] = out
        return self._solvers["zero_dirs"]

    def solve_arm(self, side: str, target: np.ndarray, direction: np.ndarray,
                  pose: np.ndarray | None = None, weight: float = DIRECTION_WEIGHT,
                  elbow: np.ndarray | None = None) -> tuple[np.ndarray, float, float]:
        """Solve one hand's stick tip to ``target`` with the stick along ``direction``.
        Without ``elbow``: from the rest pose (SPEC §9 'solve from rest'). With ``elbow``
        (a kit-frame point): the elbow is put there first and the final solve starts from
        that pose (or from ``pose``'s arm when given and ``elbow`` is None, warm). ``weight``:
        metres of position error one radian of direction error is worth. Returns the chain's
        angles (n, 3) and the position / angle errors."""
        arm = self.arms[side]
        if elbow is not None:
            full = self._guided(side, target, direction, elbow,
                                self.seated if pose is None else pose, weight)
            info = self._tip_solver(side, weight).info
        else:
            solver = arm.solver if weight == DIRECTION_WEIGHT else self._solver(side, weight)
            full = solver.solve(target[None], direction[None], pose=pose, from_rest=pose is None)
            info = solver.info
        return full[arm.chain.joints].copy(), float(info[0, 0]), float(info[0, 1])

    def _solver(self, side: str, weight: float) -> FrameSolver:
        key = (side, weight)
        if key not in self._solvers:
            arm = self.arms[side]
            self._solvers[key] = FrameSolver(self.skel, [arm.chain], [arm.axis], [weight],
                                             root=self.root, rest=self.seated)
        return self._solvers[key]


def _triad(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """An orthonormal frame (columns) from two directions: the first exactly, the second
    in the plane they span."""
    x = a / np.linalg.norm(a)
    n = cross(a, b)
    n = n / max(np.linalg.norm(n), 1e-12)
    return np.column_stack([x, n, cross(x, n)])


def _euler_of(m: np.ndarray) -> np.ndarray:
    """(ax, ay, az) with ``Ry @ Rx @ Rz == m`` (the inverse of ``euler_matrix``)."""
    ax = math.asin(max(-1.0, min(1.0, -float(m[1, 2]))))
    az = math.atan2(float(m[1, 0]), float(m[1, 1]))
    ay = math.atan2(float(m[0, 2]), float(m[2, 2]))
    return np.array([ax, ay, az])


def _euler_both(m: np.ndarray) -> list[np.ndarray]:
    """Both angle triples of ``m`` (the middle angle X beyond +-90 degrees is the other)."""
    a = _euler_of(m)
    b = np.array([math.pi - a[0], a[1] + math.pi, a[2] + math.pi])
    b = (b + math.pi) % (2.0 * math.pi) - math.pi
    return [a, b]


def _grip_point(skel: Skeleton, p: str, c: np.ndarray) -> np.ndarray:
    """The point of the stick nearest the wrist in the zero pose (where the fist holds it)."""
    wr = c[skel.index(f"{p}_wrist")]
    jt, ot = skel.site(f"{p}_stick_tip")
    jb, ob = skel.site(f"{p}_stick_butt")
    tip, butt = c[jt] + ot, c[jb] + ob
    a = (tip - butt) / np.linalg.norm(tip - butt)
    return butt + a * float((wr - butt) @ a)


def _arm_geometry(skel: Skeleton, p: str) -> ArmGeometry:
    c = skel.zero_centers()
    sh, el = (c[skel.index(f"{p}_{n}")] for n in ("shoulder", "elbow"))
    jt, ot = skel.site(f"{p}_stick_tip")
    grip = _grip_point(skel, p, c)
    return ArmGeometry(float(np.linalg.norm(el - sh)), float(np.linalg.norm(grip - el)),
                       float(np.linalg.norm(c[jt] + ot - grip)))


def hihat_foot(kit: Kit) -> tuple[str | None, str | None]:
    """(foot, hi-hat part id) of the hi-hat whose pedal a foot rests on, if any."""
    for ref in kit.hitpoints():
        foot = {"right-foot": "RF", "left-foot": "LF"}.get(ref.hitpoint.kind)
        if foot and ref.part.role == "hihat":
            return foot, ref.part.id
    return None, None


def pedal_parts(kit: Kit) -> dict[str, object]:
    """Foot ("RF"/"LF") -> the part that carries the pedal it rests on (the kick, the
    hi-hat's stand, a double pedal), chosen as ``_pedal_points`` chooses the pedal."""
    out: dict[str, object] = {}
    for ref in kit.hitpoints():
        foot = {"right-foot": "RF", "left-foot": "LF"}.get(ref.hitpoint.kind)
        if foot is None or (foot in out and ref.part.role != "hihat"):
            continue
        owner = kit.parent_of(ref.part) if ref.hitpoint.anchor == "parent" else ref.part
        out[foot] = owner or ref.part
    return out


def seated_pose(kit: Kit, figure, feet: dict | None = None):
    """``figure`` seated at ``kit`` (drumtutor.core.motion.seating.SeatedPose); ``feet``:
    the pedal points (default: the kit's). The feet rest on the pedal boards in their *up*
    position; a stroke presses the board down to the pedal's hitpoint (heel-down). The
    legs clear of the kit where a drummer manages it (further back on the seat, the feet
    turned on the pedals); a fitted figure's throne is already placed for its legs
    (Figure.throne), so its hips stay where that puts them (moved, the tall test figure's
    hand fell 4 mm short of the hi-hat's edge)."""
    throne_height, throne_position = figure.throne(kit)
    feet = _pedal_points(kit) if feet is None else feet
    up = {f: None if p is None else p + np.array([0.0, PEDAL_TRAVEL, 0.0])
          for f, p in feet.items()}
    return fit_seat(figure.skel, kit, throne_height, up, throne_position,
                    move=figure.is_default)


def _pedal_points(kit: Kit) -> dict[str, np.ndarray | None]:
    """The pedal each foot rests on: its foot's hitpoint, preferring the hi-hat for the
    foot that also has a double pedal (the hi-hat needs it more often)."""
    out: dict[str, np.ndarray | None] = {"RF": None, "LF": None}
    m = kit.world_matrices()
    for ref in kit.hitpoints():
        kind = ref.hitpoint.kind
        foot = {"right-foot": "RF", "left-foot": "LF"}.get(kind)
        if foot is None:
            continue
        if out[foot] is None or ref.part.role == "hihat":
            out[foot] = kit.hitpoint_world(ref.id, m)
    return out


def euler_matrix(a) -> np.ndarray:
    """The IK convention ``Ry @ Rx @ Rz`` for one joint's (ax, ay, az)."""
    ax, ay, az = (float(v) for v in a)
    cx, sx, cy, sy, cz, sz = (math.cos(ax), math.sin(ax), math.cos(ay), math.sin(ay),
                              math.cos(az), math.sin(az))
    rx = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return ry @ rx @ rz
