"""Damped least squares (Levenberg-Marquardt) on one chain, with clamped joint limits.

Each iteration linearises the goal: the Jacobian column of an Euler degree of freedom
with world axis ``a`` through centre ``c`` is ``a x (e - c)`` for the effector position and
``a x d`` for the effector-attached direction.  The step is

    dq = W J^T (J W J^T + lambda^2 I)^-1 r

with ``W`` the per-axis stiffness (0 rigid .. 1 free), ``r`` the goal residual (position part
clamped to ``max_step`` metres, so far targets are approached in stable steps), and the
3x3 / 6x6 system solved by a hand-written Cholesky factorisation.  A degree of freedom the
step would push past a limit is set exactly to the limit, locked for this step, its motion
taken out of the residual, and the step recomputed for the others (a clamping loop).  A
step is kept only if it lowers the cost; otherwise it is undone and the damping raised
(Levenberg-Marquardt), so an unreachable target ends stretched toward it, never diverging.
"""
from __future__ import annotations

import math

from drumtutor.core.compiled.lazyjit import njit
from drumtutor.core.ik.chainops import chain_fk, clamp_angle, dof_axis, goal_cost, goal_errors

_AXES = (2, 0, 1)


@njit(cache=True, inline="always")
def _cholesky_solve(A, m, r0, b, y, L):
    """Solve ``A[r0:r0+m, r0:r0+m] y = b`` (SPD) into ``y[r0:r0+m]``; False if not SPD."""
    for i in range(m):
        for j in range(i + 1):
            s = A[r0 + i, r0 + j]
            for k in range(j):
                s -= L[i, k] * L[j, k]
            if i == j:
                if s <= 0.0:
                    return False
                L[i, i] = math.sqrt(s)
            else:
                L[i, j] = s / L[j, j]
    for i in range(m):
        s = b[r0 + i]
        for k in range(i):
            s -= L[i, k] * y[r0 + k]
        y[r0 + i] = s / L[i, i]
    for i in range(m - 1, -1, -1):
        s = y[r0 + i]
        for k in range(i + 1, m):
            s -= L[k, i] * y[r0 + k]
        y[r0 + i] = s / L[i, i]
    return True


