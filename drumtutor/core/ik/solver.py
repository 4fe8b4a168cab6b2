"""Public IK entry points: goals, one-frame solves of several limbs, and batches of frames.

Everything numeric runs in one numba kernel (``_solve_frames``) per call, so a whole frame
(4 limbs + head) or a whole batch of frames costs one Python -> native crossing.

Start pose: with ``from_rest=True`` (default; SPEC §9 "solve from rest") every solve starts
its chain's joints from the rest pose, so the solver never sees the effector pushing back
into the limb.  With ``from_rest=False`` it starts from the pose it is given (warm start);
``solve_batch(..., warm=True)`` starts frame f from frame f-1's result.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from drumtutor.core.base.threadflag import ThreadFlag
from drumtutor.core.compiled import aot
from drumtutor.core.compiled.lazyjit import njit
from drumtutor.core.ik.ccd import ccd_chain
from drumtutor.core.ik.dls import dls_chain
from drumtutor.core.ik.fk import joint_world
from drumtutor.core.ik.skeleton import Chain, RootTransform, Skeleton

METHODS = {"ccd": 0, "dls": 1, "hybrid": 2}
# Chosen by measurement (docs/decisions/0004-ik-solver.md, bench/bench_ik.py).
DEFAULT_METHOD = "hybrid"
DEFAULT_TOL = 1e-4  # metres
DEFAULT_TOL_ANG = 1e-3  # radians
DEFAULT_MAX_ITER = {"ccd": 500, "dls": 100, "hybrid": 100}
HYBRID_SWEEPS = 6  # CCD sweeps before DLS in the hybrid method
# Position-first pass: the orientation weight is multiplied by this when the weighted
# solve leaves a position goal outside its tolerance.
POLISH = 0.03
# A position goal missed by more than this many tolerances triggers restarts; a direction
# missed by more than DIRECTION_RETRY radians, the hybrid's one CCD retry.
RESTART_MISS = 10.0
DIRECTION_RETRY = 0.2
DEFAULT_LAMBDA = 0.02  # metres: initial damping of DLS
DEFAULT_MAX_STEP = 0.1  # metres: DLS position residual clamp per iteration
# Extra tries from deterministic seeds when a reachable position goal is missed (a joint
# limit can trap any local method); 0 turns them off.
DEFAULT_RESTARTS = 8


@dataclass(frozen=True)
class Goal:
    """What one chain should reach.

    ``target``: world position for the effector (None: no position goal).
    ``direction``: world direction the effector-attached ``axis`` (in the effector joint's
    local frame, zero-pose orientation) should point along (None: no orientation goal).
    ``weight``: metres of position error one unit of direction error is worth
    (|d - goal| is about the angle in radians for small errors).
    """

    chain: Chain
    target: np.ndarray | None = None
    direction: np.ndarray | None = None
    axis: np.ndarray | None = None
    weight: float = 0.1


@dataclass
class Solution:
    """Result of ``solve``: the pose and, per goal, how close it came."""

    angles: np.ndarray  # (J, 3)
    position_error: np.ndarray  # (T,) metres
    angle_error: np.ndarray  # (T,) radians
    iterations: np.ndarray  # (T,)

    def reached(self, tol: float = 1e-3, tol_ang: float = np.inf) -> bool:
        return bool(np.all(self.position_error <= tol) and np.all(self.angle_error <= tol_ang))



@njit(cache=True)
def _beyond_reach(ch, n, offset, eff_off, P_pos, P_rot, target):
    """True when ``target`` is farther from the chain's base than its stretched length."""
    reach = 0.0
    for k in range(1, n):
        jj = ch[k]
        reach += math.sqrt(offset[jj, 0] ** 2 + offset[jj, 1] ** 2 + offset[jj, 2] ** 2)
    reach += math.sqrt(eff_off[0] ** 2 + eff_off[1] ** 2 + eff_off[2] ** 2)
    jw = ch[0]
    dist2 = 0.0
    for i in range(3):
        b = P_pos[i] + P_rot[i, 0] * offset[jw, 0] + P_rot[i, 1] * offset[jw, 1] \
            + P_rot[i, 2] * offset[jw, 2]
        dist2 += (target[i] - b) ** 2
    return math.sqrt(dist2) >= reach


