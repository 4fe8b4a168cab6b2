"""A seated rest pose for pictures made before (or without) the motion planner: the figure
on the throne, feet on the kick and hi-hat pedals, both stick tips a few centimetres over
the snare — the ready position.

Pelvis and legs come from the project's IK seating (``drumtutor.core.motion.sitting``) when it can seat
the figure. The arms (and the legs otherwise) are placed by a small damped Gauss-Newton
fit with finite differences — a few dozen forward-kinematics passes per limb, once per
picture or video — which only has to make a convincing still within the figure's limits.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from drumtutor.core.motion.pose import ScenePose
from drumtutor.core.render.drummer_scene import DrummerScene
from drumtutor.core.render.meshes import rot_x, rot_y, rot_z, translate

SEAT_TO_HIP = 0.10      # the hip joints sit this far above the seat's top
STICK_HOVER = 0.05      # tips this far above the head at rest

# Starting guesses (radians), X/Y/Z about the joint; H-Anim signs (see the drummer docs).
_START = {
    "l_hip": (-1.45, 0.0, 0.25), "r_hip": (-1.45, 0.0, -0.25),
    "l_knee": (1.6, 0.0, 0.0), "r_knee": (1.6, 0.0, 0.0),
    "l_ankle": (0.0, 0.0, 0.0), "r_ankle": (0.0, 0.0, 0.0),
    "l_shoulder": (-0.4, 0.0, 0.3), "r_shoulder": (-0.4, 0.0, -0.3),
    "l_elbow": (-1.2, 0.0, 0.0), "r_elbow": (-1.2, 0.0, 0.0),
    "l_wrist": (0.0, 0.0, 0.0), "r_wrist": (0.0, 0.0, 0.0),
}
_LIMBS = {
    "left_arm": (("l_shoulder", 3), ("l_elbow", 1), ("l_wrist", 3)),
    "right_arm": (("r_shoulder", 3), ("r_elbow", 1), ("r_wrist", 3)),
    "left_leg": (("l_hip", 3), ("l_knee", 1), ("l_ankle", 1)),
    "right_leg": (("r_hip", 3), ("r_knee", 1), ("r_ankle", 1)),
}


def euler(a: tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """Joint rotation from angles about X, Y, Z: ``Ry @ Rx @ Rz``, drumtutor.core.ik's convention."""
    return rot_y(a[1]) @ rot_x(a[0]) @ rot_z(a[2])


class _Fitter:
    def __init__(self, humanoid, pose: ScenePose, skip: set[str] = frozenset()) -> None:
        self.h = humanoid
        self.scene = DrummerScene(humanoid)
        self.pose = pose
        self.angles = {n: np.array(_START[n], dtype=float) for n in _START
                       if humanoid.has_joint(n) and n not in skip}
        for n, a in self.angles.items():
            pose.joint_rotations[humanoid.joint(n).name] = euler(a)

    def site(self, name: str) -> np.ndarray | None:
        try:
            s = self.h.site(name)
        except KeyError:
            return None
        j = s.joint or (s.segment.joint if s.segment is not None else None)
        if j is None:
            return None
        m = self.scene.joint_world(self.pose)[self.scene.joint_names.index(j.name)]
        return (m @ np.r_[s.position, 1.0])[:3]

    def joint_position(self, name: str) -> np.ndarray | None:
        if not self.h.has_joint(name):
            return None
        j = self.h.joint(name)
        m = self.scene.joint_world(self.pose)[self.scene.joint_names.index(j.name)]
        return (m @ np.r_[j.center, 1.0])[:3]

    def limits(self, name: str, axis: int) -> tuple[float, float]:
        lo, hi = self.h.joint(name).limits(axis)
        return max(lo, -np.pi), min(hi, np.pi)

    def fit(self, limb: str, residual: Callable[[], np.ndarray], iters: int = 30) -> None:
        dofs = [(n, ax) for n, k in _LIMBS[limb] if n in self.angles for ax in range(k)]
        if not dofs:
            return
        q0 = np.array([self.angles[n][ax] for n, ax in dofs])

        def set_q(q: np.ndarray) -> None:
            for (n, ax), v in zip(dofs, q, strict=True):
                lo, hi = self.limits(n, ax)
                self.angles[n][ax] = float(np.clip(v, lo, hi))
            for n in {n for n, _ in dofs}:
                self.pose.joint_rotations[self.h.joint(n).name] = euler(self.angles[n])

        def full(q: np.ndarray) -> np.ndarray:
            set_q(q)
            q_now = np.array([self.angles[n][ax] for n, ax in dofs])
            return np.r_[residual(), 0.05 * (q_now - q0)]

        q = q0.copy()
        for _ in range(iters):
            r = full(q)
            jac = np.empty((len(r), len(q)))
            for i in range(len(q)):
                dq = q.copy()
                dq[i] += 1e-4
                jac[:, i] = (full(dq) - r) / 1e-4
            step = np.linalg.solve(jac.T @ jac + 1e-3 * np.eye(len(q)), -jac.T @ r)
            q = np.array([self.angles[n][ax] for n, ax in dofs]) + step
            if np.linalg.norm(step) < 1e-5:
                break
        set_q(q)


