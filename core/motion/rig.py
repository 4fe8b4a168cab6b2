"""The drummer set up at a kit: the IK skeleton of the humanoid, seated on the throne with
the feet on the pedals, the arms' chains to the stick tips and the rest pose of SPEC §7.

Everything here is derived from (kit, humanoid) once per kit; the motion code reads it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from core.hanim import drummer as D
from core.ik import Chain, FrameSolver, RootTransform, Skeleton
from core.ik.seating import seat
from core.kit.model import Kit

SIDES = ("RH", "LH")
SIDE_PREFIX = {"RH": "r", "LH": "l", "RF": "r", "LF": "l"}
DIRECTION_WEIGHT = 0.3  # impact poses: the stick's angle matters almost as much as the tip
SHOULDER_TO_TIP_CONTACT = 0.06  # a shoulder stroke touches 6 cm back from the tip
PEDAL_TRAVEL = 0.035  # m: how far a pedal board's front goes down in a stroke
ARM_BASE = "shoulder"  # the collarbone stays put: free it and the IK shrugs the shoulders
LEAN = {D.LOWER_SPINE: math.radians(8.0), D.MID_SPINE: math.radians(4.0)}  # forward flexion


def _drummer_skeleton() -> tuple[object, Skeleton]:
    from core.motion.figure import default_figure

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
    _solvers: dict = field(default_factory=dict)
    figure: object = None  # core.motion.figure.Figure: which humanoid plays
    # Foot -> (joints, pressed angles) where the leg helps the ankle press (figure.py).
    foot_press_leg: dict = field(default_factory=dict)

    @classmethod
    def for_kit(cls, kit: Kit, figure=None) -> DrummerRig:
        """The rig of ``figure`` (core.motion.figure.Figure; None: the default drummer)."""
        from core.motion.figure import default_figure

        figure = figure or default_figure()
        humanoid, skel = figure.humanoid, figure.skel
        throne_height, throne_position = figure.throne(kit)
        feet = _pedal_points(kit)
        # The feet rest on the pedal boards in their *up* position; a stroke presses the
        # board down to the pedal's hitpoint (heel-down technique).
        up = {f: None if p is None else p + np.array([0.0, PEDAL_TRAVEL, 0.0])
              for f, p in feet.items()}
        sp = seat(skel, throne_height, up["RF"], up["LF"], throne_position)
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
        from core.motion.figure import press_legs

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
        """SPEC §7 rest: elbows at the body, forearms level, sticks slightly up and in."""
        p = SIDE_PREFIX[side]
        sh = self.joint_world(pose, f"{p}_shoulder")
        inward = -1.0 if side == "LH" else 1.0  # toward the body's midline (X is left)
        elbow = sh + np.array([0.0, -0.29, 0.04])
        wrist = elbow + np.array([inward * 0.02, 0.0, 0.26])
        d = np.array([inward * 0.12, 0.15, 0.98])
        d /= np.linalg.norm(d)
        return wrist + 0.31 * d, d

    def _with_rest_arms(self, pose: np.ndarray) -> np.ndarray:
        """The rest pose keeps the collarbones where they are: shoulder to stick only."""
        out = pose.copy()
        for side, arm in self.arms.items():
            p = SIDE_PREFIX[side]
            chain = self.skel.chain(f"{p}_shoulder", f"{p}_stick_tip")
            solver = FrameSolver(self.skel, [chain], [arm.axis], [0.3], root=self.root)
            target, d = self.rest_tip_goal(side, out)
            out = solver.solve(target[None], d[None], pose=out, from_rest=False)
        return out

    def solve_arm(self, side: str, target: np.ndarray, direction: np.ndarray,
                  pose: np.ndarray | None = None, weight: float = DIRECTION_WEIGHT
                  ) -> tuple[np.ndarray, float, float]:
        """Solve one hand's stick tip to ``target`` with the stick along ``direction``,
        starting from the rest pose (SPEC §9 'solve from rest'). ``weight``: metres of
        position error one radian of direction error is worth. Returns the chain's angles
        (n, 3) and the position / angle errors."""
        arm = self.arms[side]
        solver = arm.solver if weight == DIRECTION_WEIGHT else self._solver(side, weight)
        full = solver.solve(target[None], direction[None], pose=pose, from_rest=True)
        info = solver.info
        return full[arm.chain.joints].copy(), float(info[0, 0]), float(info[0, 1])


    def _solver(self, side: str, weight: float) -> FrameSolver:
        key = (side, weight)
        if key not in self._solvers:
            arm = self.arms[side]
            self._solvers[key] = FrameSolver(self.skel, [arm.chain], [arm.axis], [weight],
                                             root=self.root, rest=self.seated)
        return self._solvers[key]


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
