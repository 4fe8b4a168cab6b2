"""The collision model's kernels in numpy: the same numbers as the numba kernels of
``drumtutor.core.motion.collide``, without loading numba.

A process that measures a performance it did not have to plan (``check-motion`` with the
performance cached, the app showing a cached drummer) needs only forward kinematics of
many frames and the penetration of every pair at every frame. Importing numba and loading
its first kernel costs more than both together (docs/decisions/0013), so while numba is
not loaded (``drumtutor.core.compiled.lazyjit.loaded()``) ``collide`` takes these instead.

Every formula is the numba kernel's, term by term in the same order, so the float64
intermediates are the same and the float32 penetrations equal bit for bit
(tests/motion/test_collide_numpy.py compares them on the demo songs). The broad phase is
the same two levels (a window of ``WINDOW`` frames, then the frame), done on whole arrays;
a capsule that has not moved since the last frame repeats that frame's answer, as there.
"""
from __future__ import annotations

import numpy as np

from drumtutor.core.ik.fk import forward_batch, forward_rows

G = 0.6180339887498949


def fk_many(parent, offset, poses, root_rot, root_pos):
    """World centres (F, J, 3) and rotations (F, J, 3, 3) of poses (F, J, 3)."""
    return forward_batch(parent, offset, poses, root_rot, root_pos)


def body_ends(parent, offset, poses, root_rot, root_pos, bj, bo):
    """Body capsule ends (F, C, 3) twice (``collide._body_ends``)."""
    pos, rot = forward_rows(parent, offset, poses, root_rot, root_pos)
    n, nc = pos.shape[2], len(bj)
    ends = []
    for e in range(2):
        out = np.empty((nc, 3, n))
        for c in range(nc):
            j = int(bj[c, e])
            o0, o1, o2 = bo[c, e, 0], bo[c, e, 1], bo[c, e, 2]
            for i in range(3):
                out[c, i] = pos[j, i] + rot[j, i, 0] * o0 + rot[j, i, 1] * o1 + rot[j, i, 2] * o2
        ends.append(np.ascontiguousarray(out.transpose(2, 0, 1)))
    return ends[0], ends[1]


def group_max(pen, groups):
    """Per frame and group: the deepest penetration and the first pair giving it
    (``collide._group_max``: pairs in index order, a later pair only when deeper)."""
    n = pen.shape[0]
    best = np.full((n, len(groups)), -np.inf, np.float32)
    arg = np.full((n, len(groups)), -1, np.int64)
    for g, sel in enumerate(groups):
        sel = np.sort(np.asarray(sel, np.int64))  # sorted: ties go to the lowest index
        sel = sel[np.r_[True, sel[1:] != sel[:-1]]] if len(sel) else sel  # (np.unique: numpy.ma)
        if not len(sel) or not n:
            continue
        sub = pen[:, sel]
        k = np.argmax(sub, axis=1)
        v = sub[np.arange(n), k]
        ok = v > -np.inf
        best[ok, g] = v[ok]
        arg[ok, g] = sel[k[ok]]
    return best, arg


def _clamp01(x):
    return np.where(x < 0.0, 0.0, np.minimum(x, 1.0))


def segment_distance(p, q, r, s):
    """Shortest distances between segments p-q and r-s, row by row: (N, 3) each."""
    # Every branch is computed for every row and the right one kept: the others may
    # divide by a zero length, harmlessly.
    with np.errstate(divide="ignore", invalid="ignore"):
        return _segment_distance(p, q, r, s)


