"""Small numba kernels both solvers share: forward kinematics along one chain, the world
axis of one Euler degree of freedom, goal cost and errors.

A chain is a path of joints ``chain[0..n-1]`` (base first); ``P_pos``/``P_rot`` is the world
transform of the base's parent (the part of the body that does not move).  Scratch:
``cpos (n, 3)`` joint centres, ``crot (n + 1, 3, 3)`` with ``crot[k]`` the world rotation of
chain joint k's *parent* frame and ``crot[n]`` the effector joint's own rotation.
"""
from __future__ import annotations

import math

import numpy as np

from drumtutor.core.compiled.lazyjit import njit
from drumtutor.core.ik.fk import euler_matrix, matmul3


@njit(cache=True)
def chain_fk(chain, n, offset, angles, P_pos, P_rot, eff_off, axis_local, cpos, crot, loc,
             e, d):
    """Fill ``cpos``/``crot``; write the effector position ``e`` and the world direction
    ``d`` of the effector-attached ``axis_local``."""
    for i in range(3):
        for c in range(3):
            crot[0, i, c] = P_rot[i, c]
    p0 = P_pos[0]
    p1 = P_pos[1]
    p2 = P_pos[2]
    for k in range(n):
        j = chain[k]
        r = crot[k]
        v0 = offset[j, 0]
        v1 = offset[j, 1]
        v2 = offset[j, 2]
        q0 = p0 + r[0, 0] * v0 + r[0, 1] * v1 + r[0, 2] * v2
        q1 = p1 + r[1, 0] * v0 + r[1, 1] * v1 + r[1, 2] * v2
        q2 = p2 + r[2, 0] * v0 + r[2, 1] * v1 + r[2, 2] * v2
        cpos[k, 0] = q0
        cpos[k, 1] = q1
        cpos[k, 2] = q2
        p0 = q0
        p1 = q1
        p2 = q2
        euler_matrix(angles[j, 0], angles[j, 1], angles[j, 2], loc)
        matmul3(r, loc, crot[k + 1])
    r = crot[n]
    v0 = eff_off[0]
    v1 = eff_off[1]
    v2 = eff_off[2]
    e[0] = p0 + r[0, 0] * v0 + r[0, 1] * v1 + r[0, 2] * v2
    e[1] = p1 + r[1, 0] * v0 + r[1, 1] * v1 + r[1, 2] * v2
    e[2] = p2 + r[2, 0] * v0 + r[2, 1] * v1 + r[2, 2] * v2
    a0 = axis_local[0]
    a1 = axis_local[1]
    a2 = axis_local[2]
    d[0] = r[0, 0] * a0 + r[0, 1] * a1 + r[0, 2] * a2
    d[1] = r[1, 0] * a0 + r[1, 1] * a1 + r[1, 2] * a2
    d[2] = r[2, 0] * a0 + r[2, 1] * a1 + r[2, 2] * a2


@njit(cache=True, inline="always")
def dof_axis(P, ax, ay, axis, out):
    """World direction of the rotation axis of Euler angle ``axis`` (0=X, 1=Y, 2=Z).

    With ``L = Ry Rx Rz``, changing az turns the subtree about ``P Ry Rx ez``, ax about
    ``P Ry ex`` and ay about ``P ey``; each is exactly a rotation about a fixed world axis
    through the joint centre, which makes per-axis CCD exact.
    """
    if axis == 1:
        v0 = 0.0
        v1 = 1.0
        v2 = 0.0
    elif axis == 0:
        v0 = math.cos(ay)
        v1 = 0.0
        v2 = -math.sin(ay)
    else:
        cx = math.cos(ax)
        v0 = math.sin(ay) * cx
        v1 = -math.sin(ax)
        v2 = math.cos(ay) * cx
    out[0] = P[0, 0] * v0 + P[0, 1] * v1 + P[0, 2] * v2
    out[1] = P[1, 0] * v0 + P[1, 1] * v1 + P[1, 2] * v2
    out[2] = P[2, 0] * v0 + P[2, 1] * v1 + P[2, 2] * v2


@njit(cache=True, inline="always")
def goal_cost(e, d, target, pos_w, goal, ori_w):
    """``pos_w^2 |target - e|^2 + ori_w^2 |goal - d|^2`` (ori_w in metres per unit of
    direction error, so both terms are squared metres)."""
    c = 0.0
    if pos_w > 0.0:
        for i in range(3):
            t = target[i] - e[i]
            c += pos_w * pos_w * t * t
    if ori_w > 0.0:
        for i in range(3):
            t = goal[i] - d[i]
            c += ori_w * ori_w * t * t
    return c


@njit(cache=True, inline="always")
def goal_errors(e, d, target, pos_w, goal, ori_w):
    """(position error in m, orientation error in rad); 0 for a goal not asked for."""
    pe = 0.0
    if pos_w > 0.0:
        pe = math.sqrt((target[0] - e[0]) ** 2 + (target[1] - e[1]) ** 2
                       + (target[2] - e[2]) ** 2)
    ae = 0.0
    if ori_w > 0.0:
        cx = d[1] * goal[2] - d[2] * goal[1]
        cy = d[2] * goal[0] - d[0] * goal[2]
        cz = d[0] * goal[1] - d[1] * goal[0]
        ae = math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz),
                        d[0] * goal[0] + d[1] * goal[1] + d[2] * goal[2])
    return pe, ae


@njit(cache=True, inline="always")
def clamp_angle(v, lo, hi):
    """Clamp to [lo, hi]; on an unlimited axis wrap into (-pi, pi] instead."""
    if lo == -np.inf and hi == np.inf:
        if v > math.pi or v <= -math.pi:
            v = math.atan2(math.sin(v), math.cos(v))
        return v
    if v < lo:
        return lo
    if v > hi:
        return hi
    return v
