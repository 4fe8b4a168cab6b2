"""The thesis's solver (SPEC §9): cyclic coordinate descent, per axis in Z, X, Y order.

One sweep visits the chain's joints from the effector toward the base (the thesis's
pseudo-code; ``base_first`` walks the other way, as its prose describes).  For each joint
and each Euler axis in Z, X, Y order the angle that best turns the effector toward the goal
is found in closed form: a rotation by ``t`` about the world axis ``a`` through the joint
centre minimises ``sum_i w_i |R(t) p_i - q_i|^2`` for

    tan t = sum w_i a.(p_i x q_i) / sum w_i (p_i.q_i - (a.p_i)(a.q_i))

with ``p/q`` = (effector - centre, target - centre) for the position goal and
(effector axis, goal direction) for the orientation goal.  The step is scaled by the axis's
stiffness (0 rigid .. 1 free) and the new angle clamped to the joint limits, so a solve
never leaves them.  Sweeps repeat until the goal is within tolerance, the cost stops
falling, or ``max_iter`` sweeps have run.
"""
from __future__ import annotations

import math

import numpy as np

from drumtutor.core.compiled.lazyjit import njit
from drumtutor.core.ik.chainops import chain_fk, clamp_angle, dof_axis, goal_cost, goal_errors

# Visit order of the Euler axes inside one joint: Z, X, Y (SPEC §9).
_AXES = (2, 0, 1)


@njit(cache=True, inline="always")
def _rotate_about(v, c, a, ca, sa, out_is_point):
    """Rotate ``v`` (a point if ``out_is_point``, relative to centre ``c``; else a vector)
    about unit axis ``a`` by the angle whose cosine/sine are ``ca``/``sa``, in place."""
    if out_is_point:
        x = v[0] - c[0]
        y = v[1] - c[1]
        z = v[2] - c[2]
    else:
        x = v[0]
        y = v[1]
        z = v[2]
    dot = a[0] * x + a[1] * y + a[2] * z
    cx = a[1] * z - a[2] * y
    cy = a[2] * x - a[0] * z
    cz = a[0] * y - a[1] * x
    k = dot * (1.0 - ca)
    x2 = x * ca + cx * sa + a[0] * k
    y2 = y * ca + cy * sa + a[1] * k
    z2 = z * ca + cz * sa + a[2] * k
    if out_is_point:
        v[0] = x2 + c[0]
        v[1] = y2 + c[1]
        v[2] = z2 + c[2]
    else:
        v[0] = x2
        v[1] = y2
        v[2] = z2


@njit(cache=True)
def ccd_chain(chain, n, offset, llim, ulim, stiff, P_pos, P_rot, eff_off, axis_local, angles,
              target, pos_w, goal, ori_w, tol, tol_ang, max_iter, base_first,
              cpos, crot, loc, e, d, a, out):
    """Solve one chain in place in ``angles (J, 3)``.

    ``out`` receives (position error m, orientation error rad, sweeps run).  Scratch arrays
    (``cpos``, ``crot``, ``loc``, ``e``, ``d``, ``a``) are the caller's, so nothing is
    allocated here.
    """
    pw2 = pos_w * pos_w
    ow2 = ori_w * ori_w
    prev = np.inf
    it = 0
    while True:
        chain_fk(chain, n, offset, angles, P_pos, P_rot, eff_off, axis_local, cpos, crot, loc,
                 e, d)
        pe, ae = goal_errors(e, d, target, pos_w, goal, ori_w)
        if pe <= tol and ae <= tol_ang:
            break
        cost = goal_cost(e, d, target, pos_w, goal, ori_w)
        if it >= max_iter or cost >= prev * (1.0 - 1e-10):
            break
        prev = cost
        it += 1
        for step in range(n):
            k = step if base_first else n - 1 - step
            j = chain[k]
            c = cpos[k]
            P = crot[k]
            for ai in range(3):
                axis = _AXES[ai]
                s = stiff[j, axis]
                lo = llim[j, axis]
                hi = ulim[j, axis]
                if s <= 0.0 or lo >= hi:
                    continue
                dof_axis(P, angles[j, 0], angles[j, 1], axis, a)
                num = 0.0
                den = 0.0
                if pos_w > 0.0:
                    p0 = e[0] - c[0]
                    p1 = e[1] - c[1]
                    p2 = e[2] - c[2]
                    q0 = target[0] - c[0]
                    q1 = target[1] - c[1]
                    q2 = target[2] - c[2]
                    num += pw2 * (a[0] * (p1 * q2 - p2 * q1) + a[1] * (p2 * q0 - p0 * q2)
                                  + a[2] * (p0 * q1 - p1 * q0))
                    ap = a[0] * p0 + a[1] * p1 + a[2] * p2
                    aq = a[0] * q0 + a[1] * q1 + a[2] * q2
                    den += pw2 * (p0 * q0 + p1 * q1 + p2 * q2 - ap * aq)
                if ori_w > 0.0:
                    p0 = d[0]
                    p1 = d[1]
                    p2 = d[2]
                    q0 = goal[0]
                    q1 = goal[1]
                    q2 = goal[2]
                    num += ow2 * (a[0] * (p1 * q2 - p2 * q1) + a[1] * (p2 * q0 - p0 * q2)
                                  + a[2] * (p0 * q1 - p1 * q0))
                    ap = a[0] * p0 + a[1] * p1 + a[2] * p2
                    aq = a[0] * q0 + a[1] * q1 + a[2] * q2
                    den += ow2 * (p0 * q0 + p1 * q1 + p2 * q2 - ap * aq)
                if num * num + den * den < 1e-30:
                    continue
                t = math.atan2(num, den) * s
                old = angles[j, axis]
                new = clamp_angle(old + t, lo, hi)
                delta = new - old
                # Wrapping an unlimited axis changes the stored angle, not the rotation.
                delta = math.atan2(math.sin(delta), math.cos(delta))
                angles[j, axis] = new
                if delta == 0.0:
                    continue
                ca = math.cos(delta)
                sa = math.sin(delta)
                _rotate_about(e, c, a, ca, sa, True)
                _rotate_about(d, c, a, ca, sa, False)
    out[0] = pe
    out[1] = ae
    out[2] = it