@njit(cache=True)
def dls_chain(chain, n, offset, llim, ulim, stiff, P_pos, P_rot, eff_off, axis_local, angles,
              target, pos_w, goal, ori_w, tol, tol_ang, max_iter, lam0, max_step,
              cpos, crot, loc, e, d, a, jac, dof_j, dof_ax, w, dq, locked, saved, A, L, r,
              rr, y, out):
    """Solve one chain in place in ``angles (J, 3)``; ``out`` = (pos err, ang err, iters).

    Scratch (the caller's, sized for 3 DOF per chain joint): ``jac (6, 3n)``, ``dof_j``,
    ``dof_ax`` (int), ``w``, ``dq``, ``locked`` (3n), ``saved (n, 3)``, ``A``/``L`` (6, 6),
    ``r``/``rr``/``y`` (6,).
    """
    m = 0
    for k in range(n):
        j = chain[k]
        for ai in range(3):
            axis = _AXES[ai]
            if stiff[j, axis] > 0.0 and llim[j, axis] < ulim[j, axis]:
                dof_j[m] = k
                dof_ax[m] = axis
                w[m] = stiff[j, axis]
                m += 1
    r0 = 0 if pos_w > 0.0 else 3
    r1 = 6 if ori_w > 0.0 else 3
    rows = r1 - r0
    lam = lam0
    stall = 0
    lam_min = 1e-6
    lam_max = 1e4
    it = 0
    chain_fk(chain, n, offset, angles, P_pos, P_rot, eff_off, axis_local, cpos, crot, loc, e, d)
    cost = goal_cost(e, d, target, pos_w, goal, ori_w)
    pe, ae = goal_errors(e, d, target, pos_w, goal, ori_w)
    while it < max_iter and m > 0 and rows > 0:
        if pe <= tol and ae <= tol_ang:
            break
        it += 1
        # Jacobian and residual at the current pose (cpos/crot/e/d are current).
        for i in range(m):
            k = dof_j[i]
            jj = chain[k]
            dof_axis(crot[k], angles[jj, 0], angles[jj, 1], dof_ax[i], a)
            c = cpos[k]
            v0 = e[0] - c[0]
            v1 = e[1] - c[1]
            v2 = e[2] - c[2]
            jac[0, i] = pos_w * (a[1] * v2 - a[2] * v1)
            jac[1, i] = pos_w * (a[2] * v0 - a[0] * v2)
            jac[2, i] = pos_w * (a[0] * v1 - a[1] * v0)
            jac[3, i] = ori_w * (a[1] * d[2] - a[2] * d[1])
            jac[4, i] = ori_w * (a[2] * d[0] - a[0] * d[2])
            jac[5, i] = ori_w * (a[0] * d[1] - a[1] * d[0])
        r[0] = pos_w * (target[0] - e[0])
        r[1] = pos_w * (target[1] - e[1])
        r[2] = pos_w * (target[2] - e[2])
        nr = math.sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])
        lim = max_step * pos_w
        if nr > lim:
            for i in range(3):
                r[i] *= lim / nr
        for i in range(3):
            r[3 + i] = ori_w * (goal[i] - d[i])
        for k in range(n):
            jj = chain[k]
            for c3 in range(3):
                saved[k, c3] = angles[jj, c3]
        # Clamping loop: lock the DOFs that would pass a limit, re-solve for the rest.
        for i in range(m):
            locked[i] = 0.0
            dq[i] = 0.0
        for i in range(6):
            rr[i] = r[i]
        ok = True
        for _ in range(m + 1):
            for p in range(r0, r1):
                for q in range(r0, p + 1):
                    s = 0.0
                    for i in range(m):
                        if locked[i] == 0.0:
                            s += w[i] * jac[p, i] * jac[q, i]
                    A[p, q] = s
                    A[q, p] = s
                A[p, p] += lam * lam
            ok = _cholesky_solve(A, rows, r0, rr, y, L)
            if not ok:
                break
            again = False
            for i in range(m):
                if locked[i] != 0.0:
                    continue
                s = 0.0
                for p in range(r0, r1):
                    s += jac[p, i] * y[p]
                s *= w[i]
                k = dof_j[i]
                jj = chain[k]
                ax = dof_ax[i]
                cur = angles[jj, ax]
                lo = llim[jj, ax]
                hi = ulim[jj, ax]
                if cur + s > hi or cur + s < lo:
                    s = (hi if cur + s > hi else lo) - cur
                    locked[i] = 1.0
                    for p in range(r0, r1):
                        rr[p] -= jac[p, i] * s
                    again = True
                dq[i] = s
            if not again:
                break
        if not ok:
            lam *= 4.0
            if lam > lam_max:
                break
            continue
        for i in range(m):
            jj = chain[dof_j[i]]
            ax = dof_ax[i]
            angles[jj, ax] = clamp_angle(angles[jj, ax] + dq[i], llim[jj, ax], ulim[jj, ax])
        chain_fk(chain, n, offset, angles, P_pos, P_rot, eff_off, axis_local, cpos, crot, loc,
                 e, d)
        new_cost = goal_cost(e, d, target, pos_w, goal, ori_w)
        if new_cost < cost:
            gain = cost - new_cost
            cost = new_cost
            pe_old = pe
            pe, ae = goal_errors(e, d, target, pos_w, goal, ori_w)
            lam = max(lam * 0.5, lam_min)
            # Stalled at a compromise (goals that cannot both be met, or a limit), where
            # Gauss-Newton creeps: two steps in a row that gain under 0.01 %, the position
            # error not falling by a micrometre either, end it.
            if gain <= 1e-4 * cost and (pe <= tol or pe_old - pe <= 1e-6):
                stall += 1
                if stall >= 2:
                    break
            else:
                stall = 0
        else:
            for k in range(n):
                jj = chain[k]
                for c3 in range(3):
                    angles[jj, c3] = saved[k, c3]
            chain_fk(chain, n, offset, angles, P_pos, P_rot, eff_off, axis_local, cpos, crot,
                     loc, e, d)
            lam *= 4.0
            if lam > lam_max:
                break
    out[0] = pe
    out[1] = ae
    out[2] = it
