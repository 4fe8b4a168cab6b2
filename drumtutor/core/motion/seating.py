"""The drummer adapts the way they sit to the kit, never the kit to themselves.

``drumtutor.core.motion.sitting.seat`` puts the pelvis on the throne and the feet on the pedals. Where
that leaves a thigh or a calf inside a shell, a stand's leg or other hardware (a snare
moved closer brings its tripod leg under the right shin; a low snare sits on the thighs),
a drummer slides forward or back on the seat and turns the feet out or in on the pedals.
This module does the same: over a few seat positions (further back, the thighs slope down
more and the knees come back and down) and, per leg, turns of the foot about its toe on
the pedal, it keeps the pose whose legs are clear of the kit with the least change.

The thigh's spread is not a free choice here: with the toe on its pedal and the foot
pointing along it, the figure's ankle (which cannot twist, H-Anim Y locked) and hinge knee
leave the knee no room to swing (what a sole rolled onto its edge changes, the ankle's
roll takes back). Turning the foot is what moves knee and calf.

The kit (throne included) is the user's and is never moved. When the default seating is
already clear, it is kept exactly.
"""
from __future__ import annotations

import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np

from drumtutor.core.ik.skeleton import Skeleton
from drumtutor.core.kit.model import Kit
from drumtutor.core.motion.sitting import HIP_FORWARD, SeatedPose, seat

# Legs clear of the kit (measured with the foot up and pressed: the pedal stroke tilts the
# calf's lower end) need no change; legs that are not are seated again, aiming for this
# much room (m).
LEG_MARGIN = 0.004
PRESS = 0.2  # rad of ankle plantarflexion: about a pedal stroke's
# Where the hip joints may sit, metres in front of the seat's centre (its radius is about
# 18 cm), nearest the usual first: further back the thighs slope down more and the knees
# come back and down, under a low snare.
HIP_FORWARDS = (HIP_FORWARD, 0.01, 0.07, -0.02, -0.05, -0.08)
# Turns of a foot on its pedal about the toe, degrees (+ the toes turned out, - in: the
# heel swings away from the midline):
# with the ankle unable to twist, the knee follows the foot.
TURNS = (0.0, -3.0, -6.0, -9.0, -12.0, 3.0, 6.0)
GN_ITERS = 25
TURN_COST = 0.0004  # per degree: a small change is preferred
FORWARD_COST = 0.05  # per metre of hips moved on the seat
INSIDE_COST = 10.0  # per metre of leg inside the kit (or short of LEG_MARGIN)
TOE_SLACK = 0.002  # m: a turned foot whose toe misses its pedal by more is rejected


def fit_seat(skel: Skeleton, kit: Kit, throne_height: float, feet: dict,
             throne_position: np.ndarray, move: bool = True) -> SeatedPose:
    """The seated pose of ``skel`` on the kit's throne with its toes on ``feet`` ("RF",
    "LF" -> kit-frame points or None), legs clear of the kit where a drummer can manage
    it (see the module docstring). ``move``: whether the hips may move on the seat (else
    only the feet turn)."""
    base = seat(skel, throne_height, feet["RF"], feet["LF"], throne_position)
    shapes = leg_obstacles(kit)
    if not shapes:
        return base
    judge = LegJudge(skel, shapes)
    legs = {"r": feet["RF"], "l": feet["LF"]}
    if min(judge.clearance(base).values()) >= 0.0:
        return base
    best = None
    for forward in HIP_FORWARDS if move else (HIP_FORWARD,):
        sp = base if forward == HIP_FORWARD else seat(
            skel, throne_height, feet["RF"], feet["LF"], throne_position, hip_forward=forward)
        cost = FORWARD_COST * abs(forward - HIP_FORWARD)
        inside = 0.0
        pose = sp.angles.copy()
        for side in ("r", "l"):
            leg_best = None
            for deg in TURNS:
                trial = sp if deg == 0.0 else _turn_foot(skel, sp, side, math.radians(deg),
                                                      legs[side])
                if trial is None:
                    continue
                c = judge.clearance(trial)[side]
                leg_cost = INSIDE_COST * max(0.0, LEG_MARGIN - c) + TURN_COST * abs(deg)
                if leg_best is None or leg_cost < leg_best[0]:
                    leg_best = (leg_cost, trial, max(0.0, LEG_MARGIN - c))
            cost += leg_best[0]
            inside += leg_best[2]
            j = _leg_joints(skel, side)
            pose[j] = leg_best[1].angles[j]
        # Moving on the seat is worth it only where it clears the legs.
        if best is None or (cost < best[0] - 1e-9 and inside == 0.0):
            best = (cost, replace(sp, angles=pose))
        if inside == 0.0:
            break  # clear with room to spare: sitting farther from the usual costs more
    return best[1]


def _leg_joints(skel: Skeleton, side: str) -> np.ndarray:
    return np.array([i for i, n in enumerate(skel.names)
                     if n in (f"{side}_hip", f"{side}_knee") or _below(skel, i, f"{side}_knee")])


