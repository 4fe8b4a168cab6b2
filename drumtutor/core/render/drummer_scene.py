"""The drummer: the humanoid's segment meshes uploaded once, posed per frame by one
model matrix per segment computed from the joint tree.

Forward kinematics from H-Anim's conventions: every joint's ``center`` is absolute in the
zero pose and all zero-pose joint frames share the humanoid's axes, so a joint's world
transform is ``W_parent @ T(c) @ R @ T(-c)``; the segment attached to the joint moves with
it. The zero pose (all rotations identity) draws the meshes exactly as stored.
"""
from __future__ import annotations

import numpy as np

from drumtutor.core.motion.pose import ScenePose
from drumtutor.core.render.materials import Material
from drumtutor.core.render.meshes import Mesh
from drumtutor.core.render.scene import Batch


def _segment_material(m) -> Material:
    spec = float(np.mean(m.specular)) if m.specular is not None else 0.0
    shin = max(2.0, float(m.shininess) * 128.0)
    return Material(tuple(float(c) for c in m.diffuse), specular=min(1.0, spec + 0.05),
                    shininess=shin)


class DrummerScene:
    """Joint tree flattened to arrays (parent before child) for a cheap per-frame pose."""

    def __init__(self, humanoid) -> None:
        self.humanoid = humanoid
        joints = [j for j, _ in humanoid.iter_joints()]
        self.joint_names = [j.name for j in joints]
        index = {id(j): i for i, j in enumerate(joints)}
        self.parent = np.array([index.get(id(j.parent), -1) if j.parent is not None else -1
                                for j in joints], dtype=np.int64)
        self.centers = np.array([np.asarray(j.center, dtype=np.float64) for j in joints]
                                ).reshape(-1, 3)
        self.segment_names: list[str] = []
        self.segment_joint: list[int] = []
        for seg in humanoid.segments:
            if not seg.meshes:
                continue
            self.segment_names.append(seg.name)
            j = seg.joint
            self.segment_joint.append(index[id(j)] if j is not None and id(j) in index else -1)

    def batch(self) -> Batch:
        b = Batch()
        for name in self.segment_names:
            seg = self.humanoid.segment(name)
            o = b.add_object(name)
            for m in seg.meshes:
                mesh = Mesh(m.positions, m.normals, m.triangles)
                b.add(o, mesh, _segment_material(m))
        return b

    @property
    def triangle_count(self) -> int:
        return sum(self.humanoid.segment(n).triangle_count for n in self.segment_names)

    def joint_world(self, pose: ScenePose) -> np.ndarray:
        """(J, 4, 4) world matrix of every joint (humanoid frame -> world)."""
        n = len(self.joint_names)
        out = np.empty((n, 4, 4))
        rots = pose.joint_rotations
        for i in range(n):
            c = self.centers[i]
            local = np.eye(4)
            r = rots.get(self.joint_names[i])
            if r is not None:
                r = np.asarray(r, dtype=np.float64)
                local[:3, :3] = r
                local[:3, 3] = c - r @ c
            p = self.parent[i]
            out[i] = (out[p] if p >= 0 else pose.root) @ local
        return out

    def segment_matrices(self, pose: ScenePose) -> list[np.ndarray]:
        """Model matrix of each drawn segment, in ``segment_names`` order."""
        given = pose.segment_matrices or {}
        need_fk = any(name not in given for name in self.segment_names)
        jw = self.joint_world(pose) if need_fk else None
        out = []
        for name, j in zip(self.segment_names, self.segment_joint, strict=True):
            if name in given:
                out.append(np.asarray(given[name], dtype=np.float64))
            elif j >= 0:
                out.append(jw[j])
            else:
                out.append(np.asarray(pose.root, dtype=np.float64))
        return out

    def hands_world(self, pose: ScenePose) -> list[np.ndarray]:
        """World positions of the wrists (for framing), when the figure has them."""
        pts = []
        jw = None
        for name in ("l_wrist", "r_wrist", "skullbase"):
            if name in self.joint_names:
                jw = self.joint_world(pose) if jw is None else jw
                i = self.joint_names.index(name)
                pts.append((jw[i] @ np.r_[self.centers[i], 1.0])[:3])
        return pts
