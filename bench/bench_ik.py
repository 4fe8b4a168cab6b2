"""IK benchmark: our solvers against ikpy on the same 4-DOF arm, and whole-frame timings.

Prints readable lines only; nothing here asserts a time.  Run: ``.venv/bin/python
bench/bench_ik.py`` (``make bench`` runs it with the others).  numba compile time is kept
out of the timings (every kernel is warmed up first) and reported on its own line.
"""
from __future__ import annotations

import os
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from drumtutor.core.ik import FrameSolver, Goal, Skeleton, solve, solve_batch, solve_frames
from drumtutor.core.ik.synthetic import FOREARM, UPPER_ARM, bench_arm, humanoid
from drumtutor.core.motion.sitting import seat

N_TARGETS = int(os.environ.get("BENCH_IK_N", "1000"))
N_FRAMES = int(os.environ.get("BENCH_IK_N", "1000"))
TOL = 1e-3  # success: tip within 1 mm
SOLVE_TOL = 1e-4  # what every solver is asked for in the one-attempt comparison
METHODS = ("hybrid", "dls", "ccd")


def first_compile_seconds() -> tuple[float, float]:
    """(cold: empty numba cache, warm: cache filled) seconds for import + first solve,
    each in a fresh process so nothing is shared with this one."""
    code = (
        "import time; t = time.perf_counter()\n"
        "from drumtutor.core.ik import Goal, solve\n"
        "from drumtutor.core.ik.synthetic import bench_arm\n"
        "s = bench_arm(); c = s.chain('shoulder', 'tip')\n"
        "solve(s, Goal(c, target=[0.2, -0.3, 0.2]))\n"
        "print(time.perf_counter() - t)\n"
    )
    out = []
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for _ in range(2):
            res = subprocess.run([sys.executable, "-c", code], env=env, cwd=ROOT,
                                 capture_output=True, text=True, check=True)
            out.append(float(res.stdout.strip().splitlines()[-1]))
    return out[0], out[1]


def arm_targets(skel: Skeleton, seed: int) -> np.ndarray:
    """Tip positions of random poses inside the limits: every target is reachable."""
    rng = np.random.default_rng(seed)
    ch = skel.chain("shoulder", "tip")
    lo = np.where(np.isfinite(skel.llimit), skel.llimit, -np.pi)
    hi = np.where(np.isfinite(skel.ulimit), skel.ulimit, np.pi)
    out = np.empty((N_TARGETS, 3))
    for i in range(N_TARGETS):
        out[i] = skel.effector_position(ch, rng.uniform(lo, hi))
    return out


def ikpy_arm(skel: Skeleton):
    """The same arm as an ikpy chain: shoulder Y, X, Z (so R = Ry Rx Rz) then elbow X."""
    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink

    def bounds(j: int, a: int) -> tuple[float, float]:
        return float(skel.llimit[j, a]), float(skel.ulimit[j, a])

    z = np.zeros(3)
    links = [
        OriginLink(),
        URDFLink("shoulder_y", z, z, rotation=np.array([0.0, 1.0, 0.0]), bounds=bounds(0, 1)),
        URDFLink("shoulder_x", z, z, rotation=np.array([1.0, 0.0, 0.0]), bounds=bounds(0, 0)),
        URDFLink("shoulder_z", z, z, rotation=np.array([0.0, 0.0, 1.0]), bounds=bounds(0, 2)),
        URDFLink("elbow", np.array([0.0, -UPPER_ARM, 0.0]), z,
                 rotation=np.array([1.0, 0.0, 0.0]), bounds=bounds(1, 0)),
        URDFLink("tip", np.array([0.0, -FOREARM, 0.0]), z, joint_type="fixed"),
    ]
    return Chain(links, active_links_mask=[False, True, True, True, True, False])


