"""Seating the drummer (SPEC §7 'Legs'): pelvis on the stool, feet on the
pedals by IK with a foot-orientation goal.

Frames: the kit's frame has its origin on the floor below the seat centre, Y up, the
drummer facing +Z and +X on the drummer's left -- the humanoid frame's axes, so the root
transform is a pure translation (the figure sits upright).

Each leg is solved hip -> toe tip with two goals: the toe tip on the pedal point, and the
foot's heel -> toe axis along the pedal board (pointing from the hip toward the pedal,
rising at the angle that puts the heel on the heel plate at floor level).  Without the
orientation goal the knee may bend the wrong way and the heel end under the pedal (the
thesis's finding, SPEC §7).  The solve starts from a sitting guess (thighs horizontal,
shanks vertical), so the knee stays up and forward; the knee's limits forbid bending it
backwards.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from drumtutor.core.ik.skeleton import RootTransform, Skeleton
from drumtutor.core.ik.solver import DEFAULT_METHOD, FrameSolver

# Hip joint centres sit this far above the seat surface (ischial tuberosities below them)
# and this far in front of the seat centre.
HIP_ABOVE_SEAT = 0.08
HIP_FORWARD = 0.04
# The steepest pedal board the foot follows; real footboards rise about 10-25 degrees.
MAX_BOARD_ANGLE = math.radians(30.0)
# Where a foot rests when the kit has no pedal for it: this far in front of its hip.
FREE_FOOT_FORWARD = 0.42
FOOT_WEIGHT = 0.3  # metres of toe error one unit of foot-direction error is worth
FOOT_WEIGHT_FINAL = 0.01  # ... in the final stage, where the toe on the pedal comes first


@dataclass
class SeatedPose:
    """The seated drummer: ``angles (J, 3)`` of the IK skeleton and the root transform
    that places the humanoid frame in the kit's frame."""

    angles: np.ndarray
    root: RootTransform
    toe_error: dict[str, float] = field(default_factory=dict)  # metres, per side "l"/"r"
    foot_angle_error: dict[str, float] = field(default_factory=dict)  # radians

    def matrix(self) -> np.ndarray:
        return self.root.matrix()


def _site_abs(skel: Skeleton, name: str, centers: np.ndarray) -> np.ndarray:
    j, off = skel.site(name)
    return centers[j] + off


def _rigid_feet(skel: Skeleton, chains: list) -> Skeleton:
    """A copy of ``skel`` whose feet only pitch at the ankle while seating: ankle roll and
    twist and every joint below the ankle are held, so the sole stays level across (a
    direction goal alone leaves the roll free, and the solver would spend it on the toe
    position, tilting the sole to its limit)."""
    stiff = skel.stiffness.copy()
    for ch in chains:
        names = [skel.names[j] for j in ch.joints]
        ankle = next((k for k, n in enumerate(names) if n.endswith("_ankle")), None)
        if ankle is None:
            continue
        stiff[ch.joints[ankle], 1:] = 0.0
        stiff[ch.joints[ankle + 1:]] = 0.0
    return replace(skel, stiffness=stiff)