def _segment_distance(p, q, r, s):
    p0, p1, p2 = p[:, 0], p[:, 1], p[:, 2]
    d10, d11, d12 = q[:, 0] - p0, q[:, 1] - p1, q[:, 2] - p2
    d20, d21, d22 = s[:, 0] - r[:, 0], s[:, 1] - r[:, 1], s[:, 2] - r[:, 2]
    w0, w1, w2 = p0 - r[:, 0], p1 - r[:, 1], p2 - r[:, 2]
    a = d10 * d10 + d11 * d11 + d12 * d12
    e = d20 * d20 + d21 * d21 + d22 * d22
    f = d20 * w0 + d21 * w1 + d22 * w2
    c = d10 * w0 + d11 * w1 + d12 * w2
    b = d10 * d20 + d11 * d21 + d12 * d22
    den = a * e - b * b
    a_small, e_small = a < 1e-12, e < 1e-12
    # The general case, then its clamps, then the degenerate segments (as the kernel's
    # branches: a point and a point, a point and a segment, a segment and a point).
    s_gen = np.where(den > 1e-12, _clamp01((b * f - c * e) / den), 0.0)
    t_gen = (b * s_gen + f) / e
    s_gen = np.where(t_gen < 0.0, _clamp01(-c / a), np.where(t_gen > 1.0, _clamp01((b - c) / a),
                                                             s_gen))
    t_gen = np.where(t_gen < 0.0, 0.0, np.where(t_gen > 1.0, 1.0, t_gen))
    s_ = np.where(a_small, 0.0, np.where(e_small, _clamp01(-c / a), s_gen))
    t_ = np.where(a_small, np.where(e_small, 0.0, _clamp01(f / e)),
                  np.where(e_small, 0.0, t_gen))
    x0 = p0 + d10 * s_ - (r[:, 0] + d20 * t_)
    x1 = p1 + d11 * s_ - (r[:, 1] + d21 * t_)
    x2 = p2 + d12 * s_ - (r[:, 2] + d22 * t_)
    both = a_small & e_small  # the kernel returns |w| there; the same as s = t = 0 but
    out = np.sqrt(x0 * x0 + x1 * x1 + x2 * x2)  # for the rounding of p + 0 - (r + 0)
    if both.any():
        out = np.where(both, np.sqrt(w0 * w0 + w1 * w1 + w2 * w2), out)
    return out


def _cyl_sd(x0, x1, x2, c, n, radius, half):
    d0, d1, d2 = x0 - c[:, 0], x1 - c[:, 1], x2 - c[:, 2]
    n0, n1, n2 = n[:, 0], n[:, 1], n[:, 2]
    ax = d0 * n0 + d1 * n1 + d2 * n2
    e0, e1, e2 = d0 - ax * n0, d1 - ax * n1, d2 - ax * n2
    dr = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - radius
    dy = np.abs(ax) - half
    inside = np.minimum(np.maximum(dr, dy), 0.0)
    mr = np.maximum(dr, 0.0)
    my = np.maximum(dy, 0.0)
    return inside + np.sqrt(mr * mr + my * my)


def segment_cylinder_sd(p, q, c, n, radius, half, enough, iters):
    """(least signed distance, stopped early) of segments p-q to capped cylinders: the
    kernel's golden section, every lane in step. A lane stops where the kernel returns
    early (its distance surely above ``enough``); its value then is that bound. Stopped
    lanes are dropped from the arrays as they go (most stop within a few steps)."""
    m = len(p)
    result = np.empty(m)
    done = np.zeros(m, bool)
    idx = np.arange(m)
    p0, p1, p2 = p[:, 0], p[:, 1], p[:, 2]
    dq0, dq1, dq2 = q[:, 0] - p0, q[:, 1] - p1, q[:, 2] - p2
    lo, hi = np.zeros(m), np.ones(m)
    length = np.sqrt(dq0 ** 2 + dq1 ** 2 + dq2 ** 2)
    cc, nn, rr, hh, en = c, n, radius, half, enough

    def at(t):
        return _cyl_sd(p0 + dq0 * t, p1 + dq1 * t, p2 + dq2 * t, cc, nn, rr, hh)

    t1 = hi - G * (hi - lo)
    t2 = lo + G * (hi - lo)
    f1, f2 = at(t1), at(t2)
    for _ in range(iters):
        bound = np.minimum(f1, f2) - length * (hi - lo)
        stop = bound > en
        if stop.any():
            result[idx[stop]] = bound[stop]
            done[idx[stop]] = True
            keep = ~stop
            idx, p0, p1, p2, dq0, dq1, dq2, lo, hi, length = (
                x[keep] for x in (idx, p0, p1, p2, dq0, dq1, dq2, lo, hi, length))
            t1, t2, f1, f2, cc, nn, rr, hh, en = (
                x[keep] for x in (t1, t2, f1, f2, cc, nn, rr, hh, en))
            if not len(idx):
                return result, done
        left = f1 < f2
        hi_n = np.where(left, t2, hi)
        lo_n = np.where(left, lo, t1)
        tn = np.where(left, hi_n - G * (hi_n - lo_n), lo_n + G * (hi_n - lo_n))
        fn = at(tn)
        t1, f1, t2, f2 = (np.where(left, tn, t2), np.where(left, fn, f2),
                          np.where(left, t1, tn), np.where(left, f1, fn))
        lo, hi = lo_n, hi_n
    best = np.minimum(f1, f2)
    best = np.minimum(best, _cyl_sd(p0, p1, p2, cc, nn, rr, hh))
    # The far end: q as given (p + (q - p) would round differently).
    qi = q[idx]
    best = np.minimum(best, _cyl_sd(qi[:, 0], qi[:, 1], qi[:, 2], cc, nn, rr, hh))
    result[idx] = best
    return result, done