def bench_arm_case(limited: bool) -> None:
    skel = bench_arm(limited)
    ch = skel.chain("shoulder", "tip")
    targets = arm_targets(skel, seed=2005 if limited else 2006)
    label = "limited" if limited else "no limits"
    print(f"-- 4-DOF arm (shoulder Z/X/Y + elbow, {UPPER_ARM} + {FOREARM} m), {label}, "
          f"{N_TARGETS} reachable targets, each solved from rest --")
    for method in METHODS:
        live = FrameSolver(skel, [ch], method=method)
        live.solve(targets[:1])  # warm-up (compile)
        solve(skel, Goal(ch, target=targets[0]), method=method)
        times = []
        errs = []
        inside = True
        for t in targets:
            t0 = time.perf_counter()
            pose = live.solve(t[None])
            times.append(time.perf_counter() - t0)
            errs.append(np.linalg.norm(skel.effector_position(ch, pose) - t))
            inside &= skel.within_limits(pose)
        api = []
        for t in targets[:200]:
            t0 = time.perf_counter()
            solve(skel, Goal(ch, target=t), method=method)
            api.append(time.perf_counter() - t0)
        runs = []
        for _ in range(3):
            t0 = time.perf_counter()
            solve_batch(skel, ch, targets, method=method)
            runs.append(time.perf_counter() - t0)
        batch = min(runs) / N_TARGETS
        errs_a = np.array(errs)
        print(f"  {method:11s} median {statistics.median(times) * 1e6:8.1f} us/solve "
              f"(FrameSolver; solve() {statistics.median(api) * 1e6:5.1f}, in one batch "
              f"{batch * 1e6:6.1f})  within 1 mm: {np.mean(errs_a < TOL) * 100:6.2f} %  "
              f"worst {errs_a.max() * 1e3:7.2f} mm  limits kept: {inside}")
    one_attempt_case(skel, ch, targets)


def one_attempt_case(skel: Skeleton, ch, targets: np.ndarray) -> None:
    """Ours and ikpy asked for the same tolerance (SOLVE_TOL) and given ONE attempt each
    from rest; then ours with its retries, counted apart. The hybrid's first attempt is
    exactly a DLS solve, so "dls, no restarts" is the hybrid held to one attempt."""
    print(f"   one attempt each, both asked for {SOLVE_TOL:g} (ours: metres at the tip; ikpy: "
          f"its portable tol = scipy ftol/xtol), success = within {TOL * 1e3:g} mm:")
    first = {}
    for method in ("dls", "ccd"):
        live = FrameSolver(skel, [ch], method=method, tol=SOLVE_TOL, restarts=0)
        live.solve(targets[:1])
        times, errs = [], []
        for t in targets:
            t0 = time.perf_counter()
            pose = live.solve(t[None])
            times.append(time.perf_counter() - t0)
            errs.append(np.linalg.norm(skel.effector_position(ch, pose) - t))
        first[method] = np.array(errs)
        label = f"ours {method}" + (" (= hybrid's 1st)" if method == "dls" else "")
        print(f"    {label:24s} median {statistics.median(times) * 1e6:8.1f} us/solve  "
              f"within 1 mm: {np.mean(first[method] < TOL) * 100:6.2f} %")
    try:
        chain = ikpy_arm(skel)
    except ImportError:
        print("    ikpy not installed: `.venv/bin/pip install ikpy` (bench-only) to compare")
        chain = None
    if chain is not None:
        import ikpy

        rest = np.zeros(6)
        rest[1:4] = skel.rest[0, [1, 0, 2]]
        rest[4] = skel.rest[1, 0]
        # Same FK: check one random pose so the comparison is fair.
        q = np.array([0.0, 0.3, -0.7, 0.5, -1.0, 0.0])
        ours = skel.effector_position(ch, np.array([[q[2], q[1], q[3]], [q[4], 0.0, 0.0]]))
        assert np.allclose(ours, chain.forward_kinematics(q)[:3, 3], atol=1e-9)
        for label, kwargs in ((f"ikpy {ikpy.__version__}, tol {SOLVE_TOL:g}", {"tol": SOLVE_TOL}),
                              (f"ikpy {ikpy.__version__}, defaults", {})):
            times, errs = [], []
            inside = True
            for t in targets:
                t0 = time.perf_counter()
                sol = chain.inverse_kinematics(t, initial_position=rest, **kwargs)
                times.append(time.perf_counter() - t0)
                errs.append(np.linalg.norm(chain.forward_kinematics(sol)[:3, 3] - t))
                for link, v in zip(chain.links[1:5], sol[1:5]):
                    lo, hi = link.bounds
                    inside &= bool(lo - 1e-9 <= v <= hi + 1e-9)
            errs_a = np.array(errs)
            print(f"    {label:24s} median {statistics.median(times) * 1e6:8.1f} us/solve  "
                  f"within 1 mm: {np.mean(errs_a < TOL) * 100:6.2f} %  (one scipy "
                  f"least_squares call; limits kept: {inside})")
    # Ours with retries: the hybrid retries exactly the targets its first attempt (a DLS
    # solve) misses by more than RESTART_MISS tolerances.
    from drumtutor.core.ik.solver import DEFAULT_RESTARTS, RESTART_MISS

    live = FrameSolver(skel, [ch], method="hybrid", tol=SOLVE_TOL)
    live.solve(targets[:1])
    times, errs = [], []
    for t in targets:
        t0 = time.perf_counter()
        pose = live.solve(t[None])
        times.append(time.perf_counter() - t0)
        errs.append(np.linalg.norm(skel.effector_position(ch, pose) - t))
    errs_a, times_a = np.array(errs), np.array(times)
    retried = first["dls"] > RESTART_MISS * SOLVE_TOL
    rescued = retried & (errs_a < TOL)
    print(f"   ours hybrid with its retries (1 CCD retry, then up to {DEFAULT_RESTARTS} seeded "
          f"restarts): within 1 mm: {np.mean(errs_a < TOL) * 100:6.2f} %; retried "
          f"{int(retried.sum())} of {len(targets)} targets ({np.mean(retried) * 100:.1f} %), "
          f"{int(rescued.sum())} of them rescued; median "
          f"{statistics.median(times_a[~retried]) * 1e6:.1f} us without a retry, "
          + (f"{statistics.median(times_a[retried]) * 1e6:.1f} us with"
             if retried.any() else "none retried"))