def seat(
    skel: Skeleton,
    stool_height: float,
    kick_pedal: np.ndarray | None,
    hihat_pedal: np.ndarray | None,
    stool_position: np.ndarray | None = None,
    *,
    pose: np.ndarray | None = None,
    hip_above_seat: float = HIP_ABOVE_SEAT,
    hip_forward: float = HIP_FORWARD,
    method: str = DEFAULT_METHOD,
) -> SeatedPose:
    """Seat the figure of ``skel`` (needs ``l_/r_hip``, ``l_/r_knee``, ``l_/r_toe_tip`` and
    ``l_/r_heel``) on a stool of seat height ``stool_height`` (m) whose centre is above
    ``stool_position`` (kit frame, on the floor; default the origin).  The right foot goes
    on ``kick_pedal``, the left on ``hihat_pedal`` (kit-frame points where the toe tip
    rests; None: that foot rests flat on the floor in front of its hip).
    ``pose`` gives the angles of the joints outside the legs (default: rest pose).
    """
    for name in ("l_hip", "r_hip", "l_knee", "r_knee"):
        skel.index(name)
    for name in ("l_toe_tip", "r_toe_tip", "l_heel", "r_heel"):
        skel.site(name)
    if not (np.isfinite(stool_height) and stool_height > 0.0):
        raise ValueError("stool height must be a positive number of metres")
    base = np.zeros(3) if stool_position is None else np.asarray(stool_position, float).reshape(3)
    centers = skel.zero_centers()
    hips0 = 0.5 * (centers[skel.index("l_hip")] + centers[skel.index("r_hip")])
    want = base + np.array([0.0, stool_height + hip_above_seat, hip_forward])
    root = RootTransform(np.eye(3), want - hips0)

    start = (skel.rest if pose is None else np.asarray(pose, float).reshape(len(skel), 3)).copy()
    # Sitting guess: thighs forward and level, shanks hanging, feet flat.  Joint signs are
    # H-Anim's: hip flexion is -X, knee flexion +X (drumtutor.core.hanim.drummer documents them).
    for side in ("l", "r"):
        start[skel.index(f"{side}_hip")] = [-math.pi / 2, 0.0, 0.0]
        start[skel.index(f"{side}_knee")] = [math.pi / 2, 0.0, 0.0]
        if skel.has_joint(f"{side}_ankle"):
            start[skel.index(f"{side}_ankle")] = 0.0
    start = skel.clamp(start)

    chains = []
    axes = []
    targets = np.zeros((2, 3))
    dirs = np.zeros((2, 3))
    for t, (side, pedal) in enumerate((("r", kick_pedal), ("l", hihat_pedal))):
        ch = skel.chain(f"{side}_hip", f"{side}_toe_tip")
        toe0 = _site_abs(skel, f"{side}_toe_tip", centers)
        heel0 = _site_abs(skel, f"{side}_heel", centers)
        foot = toe0 - heel0
        length = float(np.linalg.norm(foot))
        # The foot axis in the toe's joint frame: in the zero pose every frame is aligned
        # with the humanoid frame.
        axes.append(foot / length)
        hip_w = centers[skel.index(f"{side}_hip")] + root.position
        if pedal is None:
            p = np.array([hip_w[0], toe0[1] + base[1], hip_w[2] + FREE_FOOT_FORWARD])
        else:
            p = np.asarray(pedal, float).reshape(3)
            if not np.all(np.isfinite(p)):
                raise ValueError("pedal positions must be finite")
        flat = p - hip_w
        flat[1] = 0.0
        nf = float(np.linalg.norm(flat))
        flat = flat / nf if nf > 1e-9 else np.array([0.0, 0.0, 1.0])
        # Slope the heel -> toe axis so the heel rests at floor level (the heel site's
        # zero-pose height is its height above the sole).
        rise = (p[1] - base[1] - heel0[1]) / length
        pitch = float(np.clip(math.asin(float(np.clip(rise, -1.0, 1.0))), 0.0, MAX_BOARD_ANGLE))
        dirs[t] = math.cos(pitch) * flat + math.sin(pitch) * np.array([0.0, 1.0, 0.0])
        targets[t] = p
        chains.append(ch)
    legs = _rigid_feet(skel, chains)
    # Stage 1 weighs the foot direction heavily, which settles knee and heel in the right
    # place; stage 2, started there, puts the toe on the pedal even where the pedal is too
    # close or too high for the foot to lie flat on it (the heel then lifts a little, as in
    # heel-up playing) while the direction stays as close as the limits allow.
    angles = start
    for weight in (FOOT_WEIGHT, FOOT_WEIGHT_FINAL):
        solver = FrameSolver(legs, chains, axes, [weight, weight], root=root, method=method)
        angles = solver.solve(targets, dirs, pose=angles, from_rest=False)
    info = solver.info
    return SeatedPose(
        angles=angles,
        root=root,
        toe_error={"r": float(info[0, 0]), "l": float(info[1, 0])},
        foot_angle_error={"r": float(info[0, 1]), "l": float(info[1, 1])},
    )