@njit(cache=True)
def _seed_pose(ch, n, llim, ulim, stiff, first, frac, seed, ang):
    """Write a pseudo-random pose of the chain into ``ang``: ``first`` moved the fraction
    ``frac`` of the way toward a uniform point of the limit box (+-pi where unlimited).
    Rigid axes (stiffness 0) keep their start angle.  A fixed 64-bit LCG keeps every solve
    deterministic; returns the new generator state."""
    for k in range(n):
        jj = ch[k]
        for c in range(3):
            lo = llim[jj, c]
            hi = ulim[jj, c]
            if lo == -np.inf:
                lo = -math.pi
            if hi == np.inf:
                hi = math.pi
            seed = (seed * 6364136223846793005 + 1442695040888963407) & 0x7FFFFFFFFFFFFFFF
            u = (seed >> 11) / 4503599627370496.0
            v = first[k, c] + frac * (lo + u * (hi - lo) - first[k, c])
            if stiff[jj, c] <= 0.0:
                v = first[k, c]
            ang[jj, c] = min(max(v, llim[jj, c]), ulim[jj, c])
    return seed

# nogil: a worker thread can solve while the UI thread runs Python.
@njit(cache=True, nogil=True)
def _solve_frames(method, parent, offset, llim, ulim, stiff, root_rot, root_pos, chains,
                  chain_len, eff_off, axis_local, pos_w, ori_w, targets, goals, start, rest,
                  reset, warm, tol, tol_ang, max_iter, base_first, lam0, max_step, restarts,
                  sweeps, out_angles, out_info):
    """Solve ``F`` frames of ``T`` chain goals each; results in ``out_angles (F, J, 3)`` and
    ``out_info (F, T, 3)`` = (position error, angle error, iterations).

    ``start`` is first overwritten with ``rest`` at the joints ``reset`` lists, and the
    goal directions are normalised in place.  Returns 0, or without solving 1 when a used
    target, direction or the start pose is not finite, 2 when a direction is zero.
    """
    nf = targets.shape[0]
    nt = chains.shape[0]
    nj = parent.shape[0]
    maxn = chains.shape[1]
    for i in range(reset.shape[0]):
        for c in range(3):
            start[reset[i], c] = rest[reset[i], c]
    for j in range(nj):
        for c in range(3):
            if not math.isfinite(start[j, c]):
                return 1
    for f in range(nf):
        for t in range(nt):
            if pos_w[t] > 0.0:
                for c in range(3):
                    if not math.isfinite(targets[f, t, c]):
                        return 1
            if ori_w[t] > 0.0:
                g0 = goals[f, t, 0]
                g1 = goals[f, t, 1]
                g2 = goals[f, t, 2]
                nrm = math.sqrt(g0 * g0 + g1 * g1 + g2 * g2)
                if not math.isfinite(nrm):
                    return 1
                if nrm <= 0.0:
                    return 2
                goals[f, t, 0] = g0 / nrm
                goals[f, t, 1] = g1 / nrm
                goals[f, t, 2] = g2 / nrm
    cpos = np.empty((maxn, 3))
    crot = np.empty((maxn + 1, 3, 3))
    loc = np.empty((3, 3))
    e = np.empty(3)
    d = np.empty(3)
    a = np.empty(3)
    P_pos = np.empty(3)
    P_rot = np.empty((3, 3))
    stack = np.empty(nj, np.int32)
    jac = np.zeros((6, 3 * maxn))
    dof_j = np.empty(3 * maxn, np.int32)
    dof_ax = np.empty(3 * maxn, np.int32)
    w = np.empty(3 * maxn)
    dq = np.empty(3 * maxn)
    locked = np.empty(3 * maxn)
    saved = np.empty((maxn, 3))
    A = np.zeros((6, 6))
    L = np.zeros((6, 6))
    r = np.zeros(6)
    rr = np.zeros(6)
    y = np.zeros(6)
    info = np.empty(3)
    first = np.empty((maxn, 3))
    best = np.zeros((maxn + 1, 3))
    seed = 0
    for f in range(nf):
        ang = out_angles[f]
        src = out_angles[f - 1] if (warm and f > 0) else start
        for j in range(nj):
            for c in range(3):
                v = src[j, c]
                if v < llim[j, c]:
                    v = llim[j, c]
                elif v > ulim[j, c]:
                    v = ulim[j, c]
                ang[j, c] = v
        for t in range(nt):
            n = chain_len[t]
            ch = chains[t]
            joint_world(parent, offset, ang, root_rot, root_pos, parent[ch[0]], stack, P_pos,
                        P_rot)
            for k in range(n):
                for c in range(3):
                    first[k, c] = ang[ch[k], c]
            best_cost = np.inf
            hybrid = method == 2
            # Attempt 0 starts from the start pose; the hybrid's attempt 1 starts there
            # again with CCD sweeps first; later attempts start from seeds.
            # Orientation-only goals (the head) get no seeded restarts: a joint range that
            # stops short of the direction is the usual reason they are missed.
            n_seeded = restarts if pos_w[t] > 0.0 else 0
            first_seeded = 2 if hybrid else 1
            attempts = first_seeded + n_seeded
            for attempt in range(attempts):
                if attempt > 0:
                    # Seeded restarts hunt only for position goals missed by far (a
                    # local minimum), not for the compromise of two goals that cannot
                    # both be met; the hybrid's CCD retry also runs for a direction
                    # missed by much.
                    need_pos = best[n, 0] > RESTART_MISS * tol
                    need_dir = ori_w[t] > 0.0 and best[n, 1] > DIRECTION_RETRY
                    if not (need_pos or (need_dir and attempt < first_seeded)):
                        break
                    # A target beyond the chain's reach is already solved (stretched
                    # toward it) by the first try: no restarts for it.
                    if attempt == 1 and pos_w[t] > 0.0 and _beyond_reach(
                            ch, n, offset, eff_off[t], P_pos, P_rot, targets[f, t]):
                        break
                    if attempt < first_seeded:
                        for k in range(n):
                            for c in range(3):
                                ang[ch[k], c] = first[k, c]
                    else:
                        # Deterministic seeds, each farther from the start pose than the last.
                        frac = (attempt - first_seeded + 1) / n_seeded
                        seed = _seed_pose(ch, n, llim, ulim, stiff, first, frac, seed, ang)
                else:
                    seed = 0x2545F4914F6CDD1D
                if hybrid and attempt > 0:
                    # CCD sweeps first (each axis jumps to its own optimum, which gets past
                    # the pockets where joint limits stop a gradient step), then DLS.
                    ccd_chain(ch, n, offset, llim, ulim, stiff, P_pos, P_rot, eff_off[t],
                              axis_local[t], ang, targets[f, t], pos_w[t], goals[f, t], ori_w[t],
                              tol, tol_ang, sweeps, base_first, cpos, crot, loc, e, d, a,
                              info)
                    it0 = info[2]
                    dls_chain(ch, n, offset, llim, ulim, stiff, P_pos, P_rot, eff_off[t],
                              axis_local[t], ang, targets[f, t], pos_w[t], goals[f, t], ori_w[t],
                              tol, tol_ang, max_iter, lam0, max_step, cpos, crot, loc, e, d, a,
                              jac, dof_j, dof_ax, w, dq, locked, saved, A, L, r, rr, y, info)
                    info[2] += it0
                elif method == 0:
                    ccd_chain(ch, n, offset, llim, ulim, stiff, P_pos, P_rot, eff_off[t],
                              axis_local[t], ang, targets[f, t], pos_w[t], goals[f, t], ori_w[t],
                              tol, tol_ang, max_iter, base_first, cpos, crot, loc, e, d, a, info)
                else:
                    dls_chain(ch, n, offset, llim, ulim, stiff, P_pos, P_rot, eff_off[t],
                              axis_local[t], ang, targets[f, t], pos_w[t], goals[f, t], ori_w[t],
                              tol, tol_ang, max_iter, lam0, max_step, cpos, crot, loc, e, d, a,
                              jac, dof_j, dof_ax, w, dq, locked, saved, A, L, r, rr, y, info)
                if pos_w[t] > 0.0 and ori_w[t] > 0.0 and info[0] > tol:
                    # Position first: the weighted solve left the effector off its target
                    # (the goals conflict); a second pass with the orientation weight cut
                    # to a few percent puts it there, keeping the direction close.
                    it0 = info[2]
                    if method == 0:
                        ccd_chain(ch, n, offset, llim, ulim, stiff, P_pos, P_rot, eff_off[t],
                                  axis_local[t], ang, targets[f, t], pos_w[t], goals[f, t],
                                  ori_w[t] * POLISH, tol, np.inf, max_iter, base_first, cpos,
                                  crot, loc, e, d, a, info)
                    else:
                        dls_chain(ch, n, offset, llim, ulim, stiff, P_pos, P_rot, eff_off[t],
                                  axis_local[t], ang, targets[f, t], pos_w[t], goals[f, t],
                                  ori_w[t] * POLISH, tol, np.inf, max_iter, lam0, max_step,
                                  cpos, crot, loc, e, d, a, jac, dof_j, dof_ax, w, dq, locked,
                                  saved, A, L, r, rr, y, info)
                    info[2] += it0
                cost = (pos_w[t] * info[0]) ** 2 + (ori_w[t] * info[1]) ** 2
                total_it = info[2] + (best[n, 2] if attempt > 0 else 0.0)
                if attempt == 0 or cost < best_cost:
                    best_cost = cost
                    for k in range(n):
                        for c in range(3):
                            best[k, c] = ang[ch[k], c]
                    best[n, 0] = info[0]
                    best[n, 1] = info[1]
                best[n, 2] = total_it
            for k in range(n):
                for c in range(3):
                    ang[ch[k], c] = best[k, c]
            info[0] = best[n, 0]
            info[1] = best[n, 1]
            info[2] = best[n, 2]
            out_info[f, t, 0] = info[0]
            out_info[f, t, 1] = info[1]
            out_info[f, t, 2] = info[2]
    return 0