def frame_goals(skel: Skeleton, seed: int):
    """Chains and per-frame goals of one drumming frame: both arms to their stick tips,
    both legs to their toe tips with the foot direction, the head looking between the
    sticks.  Targets come from random poses in a drumming range (arms forward and bent,
    thighs near level, shanks near vertical), so they are reachable."""
    rng = np.random.default_rng(seed)
    neck = next(n for n in ("vc7", "vc4", "vc1", "skullbase") if skel.has_joint(n))
    head = "skullbase" if skel.has_joint("skullbase") else neck
    chains = [skel.chain(f"{s}_shoulder", f"{s}_stick_tip") for s in ("l", "r")]
    chains += [skel.chain(f"{s}_hip", f"{s}_toe_tip") for s in ("l", "r")]
    chains.append(skel.chain(neck, head))
    feet = []
    for s in ("l", "r"):
        j, toe = skel.site(f"{s}_toe_tip")
        jh, heel = skel.site(f"{s}_heel")
        c = skel.zero_centers()
        ax = (c[j] + toe) - (c[jh] + heel)
        feet.append(ax / np.linalg.norm(ax))
    axes = [None, None, feet[0], feet[1], np.array([0.0, 0.0, 1.0])]
    d = np.pi / 180
    targets = np.zeros((N_FRAMES, 5, 3))
    dirs = np.zeros((N_FRAMES, 5, 3))
    for f in range(N_FRAMES):
        pose = skel.rest.copy()
        for s, sx in (("l", 1.0), ("r", -1.0)):
            pose[skel.index(f"{s}_shoulder")] = [rng.uniform(-80, -10) * d,
                                                 rng.uniform(-20, 40) * d * sx,
                                                 rng.uniform(-10, 40) * d * sx]
            pose[skel.index(f"{s}_elbow")] = [rng.uniform(-120, -40) * d, 0.0, 0.0]
            pose[skel.index(f"{s}_hip")] = [rng.uniform(-95, -75) * d, 0.0,
                                            rng.uniform(0, 15) * d * sx]
            pose[skel.index(f"{s}_knee")] = [rng.uniform(75, 100) * d, 0.0, 0.0]
            pose[skel.index(f"{s}_ankle")] = [rng.uniform(-10, 20) * d, 0.0, 0.0]
        pose = skel.clamp(pose)
        pos, rot = skel.forward(pose)
        sites = skel.site_positions(pose)
        targets[f, 0] = sites["l_stick_tip"]
        targets[f, 1] = sites["r_stick_tip"]
        targets[f, 2] = sites["l_toe_tip"]
        targets[f, 3] = sites["r_toe_tip"]
        dirs[f, 2] = rot[chains[2].eff_joint] @ feet[0]
        dirs[f, 3] = rot[chains[3].eff_joint] @ feet[1]
        look = 0.5 * (sites["l_stick_tip"] + sites["r_stick_tip"]) - pos[skel.index(head)]
        dirs[f, 4] = look / np.linalg.norm(look)
    return chains, axes, targets, dirs