def _below(skel: Skeleton, j: int, name: str) -> bool:
    k = int(skel.parent[j])
    target = skel.index(name)
    while k >= 0:
        if k == target:
            return True
        k = int(skel.parent[k])
    return False


def leg_obstacles(kit: Kit):
    from drumtutor.core.motion.collide import kit_shapes

    # The legs sit on the throne and rest on their pedals by design.
    return [s for s in kit_shapes(kit) if s.role not in ("throne", "pedal")]


class LegJudge:
    """Least distance (m; negative inside) of each leg's thigh and calf to the kit."""

    def __init__(self, skel: Skeleton, shapes) -> None:
        from drumtutor.core.motion.collide import LEG_PARTS, CollisionModel, body_capsules

        self.rig = SimpleNamespace(skel=skel, root=None)
        legs = [b for b in body_capsules(self.rig) if b.kind in LEG_PARTS]
        self.model = CollisionModel.from_shapes(self.rig, legs, shapes)
        self.side = np.array([{"RH": "r", "LH": "l"}[legs[i].side]
                              for i, _ in self.model.pairs])

    def _penetrations(self, sp: SeatedPose) -> np.ndarray:
        self.rig.root = sp.root
        pressed = sp.angles.copy()
        for side in ("l", "r"):
            pressed[self.rig.skel.index(f"{side}_ankle"), 0] += PRESS
        return self.model.penetrations(np.stack([sp.angles, pressed])).max(axis=0)

    def clearance(self, sp: SeatedPose) -> dict[str, float]:
        pen = self._penetrations(sp)
        return {s: float(-pen[self.side == s].max()) if np.any(self.side == s) else math.inf
                for s in ("r", "l")}

    def deepest(self, sp: SeatedPose) -> tuple[float, str]:
        """(depth in m, positive inside; the pair's name) of the legs' deepest collision."""
        pen = self._penetrations(sp)
        if not len(pen):
            return 0.0, ""
        i = int(np.argmax(pen))
        return float(pen[i]), self.model.pair_names[i]


def _turn_foot(skel: Skeleton, sp: SeatedPose, side: str, turn: float,
               pedal: np.ndarray | None) -> SeatedPose | None:
    """The leg of ``side`` with its foot turned by ``turn`` radians about the toe on the
    pedal (+: the toes out; -: in, the heel swung away from the midline), the sole as
    level as before. The ankle
    cannot twist (its Y is locked), so the knee and the calf follow the foot: this is the
    leg's freedom to clear what stands beside it. Solved by damped Gauss-Newton on hip,
    knee and ankle (pitch and roll); None when the joints cannot do it."""
    if pedal is None:
        return None
    hip, knee, ankle = (skel.index(f"{side}_{n}") for n in ("hip", "knee", "ankle"))
    dofs = [(hip, 0), (hip, 1), (hip, 2), (knee, 0), (ankle, 0), (ankle, 2)]
    jt, ot = skel.site(f"{side}_toe_tip")
    jh, oh = skel.site(f"{side}_heel")
    pedal = np.asarray(pedal, float)

    def foot(angles):
        pos, rot = skel.forward(angles, sp.root)
        toe, heel = pos[jt] + rot[jt] @ ot, pos[jh] + rot[jh] @ oh
        return toe, toe - heel, rot[ankle][:, 0]  # the foot's across axis (+X in zero pose)

    _, dir0, across0 = foot(sp.angles)
    length = float(np.linalg.norm(dir0))
    lift = float(across0[1])  # the sole stays as level across as it was
    # The foot turns about the toe (+: the toes away from the midline).
    out_x = 1.0 if side == "l" else -1.0
    dir0 = _axis_rotation(np.array([0.0, 1.0, 0.0]), turn * out_x) @ dir0

    def residual(angles):
        toe, d, across = foot(angles)
        return np.concatenate([toe - pedal, (d - dir0) * (0.3 / length),
                               [0.3 * (float(across[1]) - lift)]])

    lo = np.array([skel.llimit[j, a] for j, a in dofs])
    hi = np.array([skel.ulimit[j, a] for j, a in dofs])
    angles = sp.angles.copy()
    x = np.array([angles[j, a] for j, a in dofs])
    for _ in range(GN_ITERS):
        r = residual(angles)
        if float(np.linalg.norm(r)) < 1e-5:
            break
        jac = np.empty((len(r), len(dofs)))
        for k, (j, a) in enumerate(dofs):
            q = angles.copy()
            q[j, a] += 1e-5
            jac[:, k] = (residual(q) - r) / 1e-5
        step = np.linalg.solve(jac.T @ jac + 1e-4 * np.eye(len(dofs)), -jac.T @ r)
        x = np.clip(x + step, lo, hi)
        for k, (j, a) in enumerate(dofs):
            angles[j, a] = x[k]
    toe, _, _ = foot(angles)
    if float(np.linalg.norm(toe - pedal)) > TOE_SLACK or not np.isfinite(angles).all():
        return None
    return replace(sp, angles=angles)


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = axis
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + math.sin(angle) * k + (1.0 - math.cos(angle)) * k @ k