def seated_rest_pose(humanoid, kit, time: float = 0.0) -> ScenePose:
    """The humanoid sitting on ``kit``'s throne at rest, as a ``ScenePose``."""
    if humanoid.has_joint("l_hip") and humanoid.has_joint("r_hip"):
        hips = (humanoid.joint("l_hip").center + humanoid.joint("r_hip").center) / 2.0
    else:
        lo, hi = humanoid.bounds()
        hips = np.array([(lo[0] + hi[0]) / 2, lo[1] + 0.5 * (hi[1] - lo[1]), (lo[2] + hi[2]) / 2])
    world = kit.world_matrices()
    ids = set(kit.hitpoint_ids())

    def hit(hid: str) -> np.ndarray | None:
        return kit.hitpoint_world(hid, world) if hid in ids else None

    pose = _ik_seated(humanoid, kit, hit("kick/pedal"), hit("hihat/pedal"))
    legs_done = pose is not None
    if pose is None:
        tx, _, tz = kit.throne_position
        seat = np.array([tx, kit.throne_height + SEAT_TO_HIP, tz + 0.02])
        pose = ScenePose(root=translate(seat - hips))
    pose.time = time
    leg_joints = {n for limb in ("left_leg", "right_leg") for n, _ in _LIMBS[limb]}
    fitter = _Fitter(humanoid, pose, skip=leg_joints if legs_done else set())

    # Feet: the right on the kick pedal, the left on the hi-hat pedal (unless the IK's
    # seating did it already).
    for limb, side, hid in () if legs_done else (("right_leg", "r", "kick/pedal"),
                                                 ("left_leg", "l", "hihat/pedal")):
        target = hit(hid)
        if target is None or fitter.site(f"{side}_toe_tip") is None:
            continue
        toe_goal = target + np.array([0.0, 0.02, 0.09])
        heel_goal = target + np.array([0.0, -0.03, -0.14])

        def feet(side=side, toe_goal=toe_goal, heel_goal=heel_goal) -> np.ndarray:
            return np.r_[fitter.site(f"{side}_toe_tip") - toe_goal,
                         0.5 * (fitter.site(f"{side}_heel") - heel_goal)]

        fitter.fit(limb, feet)
    # Hands: both tips just over the snare head, sticks angled up toward the drummer.
    snare = hit("snare/head")
    if snare is not None and fitter.site("l_stick_tip") is not None:
        n = kit.hitpoint_normal("snare/head", world)
        for limb, side, dx in (("left_arm", "l", 0.05), ("right_arm", "r", -0.06)):
            tip_goal = snare + STICK_HOVER * n + np.array([dx, 0.0, 0.0])
            back = np.array([np.sign(dx) * 0.45, 0.45, -1.0])
            butt_goal = tip_goal + 0.41 * back / np.linalg.norm(back)

            # Elbows hang a little out and forward of the shoulders, never behind.
            shoulder = fitter.joint_position(f"{side}_shoulder")
            elbow_goal = None if shoulder is None else \
                shoulder + np.array([np.sign(dx) * 0.10, -0.24, 0.10])

            def hands(side=side, tip_goal=tip_goal, butt_goal=butt_goal,
                      elbow_goal=elbow_goal) -> np.ndarray:
                r = [fitter.site(f"{side}_stick_tip") - tip_goal,
                     0.4 * (fitter.site(f"{side}_stick_butt") - butt_goal)]
                if elbow_goal is not None:
                    r.append(0.5 * (fitter.joint_position(f"{side}_elbow") - elbow_goal))
                return np.concatenate(r)

            fitter.fit(limb, hands)
    pose.stick_tips = stick_tips(humanoid, pose)
    return pose


def _ik_seated(humanoid, kit, kick_pedal, hihat_pedal) -> ScenePose | None:
    """Pelvis and legs from ``drumtutor.core.motion.sitting`` (the project's IK) when it can seat this
    figure; None otherwise, and the fit here does the legs."""
    try:
        from drumtutor.core.ik.skeleton import Skeleton
        from drumtutor.core.motion.sitting import seat
    except ImportError:
        return None
    try:
        skel = Skeleton.from_humanoid(humanoid)
        seated = seat(skel, float(kit.throne_height), kick_pedal, hihat_pedal,
                      np.asarray(kit.throne_position, dtype=float))
    except (KeyError, ValueError):
        return None
    rots = {name: euler(a) for name, a in skel.pose_dict(seated.angles).items()
            if np.any(a != 0.0)}
    return ScenePose(root=seated.matrix(), joint_rotations=rots)


def stick_tips(humanoid, pose: ScenePose) -> dict[str, np.ndarray]:
    """World positions of the figure's stick-tip sites ("left" / "right") in ``pose``:
    sites whose names mention a stick and a tip, on the side their name says."""
    sites = [s for s in humanoid.sites if "tip" in s.name and "stick" in s.name]
    if not sites:
        return {}
    scene = DrummerScene(humanoid)
    jw = scene.joint_world(pose)
    out = {}
    for s in sites:
        joint = s.joint or (s.segment.joint if s.segment is not None else None)
        if joint is None or joint.name not in scene.joint_names:
            continue
        m = jw[scene.joint_names.index(joint.name)]
        side = "left" if s.name.startswith("l") else "right"
        out[side] = (m @ np.r_[s.position, 1.0])[:3]
    return out
