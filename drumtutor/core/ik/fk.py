"""Forward kinematics of the IK skeleton, compiled with numba.

Rotation convention (the whole of ``drumtutor.core.ik``): a joint's state is three Euler angles
``(ax, ay, az)`` about its local X, Y, Z axes (the columns of the ``(J, 3)`` pose array, in
the order H-Anim uses for ``llimit``/``ulimit``/``stiffness``).  They are applied Z first,
then X, then Y -- the thesis's order (SPEC §9) and the kit's (``Ry @ Rx @ Rz``):

    L = Ry(ay) @ Rx(ax) @ Rz(az)

In the zero pose every joint frame is aligned with the humanoid frame, so a joint's world
rotation is the product of the local rotations from the root down, and its world centre is
``pos[parent] + rot[parent] @ offset[j]``.

The 3x3 algebra is written out by hand: inside ``njit`` ``@``/``np.dot``/``np.linalg``
need scipy's BLAS, and for 3x3 the hand-written form is faster anyway.
"""
from __future__ import annotations

import math

import numpy as np

from drumtutor.core.compiled import aot
from drumtutor.core.compiled.lazyjit import njit


@njit(cache=True, inline="always")
def euler_matrix(ax: float, ay: float, az: float, out: np.ndarray) -> None:
    """Write ``Ry(ay) @ Rx(ax) @ Rz(az)`` into ``out`` (3x3)."""
    cx = math.cos(ax)
    sx = math.sin(ax)
    cy = math.cos(ay)
    sy = math.sin(ay)
    cz = math.cos(az)
    sz = math.sin(az)
    out[0, 0] = cy * cz + sy * sx * sz
    out[0, 1] = -cy * sz + sy * sx * cz
    out[0, 2] = sy * cx
    out[1, 0] = cx * sz
    out[1, 1] = cx * cz
    out[1, 2] = -sx
    out[2, 0] = -sy * cz + cy * sx * sz
    out[2, 1] = sy * sz + cy * sx * cz
    out[2, 2] = cy * cx


@njit(cache=True, inline="always")
def matmul3(a: np.ndarray, b: np.ndarray, out: np.ndarray) -> None:
    """``out = a @ b`` for 3x3 (``out`` must not alias ``a`` or ``b``)."""
    for i in range(3):
        a0 = a[i, 0]
        a1 = a[i, 1]
        a2 = a[i, 2]
        out[i, 0] = a0 * b[0, 0] + a1 * b[1, 0] + a2 * b[2, 0]
        out[i, 1] = a0 * b[0, 1] + a1 * b[1, 1] + a2 * b[2, 1]
        out[i, 2] = a0 * b[0, 2] + a1 * b[1, 2] + a2 * b[2, 2]


@njit(cache=True)
def fk_all(parent, offset, angles, root_rot, root_pos, out_pos, out_rot):
    """World centre ``out_pos (J, 3)`` and rotation ``out_rot (J, 3, 3)`` of every joint.

    ``root_rot``/``root_pos`` place the humanoid frame in the world
    (``x_world = root_rot @ x + root_pos``).  Parents must come before their children.
    """
    n = parent.shape[0]
    loc = np.empty((3, 3))
    for j in range(n):
        euler_matrix(angles[j, 0], angles[j, 1], angles[j, 2], loc)
        p = parent[j]
        if p < 0:
            pr = root_rot
            o0 = root_pos[0]
            o1 = root_pos[1]
            o2 = root_pos[2]
        else:
            pr = out_rot[p]
            o0 = out_pos[p, 0]
            o1 = out_pos[p, 1]
            o2 = out_pos[p, 2]
        v0 = offset[j, 0]
        v1 = offset[j, 1]
        v2 = offset[j, 2]
        out_pos[j, 0] = o0 + pr[0, 0] * v0 + pr[0, 1] * v1 + pr[0, 2] * v2
        out_pos[j, 1] = o1 + pr[1, 0] * v0 + pr[1, 1] * v1 + pr[1, 2] * v2
        out_pos[j, 2] = o2 + pr[2, 0] * v0 + pr[2, 1] * v1 + pr[2, 2] * v2
        matmul3(pr, loc, out_rot[j])


@njit(cache=True)
def joint_world(parent, offset, angles, root_rot, root_pos, j, stack, out_pos, out_rot):
    """World centre and rotation of joint ``j`` only, walking its ancestors.

    ``stack`` is int scratch of length >= depth; ``out_pos (3,)`` and ``out_rot (3, 3)``
    receive the result.  ``j = -1`` gives the root transform itself.
    """
    depth = 0
    k = j
    while k >= 0:
        stack[depth] = k
        depth += 1
        k = parent[k]
    for i in range(3):
        out_pos[i] = root_pos[i]
        for c in range(3):
            out_rot[i, c] = root_rot[i, c]
    loc = np.empty((3, 3))
    tmp = np.empty((3, 3))
    for d in range(depth - 1, -1, -1):
        k = stack[d]
        v0 = offset[k, 0]
        v1 = offset[k, 1]
        v2 = offset[k, 2]
        p0 = out_pos[0] + out_rot[0, 0] * v0 + out_rot[0, 1] * v1 + out_rot[0, 2] * v2
        p1 = out_pos[1] + out_rot[1, 0] * v0 + out_rot[1, 1] * v1 + out_rot[1, 2] * v2
        p2 = out_pos[2] + out_rot[2, 0] * v0 + out_rot[2, 1] * v1 + out_rot[2, 2] * v2
        out_pos[0] = p0
        out_pos[1] = p1
        out_pos[2] = p2
        euler_matrix(angles[k, 0], angles[k, 1], angles[k, 2], loc)
        matmul3(out_rot, loc, tmp)
        for i in range(3):
            for c in range(3):
                out_rot[i, c] = tmp[i, c]