@dataclass
class _Packed:
    chains: np.ndarray
    chain_len: np.ndarray
    eff_off: np.ndarray
    axis_local: np.ndarray
    pos_w: np.ndarray
    ori_w: np.ndarray


def _pack(chains: Sequence[Chain], has_pos: Sequence[bool], axes: Sequence[np.ndarray | None],
          weights: Sequence[float]) -> _Packed:
    nt = len(chains)
    maxn = max(len(c) for c in chains)
    packed = np.zeros((nt, maxn), np.int32)
    lens = np.zeros(nt, np.int32)
    eff = np.zeros((nt, 3))
    axl = np.zeros((nt, 3))
    pw = np.zeros(nt)
    ow = np.zeros(nt)
    for t, c in enumerate(chains):
        packed[t, : len(c)] = c.joints
        lens[t] = len(c)
        eff[t] = c.eff_offset
        pw[t] = 1.0 if has_pos[t] else 0.0
        if axes[t] is not None:
            v = np.asarray(axes[t], np.float64).reshape(3)
            nv = float(np.linalg.norm(v))
            if not nv > 0.0:
                raise ValueError("orientation axis must be a non-zero vector")
            axl[t] = v / nv
            ow[t] = float(weights[t])
            if not ow[t] > 0.0:
                raise ValueError("orientation weight must be positive")
    if not np.any((pw > 0) | (ow > 0)):
        raise ValueError("a goal needs a target, a direction, or both")
    return _Packed(packed, lens, eff, axl, pw, ow)


