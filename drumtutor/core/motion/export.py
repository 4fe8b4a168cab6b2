"""The performance as data: the figure's motion sampled at a frame rate,
written as BVH (skeleton + joint rotations per frame, for Blender and other animation
tools) or as JSON (world positions of every joint and both sticks' ends per frame, the
strokes, and the kit's parts as simple shapes), so others can check, study or reuse it.

Frames and units: the kit's frame, metres, Y up, the drummer facing +Z, +X on the
drummer's left (H-Anim's axes).  BVH: the IK skeleton's joints in their tree order; every
joint's rotation is the IK's ``Ry(ay) @ Rx(ax) @ Rz(az)`` (``drumtutor.core.ik.fk``), so the channels
are ``Yrotation Xrotation Zrotation`` in degrees (the BVH convention: the first listed is
the outermost factor); the root adds ``Xposition Yposition Zposition``, the world position
of its centre (its OFFSET is zero).  Each leaf ends in an End Site at the figure's site on
it (the stick tip on a wrist, the toe on an ankle).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

FORMAT = "drumtutor-motion"
VERSION = 1


@dataclass
class Frames:
    times: np.ndarray  # (F,)
    angles: np.ndarray  # (F, J, 3)
    pos: np.ndarray  # (F, J, 3) world joint centres
    rot: np.ndarray  # (F, J, 3, 3) world joint rotations


def frame_times(seconds: float, fps: float) -> np.ndarray:
    """Frame k at k / fps, for every frame that starts before ``seconds``."""
    n = max(1, math.ceil(seconds * fps - 1e-9))
    return np.arange(n) / float(fps)


def sample(perf, fps: float, seconds: float) -> Frames:
    times = frame_times(seconds, fps)
    angles = perf.angles_many(times)
    pos = np.empty(angles.shape)
    rot = np.empty((*angles.shape[:2], 3, 3))
    for f in range(len(times)):
        pos[f], rot[f] = perf.rig.forward(angles[f])
    return Frames(times, angles, pos, rot)


def joint_names(perf) -> list[str]:
    """The exported joint names: the figure's own (its file's) where fitting renamed a
    joint, the role name for a joint fitting added."""
    fig = perf.rig.figure
    out = []
    for n in perf.rig.skel.names:
        src = fig.source_name(n) if fig is not None else n
        out.append(src or n)
    return out


# ---- BVH --------------------------------------------------------------------------------
def _euler_yxz(r: np.ndarray) -> tuple[float, float, float]:
    """(ax, ay, az) with ``r = Ry(ay) @ Rx(ax) @ Rz(az)``."""
    ax = math.asin(max(-1.0, min(1.0, -float(r[1, 2]))))
    ay = math.atan2(float(r[0, 2]), float(r[2, 2]))
    az = math.atan2(float(r[1, 0]), float(r[1, 1]))
    return ax, ay, az


def _end_site(skel, j: int) -> np.ndarray:
    sites = [(nm, skel.site_offset[s]) for s, nm in enumerate(skel.site_names)
             if skel.site_joint[s] == j]
    for want in ("stick_tip", "toe_tip", "skull_tip"):
        for nm, off in sites:
            if nm.endswith(want):
                return off
    if sites:
        return sites[0][1]
    p = int(skel.parent[j])
    d = skel.offset[j] if p >= 0 else np.array([0.0, 0.1, 0.0])
    n = float(np.linalg.norm(d))
    return d / n * 0.05 if n > 1e-9 else np.array([0.0, 0.05, 0.0])


def _fmt(v: float, digits: int) -> str:
    s = f"{v:.{digits}f}".rstrip("0").rstrip(".")
    return "0" if s in ("", "-0") else s


def bvh_text(perf, frames: Frames, fps: float) -> str:
    skel = perf.rig.skel
    names = joint_names(perf)
    kids: dict[int, list[int]] = {}
    roots = []
    for j, p in enumerate(skel.parent):
        (kids.setdefault(int(p), []) if p >= 0 else roots).append(j)
    if len(roots) != 1:
        raise ValueError("a BVH skeleton has one root")
    order: list[int] = []
    lines = ["HIERARCHY"]

    def vec(v) -> str:
        return " ".join(_fmt(float(x), 6) for x in v)

    def write(j: int, depth: int) -> None:
        ind = "\t" * depth
        order.append(j)
        if depth == 0:
            lines.append(f"ROOT {names[j]}")
            lines.append(f"{ind}{{")
            lines.append(f"{ind}\tOFFSET 0 0 0")
            lines.append(f"{ind}\tCHANNELS 6 Xposition Yposition Zposition "
                         "Yrotation Xrotation Zrotation")
        else:
            lines.append(f"{ind}JOINT {names[j]}")
            lines.append(f"{ind}{{")
            lines.append(f"{ind}\tOFFSET {vec(skel.offset[j])}")
            lines.append(f"{ind}\tCHANNELS 3 Yrotation Xrotation Zrotation")
        children = kids.get(j, [])
        for c in children:
            write(c, depth + 1)
        if not children:
            lines.append(f"{ind}\tEnd Site")
            lines.append(f"{ind}\t{{")
            lines.append(f"{ind}\t\tOFFSET {vec(_end_site(skel, j))}")
            lines.append(f"{ind}\t}}")
        lines.append(f"{ind}}}")

    write(roots[0], 0)
    lines += ["MOTION", f"Frames: {len(frames.times)}", f"Frame Time: {1.0 / fps:.8f}"]
    root = roots[0]
    for f in range(len(frames.times)):
        vals = [*frames.pos[f, root]]
        ax, ay, az = _euler_yxz(frames.rot[f, root])
        vals_deg = [math.degrees(ay), math.degrees(ax), math.degrees(az)]
        row = [_fmt(v, 6) for v in vals] + [_fmt(v, 5) for v in vals_deg]
        for j in order[1:]:
            ax, ay, az = frames.angles[f, j]
            row += [_fmt(math.degrees(v), 5) for v in (ay, ax, az)]
        lines.append(" ".join(row))
    return "\n".join(lines) + "\n"


# ---- JSON -------------------------------------------------------------------------------
def _r(v, digits: int = 6) -> list[float]:
    return [round(float(x), digits) for x in np.asarray(v).reshape(-1)]


def kit_shapes(kit) -> list[dict]:
    """Every part as the collision model's simple shapes (``drumtutor.core.motion.collide``), in the
    kit frame: capsules (ends ``a``, ``b`` and a radius) and capped cylinders (``centre``,
    unit ``axis``, radius, ``height``)."""
    from drumtutor.core.motion.collide import CAPSULE
    from drumtutor.core.motion.collide import kit_shapes as collision_shapes

    out = []
    for s in collision_shapes(kit):
        rec = {"name": s.name, "part": s.part, "role": s.role}
        if s.kind == CAPSULE:
            rec.update(shape="capsule", a=_r(s.a), b=_r(s.b), radius=round(float(s.radius), 6))
        else:
            rec.update(shape="cylinder", centre=_r(s.a), axis=_r(s.b),
                       radius=round(float(s.radius), 6), height=round(2.0 * float(s.half), 6))
        out.append(rec)
    return out


def json_data(perf, frames: Frames, fps: float) -> dict:
    skel = perf.rig.skel
    names = joint_names(perf)
    fig = perf.rig.figure
    kit = fig.fit_kit(perf.kit) if fig is not None else perf.kit
    m = kit.world_matrices()
    out_frames = []
    for f, t in enumerate(frames.times):
        sticks = {}
        for side, key in (("LH", "left"), ("RH", "right")):
            butt, tip = perf.rig.stick(frames.angles[f], side)
            sticks[key] = {"butt": _r(butt), "tip": _r(tip)}
        out_frames.append({"time": round(float(t), 9),
                           "joints": [_r(p) for p in frames.pos[f]], "sticks": sticks})
    strokes = [{"time": round(s.time, 9), "hitpoint": s.hitpoint, "limb": s.limb,
                "kind": s.kind, "velocity": s.velocity,
                "position": _r(kit.hitpoint_world(s.hitpoint, m))} for s in perf.strokes]
    return {
        "format": FORMAT, "version": VERSION,
        "song": perf.song.title, "kit": perf.kit.name,
        "drummer": fig.name if fig is not None else "default drummer",
        "tempo": perf.tempo, "fps": fps, "frame_time": 1.0 / fps,
        "units": "metres; kit frame: Y up, the drummer faces +Z, +X is the drummer's left",
        "joints": names, "parents": [int(p) for p in skel.parent],
        "frames": out_frames, "strokes": strokes, "kit_shapes": kit_shapes(kit),
    }