def forward_batch(parent, offset, poses, root_rot=None, root_pos=None
                  ) -> tuple[np.ndarray, np.ndarray]:
    """``fk_all`` for many poses at once in numpy: ``(pos (F, J, 3), rot (F, J, 3, 3))``
    for ``poses (F, J, 3)``. The same products in the same order as the kernel, so the
    same numbers, without loading numba (drumtutor.core.compiled.lazyjit)."""
    pos, rot = forward_rows(parent, offset, poses, root_rot, root_pos)
    # C order, as the kernels' outputs: a kernel given these later needs no new layout.
    return (np.ascontiguousarray(pos.transpose(2, 0, 1)),
            np.ascontiguousarray(rot.transpose(3, 0, 1, 2)))


def forward_rows(parent, offset, poses, root_rot=None, root_pos=None
                 ) -> tuple[np.ndarray, np.ndarray]:
    """``forward_batch`` frames last: ``(pos (J, 3, F), rot (J, 3, 3, F))``. One joint at
    a time, every matrix entry a row over all frames (contiguous: numpy streams it)."""
    poses = np.asarray(poses, dtype=np.float64)
    parent = np.asarray(parent)
    offset = np.asarray(offset, dtype=np.float64)
    rr = np.eye(3) if root_rot is None else np.asarray(root_rot, dtype=np.float64)
    rp = np.zeros(3) if root_pos is None else np.asarray(root_pos, dtype=np.float64)
    n, nj = poses.shape[0], parent.shape[0]
    ang = np.ascontiguousarray(poses.transpose(1, 2, 0))  # (J, 3, F)
    c, s = np.cos(ang), np.sin(ang)
    pos = np.empty((nj, 3, n))
    rot = np.empty((nj, 3, 3, n))
    loc = np.empty((3, 3, n))
    root_r = [[np.full(n, rr[i, k]) for k in range(3)] for i in range(3)]
    root_p = [np.full(n, rp[i]) for i in range(3)]
    for j in range(nj):
        cx, cy, cz = c[j, 0], c[j, 1], c[j, 2]
        sx, sy, sz = s[j, 0], s[j, 1], s[j, 2]
        loc[0, 0] = cy * cz + sy * sx * sz
        loc[0, 1] = -cy * sz + sy * sx * cz
        loc[0, 2] = sy * cx
        loc[1, 0] = cx * sz
        loc[1, 1] = cx * cz
        loc[1, 2] = -sx
        loc[2, 0] = -sy * cz + cy * sx * sz
        loc[2, 1] = sy * sz + cy * sx * cz
        loc[2, 2] = cy * cx
        p = int(parent[j])
        pr, o = (root_r, root_p) if p < 0 else (rot[p], pos[p])
        v0, v1, v2 = offset[j, 0], offset[j, 1], offset[j, 2]
        for i in range(3):
            a0, a1, a2 = pr[i][0], pr[i][1], pr[i][2]
            pos[j, i] = o[i] + a0 * v0 + a1 * v1 + a2 * v2
            for k in range(3):
                rot[j, i, k] = a0 * loc[0, k] + a1 * loc[1, k] + a2 * loc[2, k]
    return pos, rot


def forward(
    parent: np.ndarray,
    offset: np.ndarray,
    angles: np.ndarray,
    root_rot: np.ndarray | None = None,
    root_pos: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Python entry: ``(pos (J, 3), rot (J, 3, 3))`` for a pose ``angles (J, 3)``."""
    n = parent.shape[0]
    rr = np.eye(3) if root_rot is None else np.ascontiguousarray(root_rot, dtype=np.float64)
    rp = np.zeros(3) if root_pos is None else np.ascontiguousarray(root_pos, dtype=np.float64)
    run = aot.compiled_or_loaded("fk_all", fk_all)
    if run is None:  # the same numbers in numpy: numba is not worth loading for one pose
        pos, rot = forward_batch(parent, offset, np.asarray(angles, dtype=np.float64)[None],
                                 rr, rp)
        return pos[0], rot[0]
    pos = np.empty((n, 3))
    rot = np.empty((n, 3, 3))
    run(
        np.ascontiguousarray(parent, dtype=np.int32),
        np.ascontiguousarray(offset, dtype=np.float64),
        np.ascontiguousarray(angles, dtype=np.float64),
        rr,
        rp,
        pos,
        rot,
    )
    return pos, rot


def euler_to_matrix(angles: np.ndarray) -> np.ndarray:
    """``Ry @ Rx @ Rz`` for ``angles (..., 3)`` = (ax, ay, az); numpy, for callers and tests."""
    a = np.asarray(angles, dtype=np.float64)
    cx, cy, cz = np.cos(a[..., 0]), np.cos(a[..., 1]), np.cos(a[..., 2])
    sx, sy, sz = np.sin(a[..., 0]), np.sin(a[..., 1]), np.sin(a[..., 2])
    out = np.empty(a.shape[:-1] + (3, 3))
    out[..., 0, 0] = cy * cz + sy * sx * sz
    out[..., 0, 1] = -cy * sz + sy * sx * cz
    out[..., 0, 2] = sy * cx
    out[..., 1, 0] = cx * sz
    out[..., 1, 1] = cx * cz
    out[..., 1, 2] = -sx
    out[..., 2, 0] = -sy * cz + cy * sx * sz
    out[..., 2, 1] = sy * sz + cy * sx * cz
    out[..., 2, 2] = cy * cx
    return out