def seated_rest(skel: Skeleton) -> np.ndarray:
    """The rest pose a drummer is solved from: legs seated on pedals (``drumtutor.core.motion.sitting``),
    elbows bent 90 degrees.  (From the standing zero pose a straight leg sits on its knee
    limit, a singular start every gradient method needs extra restarts to leave.)"""
    sp = seat(skel, 0.55, np.array([-0.15, 0.08, 0.62]), np.array([0.30, 0.08, 0.55]))
    rest = sp.angles.copy()
    for s in ("l", "r"):
        rest[skel.index(f"{s}_elbow"), 0] = -np.pi / 2
    return skel.clamp(rest)


def bench_frame(name: str, skel: Skeleton) -> None:
    rest = seated_rest(skel)
    skel = replace(skel, rest=rest)
    chains, axes, targets, dirs = frame_goals(skel, seed=7)
    positions = [True, True, True, True, False]
    weights = [0.1] * 5
    for method in METHODS:
        # One FrameSolver call per frame, as the live view makes it; warmed up first.
        live = FrameSolver(skel, chains, axes, weights, positions, method=method)
        live.solve(targets[0], dirs[0])
        times = []
        for f in range(N_FRAMES):
            t0 = time.perf_counter()
            live.solve(targets[f], dirs[f])
            times.append(time.perf_counter() - t0)
        runs = []
        for _ in range(3):  # best of 3: one call is long enough to catch a load spike
            t0 = time.perf_counter()
            _, info = solve_frames(skel, chains, targets, dirs, axes, weights,
                                   positions=positions, method=method)
            runs.append(time.perf_counter() - t0)
        per_frame = min(runs) / N_FRAMES
        limb_ok = np.mean(np.all(info[:, :4, 0] < TOL, axis=1)) * 100
        head = np.degrees(np.median(info[:, 4, 1]))
        print(f"  {name:34s} {method:7s} median {statistics.median(times) * 1e6:7.1f} us/frame "
              f"(whole animation in one call: {per_frame * 1e6:7.1f} us/frame)  "
              f"4 limbs within 1 mm: {limb_ok:5.1f} %  head off by {head:4.1f} deg (median)")


def main() -> int:
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}, "
          f"numba {__import__('numba').__version__}, {os.cpu_count()} CPUs")
    cold, warm = first_compile_seconds()
    print(f"numba: import + first solve {cold:.2f} s with an empty cache (compile), "
          f"{warm:.2f} s with the cache filled")
    for limited in (False, True):
        bench_arm_case(limited)
    print(f"-- one frame: 2 arms -> stick tips, 2 legs -> toe tips + foot direction, head "
          f"direction; {N_FRAMES} frames, each from rest --")
    drummer = None
    try:
        from drumtutor.core.hanim.drummer import load_default_drummer

        drummer = load_default_drummer()
    except ImportError:
        print("  (the default drummer is not there yet: drumtutor.core.hanim.drummer)")
    if drummer is not None:
        skel = Skeleton.from_humanoid(drummer)
        bench_frame(f"default drummer ({len(skel)} joints)", skel)
        red = Skeleton.from_humanoid(drummer, "thesis")
        if len(red) != len(skel):
            bench_frame(f"default drummer, thesis set ({len(red)})", red)
    thesis = humanoid(full=False)
    bench_frame(f"synthetic, thesis set ({len(thesis)} joints)", thesis)
    full = humanoid(full=True)
    bench_frame(f"synthetic LOA-2-like ({len(full)} joints)", full)
    return 0


if __name__ == "__main__":
    sys.exit(main())
