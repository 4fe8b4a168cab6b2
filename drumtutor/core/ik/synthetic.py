"""Skeletons built in code: the benchmark arm and a full H-Anim-like humanoid.

Used by the benchmark and the tests, and as the 70+ joint figure the budget is measured
on (no such file ships with the project).  Axis conventions are the humanoid frame's
(Y up, +Z forward, +X the figure's left) with the rotation order of ``drumtutor.core.ik.fk``; for a
limb hanging along -Y a negative X angle swings it forward and a positive Z angle swings
it toward +X.

Joint ranges are rounded from the American Academy of Orthopaedic Surgeons' average
ranges of motion (Greene & Heckman, *The Clinical Measurement of Joint Motion*, 1994):
hip flexion 120 deg / extension 20 / abduction 45 / adduction 30 / rotation 45; knee
flexion 140; ankle dorsiflexion 20 / plantar flexion 50 / inversion 35 / eversion 15;
shoulder flexion 180 / extension 60 / abduction 180 / adduction 30 / internal rotation 70 /
external 90; elbow flexion 150, forearm pronation / supination 80; wrist flexion 80 /
extension 70 / radial 20 / ulnar 30; neck flexion 45 / extension 45 / lateral 45 /
rotation 80.  Spine joints share the trunk's range between them.
"""
from __future__ import annotations

import math

import numpy as np

from drumtutor.core.ik.skeleton import Skeleton

D = math.pi / 180.0
INF = math.inf

UPPER_ARM = 0.30
FOREARM = 0.27


def bench_arm(limited: bool = True) -> Skeleton:
    """The 4-DOF arm of the benchmark: shoulder Z/X/Y + elbow X, 0.30 m + 0.27 m.

    A left arm hanging along -Y from the shoulder at the origin; its effector site is
    ``tip`` (the wrist).  ``limited`` applies the ranges of motion of the module docstring;
    without it the shoulder is free and the elbow turns freely about X (still one DOF).
    The rest pose (the solve-from-rest start) has the forearm horizontal, pointing forward.
    """
    if limited:
        sh = {"llimit": [-180 * D, -70 * D, -30 * D], "ulimit": [60 * D, 90 * D, 180 * D]}
        el = {"llimit": [-150 * D, 0.0, 0.0], "ulimit": [0.0, 0.0, 0.0]}
    else:
        sh = {}
        el = {"llimit": [-INF, 0.0, 0.0], "ulimit": [INF, 0.0, 0.0]}
    joints = [
        {"name": "shoulder", "center": [0.0, 0.0, 0.0], **sh},
        {"name": "elbow", "parent": "shoulder", "center": [0.0, -UPPER_ARM, 0.0],
         "rest": [-90 * D, 0.0, 0.0], **el},
    ]
    return Skeleton.from_joints(joints, {"tip": ("elbow", [0.0, -UPPER_ARM - FOREARM, 0.0])})


def _mirror(lo: list[float], hi: list[float]) -> tuple[list[float], list[float]]:
    """Limits of the right-hand twin of a left joint: Y and Z turn the other way."""
    return [lo[0], -hi[1], -hi[2]], [hi[0], -lo[1], -lo[2]]


# Left-side ranges (radians) about X, Y, Z; the right side is mirrored.
_LIMITS: dict[str, tuple[list[float], list[float]]] = {
    "hip": ([-120 * D, -45 * D, -30 * D], [20 * D, 45 * D, 45 * D]),
    "knee": ([0.0, 0.0, 0.0], [140 * D, 0.0, 0.0]),
    "ankle": ([-20 * D, 0.0, -15 * D], [50 * D, 0.0, 35 * D]),
    "subtalar": ([0.0, -10 * D, -10 * D], [0.0, 10 * D, 10 * D]),
    "midtarsal": ([-10 * D, 0.0, 0.0], [10 * D, 0.0, 0.0]),
    "metatarsal": ([-40 * D, 0.0, 0.0], [30 * D, 0.0, 0.0]),
    "sternoclavicular": ([-10 * D, -15 * D, -10 * D], [10 * D, 15 * D, 25 * D]),
    "acromioclavicular": ([-10 * D, -10 * D, -5 * D], [10 * D, 10 * D, 10 * D]),
    "shoulder": ([-180 * D, -70 * D, -30 * D], [60 * D, 90 * D, 180 * D]),
    "elbow": ([-150 * D, -80 * D, 0.0], [0.0, 80 * D, 0.0]),
    "wrist": ([-70 * D, 0.0, -20 * D], [80 * D, 0.0, 30 * D]),
    "finger": ([0.0, 0.0, 0.0], [90 * D, 0.0, 0.0]),
}
_NECK = ([-45 * D / 7, -80 * D / 7, -45 * D / 7], [45 * D / 7, 80 * D / 7, 45 * D / 7])
_SPINE_L = ([-60 * D / 5, -5 * D / 5, -25 * D / 5], [25 * D / 5, 5 * D / 5, 25 * D / 5])
_SPINE_T = ([-20 * D / 12, -35 * D / 12, -10 * D / 12], [10 * D / 12, 35 * D / 12, 10 * D / 12])