def _unit_rows(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    if np.any(~(n > 0.0)):
        raise ValueError("goal directions must be non-zero vectors")
    return v / n


def _start_pose(skel: Skeleton, chains: Sequence[Chain], pose: np.ndarray | None,
                rest: np.ndarray | None, from_rest: bool) -> np.ndarray:
    start = skel.rest.copy() if pose is None else np.array(pose, np.float64).reshape(len(skel), 3)
    if from_rest:
        rp = skel.rest if rest is None else np.asarray(rest, np.float64).reshape(len(skel), 3)
        for c in chains:
            start[c.joints] = rp[c.joints]
    if not np.all(np.isfinite(start)):
        raise ValueError("start pose has non-finite angles")
    return np.ascontiguousarray(start)


def _run(skel: Skeleton, pk: _Packed, targets: np.ndarray, goals: np.ndarray, start: np.ndarray,
         warm: bool, method: str, tol: float, tol_ang: float, max_iter: int | None,
         base_first: bool, root: RootTransform | None, restarts: int
         ) -> tuple[np.ndarray, np.ndarray]:
    if method not in METHODS:
        raise ValueError(f"unknown IK method {method!r}; use one of {', '.join(METHODS)}")
    if not np.all(np.isfinite(targets)) or not np.all(np.isfinite(goals)):
        raise ValueError("IK targets must be finite")
    r = root or RootTransform()
    nf, nt = targets.shape[0], targets.shape[1]
    out = np.empty((nf, len(skel), 3))
    info = np.empty((nf, nt, 3))
    status = _solver()(
        METHODS[method], skel.parent, skel.offset, skel.llimit, skel.ulimit, skel.stiffness,
        r.rotation, r.position, pk.chains, pk.chain_len, pk.eff_off, pk.axis_local, pk.pos_w,
        pk.ori_w, np.ascontiguousarray(targets, np.float64),
        np.ascontiguousarray(goals, np.float64), start, skel.rest, _NO_RESET, bool(warm),
        float(tol), float(tol_ang), int(DEFAULT_MAX_ITER[method] if max_iter is None else
                                        max_iter),
        bool(base_first), DEFAULT_LAMBDA, DEFAULT_MAX_STEP, int(restarts), HYBRID_SWEEPS, out,
        info,
    )
    _check(status)
    return out, info


class IKNotHere(RuntimeError):
    """The IK was asked for inside ``without_ik()``."""


_REFUSED = ThreadFlag()  # without_ik(): on this thread, solving raises IKNotHere


@contextmanager
def without_ik():
    """On this thread, while inside: solving raises ``IKNotHere``. The app reads what is
    cached that way on its derive thread and hands what needs solving to its IK child
    (drumtutor.core.motion.worker): seconds of solving here would hold the GIL the UI runs on."""
    with _REFUSED.held():
        yield


def _solver():
    """The solver kernel compiled ahead of time when it was built (no numba to load or
    compile: drumtutor/core/compiled/aot.py), else numba's."""
    if _REFUSED.raised:
        raise IKNotHere("the IK is not solved on this thread")
    return aot.kernel("solve_frames") or _solve_frames


_NO_RESET = np.zeros(0, np.int32)
_STATUS = {1: "IK targets, directions and start poses must be finite",
           2: "goal directions must be non-zero vectors"}


def _check(status: int) -> None:
    if status:
        raise ValueError(_STATUS.get(status, f"IK kernel status {status}"))


def solve(
    skel: Skeleton,
    goals: Goal | Sequence[Goal],
    pose: np.ndarray | None = None,
    *,
    from_rest: bool = True,
    rest: np.ndarray | None = None,
    root: RootTransform | None = None,
    method: str = DEFAULT_METHOD,
    tol: float = DEFAULT_TOL,
    tol_ang: float = DEFAULT_TOL_ANG,
    max_iter: int | None = None,
    base_first: bool = False,
    restarts: int = DEFAULT_RESTARTS,
) -> Solution:
    """Solve one frame: every goal's chain in turn, in one native call.

    ``pose`` (J, 3) is the current pose (default: the skeleton's rest pose); joints outside
    the goals' chains keep it.  ``from_rest`` resets the chains' joints to ``rest``
    (default ``skel.rest``) before solving; ``False`` warm-starts from ``pose``.
    ``root`` places the humanoid in the world (targets are world positions).
    ``method``: "hybrid" (default), "dls" or "ccd" (the thesis's).  ``base_first`` affects
    the CCD sweeps only.
    """
    gl = [goals] if isinstance(goals, Goal) else list(goals)
    if not gl:
        raise ValueError("no IK goals")
    pk = _pack([g.chain for g in gl], [g.target is not None for g in gl],
               [g.axis if g.direction is not None else None for g in gl], [g.weight for g in gl])
    tg = np.zeros((1, len(gl), 3))
    dr = np.zeros((1, len(gl), 3))
    for t, g in enumerate(gl):
        if g.target is not None:
            tg[0, t] = np.asarray(g.target, np.float64).reshape(3)
        if g.direction is not None:
            if g.axis is None:
                raise ValueError("an orientation goal needs the effector axis it is about")
            dr[0, t] = _unit_rows(np.asarray(g.direction, np.float64).reshape(1, 3))[0]
    start = _start_pose(skel, [g.chain for g in gl], pose, rest, from_rest)
    out, info = _run(skel, pk, tg, dr, start, False, method, tol, tol_ang, max_iter, base_first,
                     root, restarts)
    return Solution(out[0], info[0, :, 0].copy(), info[0, :, 1].copy(),
                    info[0, :, 2].astype(np.int64))


def solve_batch(
    skel: Skeleton,
    chain: Chain,
    targets: np.ndarray | None,
    directions: np.ndarray | None = None,
    axis: np.ndarray | None = None,
    weight: float = 0.1,
    *,
    rest: np.ndarray | None = None,
    initial: np.ndarray | None = None,
    warm: bool = False,
    root: RootTransform | None = None,
    method: str = DEFAULT_METHOD,
    tol: float = DEFAULT_TOL,
    tol_ang: float = DEFAULT_TOL_ANG,
    max_iter: int | None = None,
    base_first: bool = False,
    restarts: int = DEFAULT_RESTARTS,
    return_info: bool = False,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Solve one chain for many frames in one native call -> poses ``(F, J, 3)``.

    ``targets (F, 3)`` world positions (None: orientation only); ``directions (F, 3)`` world
    goal directions for the effector-attached ``axis``.  ``initial`` (J, 3) is the pose of
    the joints outside the chain (default: the rest pose).  Default: every frame starts from
    the rest pose (``rest``, default ``skel.rest``).  ``warm=True``: frame 0 starts from
    ``initial`` and frame f from frame f-1's result.  With ``return_info`` also returns
    ``(F, 3)`` = (position error m, angle error rad, iterations) per frame.
    """
    if targets is None and directions is None:
        raise ValueError("a goal needs targets, directions, or both")
    nf = (targets if targets is not None else directions).shape[0]
    tg = np.zeros((nf, 1, 3))
    dr = np.zeros((nf, 1, 3))
    if targets is not None:
        tg[:, 0] = np.asarray(targets, np.float64).reshape(nf, 3)
    if directions is not None:
        if axis is None:
            raise ValueError("an orientation goal needs the effector axis it is about")
        dr[:, 0] = _unit_rows(np.asarray(directions, np.float64).reshape(nf, 3))
    pk = _pack([chain], [targets is not None], [axis if directions is not None else None],
               [weight])
    start = _start_pose(skel, [chain], initial, rest, not warm)
    out, info = _run(skel, pk, tg, dr, start, warm, method, tol, tol_ang, max_iter, base_first,
                     root, restarts)
    if return_info:
        return out, info[:, 0, :]
    return out


def solve_frames(
    skel: Skeleton,
    chains: Sequence[Chain],
    targets: np.ndarray,
    directions: np.ndarray | None = None,
    axes: Sequence[np.ndarray | None] | None = None,
    weights: Sequence[float] | None = None,
    *,
    positions: Sequence[bool] | None = None,
    initial: np.ndarray | None = None,
    rest: np.ndarray | None = None,
    warm: bool = False,
    root: RootTransform | None = None,
    method: str = DEFAULT_METHOD,
    tol: float = DEFAULT_TOL,
    tol_ang: float = DEFAULT_TOL_ANG,
    max_iter: int | None = None,
    base_first: bool = False,
    restarts: int = DEFAULT_RESTARTS,
) -> tuple[np.ndarray, np.ndarray]:
    """Several chains over many frames in one native call (a whole animation's IK).

    ``targets (F, T, 3)``: per frame, a world target for each of the ``T`` chains;
    ``positions[t]`` False makes chain t orientation-only (its targets are ignored).
    ``directions (F, T, 3)`` with ``axes[t]`` (None: no orientation goal for chain t) and
    ``weights[t]`` (metres, default 0.1).  Start poses as in ``solve_batch``.
    Returns ``(poses (F, J, 3), info (F, T, 3))`` with info = (position error m, angle
    error rad, iterations).
    """
    nt = len(chains)
    tg = np.asarray(targets, np.float64)
    if tg.ndim != 3 or tg.shape[1:] != (nt, 3):
        raise ValueError(f"targets must have shape (frames, {nt}, 3)")
    ax = list(axes) if axes is not None else [None] * nt
    if directions is None:
        ax = [None] * nt
        dr = np.zeros_like(tg)
    else:
        dr = np.asarray(directions, np.float64).reshape(tg.shape).copy()
        for t in range(nt):
            if ax[t] is not None:
                dr[:, t] = _unit_rows(dr[:, t])
    wt = list(weights) if weights is not None else [0.1] * nt
    has_pos = list(positions) if positions is not None else [True] * nt
    pk = _pack(list(chains), has_pos, ax, wt)
    start = _start_pose(skel, list(chains), initial, rest, not warm)
    return _run(skel, pk, np.ascontiguousarray(tg), np.ascontiguousarray(dr), start, warm, method,
                tol, tol_ang, max_iter, base_first, root, restarts)


class FrameSolver:
    """The same set of chain goals solved frame after frame, with little Python overhead.

    Chains, goal kinds (``positions[t]``: has a position goal; ``axes[t]``: the
    effector-attached axis of an orientation goal, or None) and solver settings are fixed
    once; ``solve`` then takes only the per-frame numbers.  This is what the live view
    calls every frame (``solve()`` repacks its goals on every call).
    """

    def __init__(
        self,
        skel: Skeleton,
        chains: Sequence[Chain],
        axes: Sequence[np.ndarray | None] | None = None,
        weights: Sequence[float] | None = None,
        positions: Sequence[bool] | None = None,
        *,
        rest: np.ndarray | None = None,
        root: RootTransform | None = None,
        method: str = DEFAULT_METHOD,
        tol: float = DEFAULT_TOL,
        tol_ang: float = DEFAULT_TOL_ANG,
        max_iter: int | None = None,
        base_first: bool = False,
        restarts: int = DEFAULT_RESTARTS,
    ) -> None:
        if method not in METHODS:
            raise ValueError(f"unknown IK method {method!r}; use one of {', '.join(METHODS)}")
        nt = len(chains)
        self.skel = skel
        self.chains = list(chains)
        ax = list(axes) if axes is not None else [None] * nt
        self._pk = _pack(self.chains, list(positions) if positions is not None else [True] * nt,
                         ax, list(weights) if weights is not None else [0.1] * nt)
        self._has_dir_any = any(a is not None for a in ax)
        self._rest = np.ascontiguousarray(skel.rest if rest is None else np.asarray(
            rest, np.float64).reshape(len(skel), 3))
        self._reset = np.ascontiguousarray(
            np.unique(np.concatenate([c.joints for c in self.chains])), np.int32)
        self.root = root or RootTransform()
        self._method = METHODS[method]
        self._settings = (float(tol), float(tol_ang),
                          int(DEFAULT_MAX_ITER[method] if max_iter is None else max_iter),
                          bool(base_first))
        self._restarts = int(restarts)
        self._tg = np.zeros((1, nt, 3))
        self._dr = np.zeros((1, nt, 3))
        self._start = np.zeros((len(skel), 3))
        self._out = np.zeros((1, len(skel), 3))
        self._info = np.zeros((1, nt, 3))

    @property
    def info(self) -> np.ndarray:
        """(T, 3) of the last solve: position error m, angle error rad, iterations."""
        return self._info[0]

    def solve(self, targets: np.ndarray, directions: np.ndarray | None = None,
              pose: np.ndarray | None = None, from_rest: bool = True) -> np.ndarray:
        """One frame: ``targets (T, 3)`` (rows of orientation-only chains are ignored),
        ``directions (T, 3)`` for the chains with an axis.  ``pose`` (J, 3): the current
        pose (default: rest); ``from_rest`` resets the chains to the rest pose first.
        Returns the solved pose (J, 3), a new array."""
        self._tg[0] = targets
        if directions is not None:
            self._dr[0] = directions
        elif self._has_dir_any:
            raise ValueError("this solver has orientation goals: pass their directions")
        st = self._start
        st[:] = self._rest if pose is None else pose
        pk = self._pk
        sk = self.skel
        tol, tol_ang, max_iter, base_first = self._settings
        # Finite checks, direction normalising and the reset to rest happen in the kernel:
        # this call is made every frame, and numpy's small-array calls cost microseconds.
        _check(_solver()(
            self._method, sk.parent, sk.offset, sk.llimit, sk.ulimit, sk.stiffness,
            self.root.rotation, self.root.position, pk.chains, pk.chain_len, pk.eff_off,
            pk.axis_local, pk.pos_w, pk.ori_w, self._tg, self._dr, st, self._rest,
            self._reset if from_rest else _NO_RESET, False, tol, tol_ang, max_iter, base_first,
            DEFAULT_LAMBDA, DEFAULT_MAX_STEP, self._restarts, HYBRID_SWEEPS, self._out,
            self._info))
        return self._out[0].copy()