def _apart(lo_i, hi_i, lo_j, hi_j, cull):
    return ((lo_i[..., 0] - cull > hi_j[..., 0]) | (hi_i[..., 0] + cull < lo_j[..., 0])
            | (lo_i[..., 1] - cull > hi_j[..., 1]) | (hi_i[..., 1] + cull < lo_j[..., 1])
            | (lo_i[..., 2] - cull > hi_j[..., 2]) | (hi_i[..., 2] + cull < lo_j[..., 2]))


def penetrations(ea, eb, br, bside, pairs, pair_kind, kk, ka, kb, kr, kh, kpart, klo, khi,
                 contact_part, contact_trim, out, *, cull, window, tip_allowance, edge_trim,
                 iters):
    """``collide._penetrations``: ``out (F, P)`` float32, written in place."""
    n, nc = ea.shape[0], ea.shape[1]
    out[:] = np.float32(-cull)
    if n == 0 or not len(pairs):
        return
    pi, pj = pairs[:, 0].astype(np.int64), pairs[:, 1].astype(np.int64)
    body = pair_kind == 1
    # A capsule that has not moved since the last frame (never a stick: its contacts
    # come and go) repeats that frame's answer.
    still = np.zeros((n, nc), bool)
    if n > 1:
        still[1:] = (np.all(ea[1:] == ea[:-1], axis=2) & np.all(eb[1:] == eb[:-1], axis=2)
                     & (bside < 0)[None])
    # Pairs whose boxes over the whole performance are apart are apart in every window:
    # left out at once (a foot and the ride's stand).
    glo = np.minimum(ea, eb).min(axis=0) - br[:, None]
    ghi = np.maximum(ea, eb).max(axis=0) + br[:, None]
    jb = np.where(body, pj, 0)
    jk = np.where(body, 0, pj)
    g_lo_j = np.where(body[:, None], glo[jb], klo[jk])
    g_hi_j = np.where(body[:, None], ghi[jb], khi[jk])
    live = np.flatnonzero(~_apart(glo[pi], ghi[pi], g_lo_j, g_hi_j, cull))
    if not len(live):
        return
    pi_l, jb_l, jk_l, body_l = pi[live], jb[live], jk[live], body[live]
    # First level: each capsule's box over a window of frames, against the other's.
    starts = np.arange(0, n, window)
    wlo = np.minimum.reduceat(np.minimum(ea, eb), starts, axis=0) - br[None, :, None]
    whi = np.maximum.reduceat(np.maximum(ea, eb), starts, axis=0) + br[None, :, None]
    lo_i, hi_i = wlo[:, pi_l], whi[:, pi_l]  # (W, live pairs, 3)
    lo_j = np.where(body_l[None, :, None], wlo[:, jb_l], klo[jk_l][None])
    hi_j = np.where(body_l[None, :, None], whi[:, jb_l], khi[jk_l][None])
    near_w, near_p = np.nonzero(~_apart(lo_i, hi_i, lo_j, hi_j, cull))
    near_p = live[near_p]
    if not len(near_w):
        return
    # Every frame of those windows.
    offs = np.arange(window)
    f = (starts[near_w][:, None] + offs[None]).ravel()
    p = np.repeat(near_p, window)
    keep = f < n
    f, p = f[keep], p[keep]
    i, j, isbody = pi[p], pj[p], body[p]
    copy = (f > 0) & still[f, i] & (~isbody | still[f, np.where(isbody, j, 0)])
    fc, pc = f[copy], p[copy]
    f, p, i, j, isbody = f[~copy], p[~copy], i[~copy], j[~copy], isbody[~copy]
    # Body against body.
    b = isbody
    if b.any():
        fb, ib, jbb = f[b], i[b], j[b]
        d = segment_distance(ea[fb, ib], eb[fb, ib], ea[fb, jbb], eb[fb, jbb])
        out[fb, p[b]] = np.maximum(br[ib] + br[jbb] - d, -cull)
    # Body against the kit: the frame's box first.
    k = ~isbody
    if k.any():
        fk, ik, jk, pk = f[k], i[k], j[k], p[k]
        pp, qq = ea[fk, ik], eb[fk, ik]
        r = br[ik]
        m = cull + r
        lo_s, hi_s = klo[jk], khi[jk]
        off = ((np.minimum(pp[:, 0], qq[:, 0]) - m > hi_s[:, 0])
               | (np.maximum(pp[:, 0], qq[:, 0]) + m < lo_s[:, 0])
               | (np.minimum(pp[:, 1], qq[:, 1]) - m > hi_s[:, 1])
               | (np.maximum(pp[:, 1], qq[:, 1]) + m < lo_s[:, 1])
               | (np.minimum(pp[:, 2], qq[:, 2]) - m > hi_s[:, 2])
               | (np.maximum(pp[:, 2], qq[:, 2]) + m < lo_s[:, 2]))
        on = ~off
        fk, ik, jk, pk, pp, qq, r = fk[on], ik[on], jk[on], pk[on], pp[on], qq[on], r[on]
        h = bside[ik]
        hh = np.where(h >= 0, h, 0)
        touching = (h >= 0) & (contact_part[fk, hh] == kpart[jk])
        allowance = np.where(touching, r + tip_allowance, 0.0)
        trim = np.where(touching, contact_trim[fk, hh], 0.0)
        cut = touching & (trim > 0.0)
        if cut.any():
            d = qq[cut] - pp[cut]
            length = np.sqrt(d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1] + d[:, 2] * d[:, 2])
            u = np.maximum(0.0, 1.0 - (trim[cut] + edge_trim) / np.maximum(length, 1e-9))
            qq = qq.copy()
            qq[cut] = pp[cut] + d * u[:, None]
        pen = np.empty(len(fk))
        cap = kk[jk] == 0
        if cap.any():
            d = segment_distance(pp[cap], qq[cap], ka[jk[cap]], kb[jk[cap]])
            pen[cap] = r[cap] + kr[jk[cap]] - d
        cyl = ~cap
        if cyl.any():
            jc = jk[cyl]
            sd, _ = segment_cylinder_sd(pp[cyl], qq[cyl], ka[jc], kb[jc], kr[jc], kh[jc],
                                        r[cyl] + cull, iters)
            pen[cyl] = r[cyl] - sd
        pen = np.where((allowance > 0.0) & (pen > 0.0), np.maximum(pen - allowance, 0.0), pen)
        out[fk, pk] = np.maximum(pen, -cull)
    # The frames that repeat the last one: each run takes the value before it.
    if len(fc):
        order = np.lexsort((fc, pc))
        fc, pc = fc[order], pc[order]
        start = np.ones(len(fc), bool)
        start[1:] = (pc[1:] != pc[:-1]) | (fc[1:] != fc[:-1] + 1)
        first = np.maximum.accumulate(np.where(start, np.arange(len(fc)), 0))
        out[fc, pc] = out[fc[first] - 1, pc]