def humanoid(full: bool = True) -> Skeleton:
    """A seated-drummer-sized (1.75 m) H-Anim figure with sticks and feet sites.

    ``full=True``: 79 joints in the H-Anim 1.1 LOA-2 pattern (5 lumbar, 12 thoracic and 7
    cervical vertebrae, clavicles, feet in four joints, three joints per finger).
    ``full=False``: the thesis's 16-joint reduction of it (``drumtutor.core.ik.skeleton.THESIS_JOINTS``).
    Sites: ``l_stick_tip``/``r_stick_tip`` (41 cm sticks held pointing forward),
    ``l_toe_tip``/``r_toe_tip`` and ``l_heel``/``r_heel``.
    """
    joints: list[dict[str, object]] = []

    def add(name: str, parent: str | None, center: tuple[float, float, float],
            limits: tuple[list[float], list[float]] | None = None,
            rest: tuple[float, float, float] | None = None) -> None:
        spec: dict[str, object] = {"name": name, "parent": parent, "center": list(center)}
        if limits is not None:
            spec["llimit"], spec["ulimit"] = limits
        if rest is not None:
            spec["rest"] = list(rest)
        joints.append(spec)

    add("HumanoidRoot", None, (0.0, 0.95, 0.0))
    add("sacroiliac", "HumanoidRoot", (0.0, 0.98, -0.02), _SPINE_L)
    # The lumbar and thoracic spine rises from the sacroiliac to the base of the neck.
    parent = "sacroiliac"
    for i, name in enumerate(["vl5", "vl4", "vl3", "vl2", "vl1"]):
        add(name, parent, (0.0, 1.02 + 0.035 * i, -0.03), _SPINE_L)
        parent = name
    for i in range(12):
        name = f"vt{12 - i}"
        add(name, parent, (0.0, 1.20 + 0.022 * i, -0.035 + 0.001 * i), _SPINE_T)
        parent = name
    for i in range(7):
        name = f"vc{7 - i}"
        add(name, parent, (0.0, 1.47 + 0.018 * i, -0.02), _NECK)
        parent = name
    add("skullbase", "vc1", (0.0, 1.60, -0.01), _NECK)
    for side, sx in (("l", 1.0), ("r", -1.0)):
        def lim(kind: str, sx: float = sx) -> tuple[list[float], list[float]]:
            lo, hi = _LIMITS[kind]
            return (list(lo), list(hi)) if sx > 0 else _mirror(lo, hi)

        add(f"{side}_hip", "sacroiliac", (0.09 * sx, 0.92, 0.0), lim("hip"))
        add(f"{side}_knee", f"{side}_hip", (0.095 * sx, 0.49, 0.01), lim("knee"))
        add(f"{side}_ankle", f"{side}_knee", (0.10 * sx, 0.07, -0.01), lim("ankle"))
        add(f"{side}_subtalar", f"{side}_ankle", (0.10 * sx, 0.05, -0.02), lim("subtalar"))
        add(f"{side}_midtarsal", f"{side}_subtalar", (0.10 * sx, 0.05, 0.04), lim("midtarsal"))
        add(f"{side}_metatarsal", f"{side}_midtarsal", (0.10 * sx, 0.02, 0.15),
            lim("metatarsal"))
        add(f"{side}_sternoclavicular", "vt1", (0.03 * sx, 1.44, 0.03), lim("sternoclavicular"))
        add(f"{side}_acromioclavicular", f"{side}_sternoclavicular", (0.16 * sx, 1.46, -0.01),
            lim("acromioclavicular"))
        add(f"{side}_shoulder", f"{side}_acromioclavicular", (0.19 * sx, 1.43, -0.01),
            lim("shoulder"))
        add(f"{side}_elbow", f"{side}_shoulder", (0.19 * sx, 1.43 - UPPER_ARM, -0.01),
            lim("elbow"), rest=(-90 * D, 0.0, 0.0))
        wy = 1.43 - UPPER_ARM - FOREARM
        add(f"{side}_wrist", f"{side}_elbow", (0.19 * sx, wy, -0.01), lim("wrist"))
        # Fingers: thumb to little finger, three joints each, hanging below the palm.
        for f, fname in enumerate(["thumb", "index", "middle", "ring", "pinky"]):
            fx = (0.19 + (0.03 if f == 0 else -0.015 * (f - 1) + 0.02)) * sx
            fz = 0.03 if f == 0 else 0.0
            fparent = f"{side}_wrist"
            for k in range(3):
                name = f"{side}_{fname}{k + 1}"
                y0 = wy - (0.03 if f == 0 else 0.09) - 0.03 * k
                add(name, fparent, (fx, y0, fz - 0.01), lim("finger"))
                fparent = name
    hand_len = 0.08
    sites: dict[str, tuple[str, list[float]]] = {}
    for side, sx in (("l", 1.0), ("r", -1.0)):
        grip = np.array([0.19 * sx, 1.43 - UPPER_ARM - FOREARM - hand_len, -0.01])
        # The stick is held a quarter from its butt and points forward in the zero pose.
        sites[f"{side}_stick_tip"] = (f"{side}_wrist", list(grip + [0.0, 0.0, 0.41 * 0.75]))
        sites[f"{side}_toe_tip"] = (f"{side}_metatarsal", [0.10 * sx, 0.015, 0.21])
        sites[f"{side}_heel"] = (f"{side}_subtalar", [0.10 * sx, 0.01, -0.07])
    skel = Skeleton.from_joints(joints, sites)
    if full:
        return skel
    from drumtutor.core.ik.skeleton import THESIS_JOINTS

    keep = [next(n for n in g if skel.has_joint(n)) for g in THESIS_JOINTS]
    return skel.reduced(keep)
