"""Motion benchmarks: the whole timeline of a 3-minute song with every pose at 48 frames/s,
the per-frame pose time, and the measurement behind the arm method (key poses solved from
rest and eased, against per-frame IK solved from rest or warm-started); and whole-process
``drumtutor check-motion`` on a 3-minute song with the collision model at every frame, as
the median of several runs, with where its time goes."""
from __future__ import annotations

import copy
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.rig import SIDE_PREFIX, DrummerRig
from drumtutor.core.song.files import load_song, save_song

FPS = 48


def best(f, n=3):
    out = None
    for _ in range(n):
        t = time.perf_counter()
        r = f()
        dt = time.perf_counter() - t
        out = (dt, r) if out is None or dt < out[0] else out
    return out


def long_song():
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    loops = int(np.ceil(180.0 / song.duration()))
    return song, kit, loops


def timeline_bench() -> None:
    song, kit, loops = long_song()
    t0 = time.perf_counter()
    rig = DrummerRig.for_kit(kit)
    t_rig = time.perf_counter() - t0
    Performance.build(kit, song, rig=rig)  # warm the numba kernels
    t_build, perf = best(lambda: Performance.build(kit, song, loops=loops, rig=rig))
    frames = np.arange(0.0, perf.length, 1.0 / FPS)
    t_poses, _ = best(lambda: perf.angles_many(frames))
    n = 200
    t_one, _ = best(lambda: [perf.angles_at(float(t)) for t in frames[:n]])
    t_scene, _ = best(lambda: [perf.scene_pose(float(t)) for t in frames[:n]])
    print(f"timeline: rock beat x{loops} = {perf.length:.0f} s, {len(perf.strokes)} strokes")
    print(f"  drummer set up at the kit (seating, rest pose):  {t_rig * 1000:7.1f} ms (once per kit)")
    print(f"  strokes + hand plan + every key pose:            {t_build * 1000:7.1f} ms")
    print(f"  all {len(frames)} poses at {FPS} fps (batch):          {t_poses * 1000:7.1f} ms")
    print(f"  => whole timeline with every pose:               {(t_build + t_poses) * 1000:7.1f} ms")
    print(f"  one pose (angles_at):                            {t_one / n * 1e6:7.1f} us")
    print(f"  one frame for the renderer (scene_pose):         {t_scene / n * 1e6:7.1f} us")


def plan_bench() -> None:
    """The sticking alone (decision 0008): planned at the song's tempo, reused slower,
    re-planned with the song-tempo plan as a preference faster; the drummer's reach table
    per kit; and ``drumtutor timeline`` as a whole process."""
    import subprocess

    from drumtutor.core.motion import plan as P

    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    loops = int(np.ceil(180.0 / song.duration()))
    P._REACH_CACHE.clear()
    t0 = time.perf_counter()
    P.reach_table(kit)
    t_reach = time.perf_counter() - t0
    t_cached, _ = best(lambda: P.reach_table(kit))
    n = len(P.planned_strokes(kit, song, loops=loops))
    print(f"sticking of rock beat x{loops} ({n} strokes), reach-aware:")
    print(f"  reach table, new kit (drummer seated, IK impacts):  {t_reach * 1000:7.1f} ms")
    print(f"  reach table, same kit again (cached):              {t_cached * 1000:7.3f} ms")
    for label, tempo in (("at the song's tempo", None), ("at 50 % (song-tempo plan reused)", 50),
                         ("at 200 BPM (re-planned, plan kept)", 200)):
        t, _ = best(lambda tempo=tempo: P.planned_strokes(kit, song, tempo, loops=loops))
        print(f"  plan {label:<40} {t * 1000:7.1f} ms")
    cmd = [sys.executable, "-m", "drumtutor.cli", "timeline", str(ROOT / "songs" / "rock-beat.toml"),
           "--loops", str(loops), "--json"]
    t, _ = best(lambda: subprocess.run(cmd, cwd=ROOT, capture_output=True, check=True))
    print(f"  drumtutor timeline --loops {loops} --json, whole process:  {t * 1000:7.0f} ms")


def arm_methods_bench() -> None:
    song, kit = load_song(ROOT / "songs" / "tom-fill.toml")
    rig = DrummerRig.for_kit(kit)
    perf = Performance.build(kit, song, 120, rig=rig)
    frames = np.arange(0.0, perf.length, 1.0 / FPS)
    ours = perf.angles_many(frames)
    print("arm method, tom fill at 120 BPM, both arms at 48 fps "
          f"({len(frames)} frames):")
    print(f"  {'method':<30} {'ms/frame':>8} {'impact err mm':>13} {'max jump deg':>12} "
          f"{'elbow below shoulder cm':>23}")

    def report(name, poses, seconds):
        impact = []
        for s in perf.strokes:
            if s.limb not in ("RH", "LH"):
                continue
            k = round(s.time * FPS)
            if abs(k / FPS - s.time) < 1e-9 and k < len(poses):
                _, tip = rig.stick(poses[k], s.limb)
                c, _, _ = perf.planner.impact(s.limb, s.hitpoint)
                impact.append(np.linalg.norm(tip - c.tip))
        jump = np.degrees(np.abs(np.diff(poses, axis=0)).max())
        drops = []
        for a in poses[:: max(1, len(poses) // 100)]:
            pos, _ = rig.forward(a)
            for side in ("RH", "LH"):
                p = SIDE_PREFIX[side]
                drops.append(pos[rig.skel.index(f"{p}_shoulder")][1]
                             - pos[rig.skel.index(f"{p}_elbow")][1])
        print(f"  {name:<30} {seconds / len(poses) * 1000:8.3f} {max(impact, default=0) * 1000:13.2f} "
              f"{jump:12.1f} {np.mean(drops) * 100:23.1f}")

    t, _ = best(lambda: perf.angles_many(frames))
    report("key poses + easing (ours)", ours, t)
    # The same stick-tip path followed frame by frame by IK.
    targets = {s: np.array([rig.stick(a, s)[1] for a in ours]) for s in ("RH", "LH")}
    def direction(a, side):
        butt, tip = rig.stick(a, side)
        return (tip - butt) / np.linalg.norm(tip - butt)

    dirs = {s: np.array([direction(a, s) for a in ours]) for s in ("RH", "LH")}
    for name, from_rest in (("per-frame IK, solve from rest", True),
                            ("per-frame IK, warm start", False)):
        def run(from_rest=from_rest):
            out = np.empty_like(ours)
            pose = rig.seated.copy()
            for f in range(len(frames)):
                for side in ("RH", "LH"):
                    arm = rig.arms[side]
                    pose = arm.solver.solve(targets[side][f][None], dirs[side][f][None],
                                            pose=pose,
                                            from_rest=from_rest)
                out[f] = pose
            return out

        t, poses = best(run, n=1)
        report(name, poses, t)


CHECK_RUNS = int(os.environ.get("BENCH_CHECK_RUNS", "7"))


def best_cpu(f, n=3):
    """(least CPU seconds of n calls, the result): CPU time is what a shared machine's
    load disturbs least."""
    out = None
    for _ in range(n):
        t = time.process_time()
        r = f()
        dt = time.process_time() - t
        out = (dt, r) if out is None or dt < out[0] else out
    return out


def check_motion_bench() -> None:
    """``drumtutor check-motion SONG --json`` as a user runs it: a fresh process each time
    (imports, the rig at the kit, the performance, every frame through the collision model,
    the JSON), numba's cache warm; then the same steps timed inside one process."""
    from drumtutor.core.motion.check import CHECK_FPS, check_performance, sweep, to_json

    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    loops = int(np.ceil(180.0 / song.duration()))
    long = copy.deepcopy(song)
    long.blocks = [copy.deepcopy(b) for _ in range(loops) for b in song.blocks]
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "rock-3min.toml"
        save_song(long, path, kit)
        cmd = [sys.executable, "-m", "drumtutor.cli", "check-motion", str(path), "--json"]
        # Warm: the performance read back from the cache (drumtutor.core.motion.cached), as on a
        # user's second and later runs; uncached: DRUMTUTOR_CACHE=off (numba's own cache
        # warm). numba probes for BLAS by importing scipy when it is there (0.2 s);
        # drumtutor does not depend on scipy, but ikpy (this bench's extra) brings it:
        # hidden, as a user's install has none.
        hide = Path(tmp) / "no-scipy"
        (hide / "scipy").mkdir(parents=True)
        (hide / "scipy" / "__init__.py").write_text(
            'raise ImportError("hidden: drumtutor does not depend on scipy")\n')
        path_env = os.pathsep.join(filter(None, [str(hide), os.environ.get("PYTHONPATH")]))
        base = dict(os.environ, PYTHONPATH=path_env)
        base.pop("PYTHONDONTWRITEBYTECODE", None)  # a user's Python keeps its .pyc files
        envs = {"warm (second and later runs, performance cached)":
                dict(base, DRUMTUTOR_CACHE=str(Path(tmp) / "cache")),
                "uncached (DRUMTUTOR_CACHE=off)": dict(base, DRUMTUTOR_CACHE="off")}
        for env in envs.values():  # the numba cache, the .pyc files and our cache
            subprocess.run(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, check=True)
        results = {}
        for _ in range(CHECK_RUNS):
            for label, env in envs.items():  # interleaved, so load spikes hit both alike
                r0 = os.times()
                t0 = time.perf_counter()
                subprocess.run(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, check=True)
                wall = time.perf_counter() - t0
                r1 = os.times()
                cpu = (r1.children_user - r0.children_user) + (r1.children_system
                                                                - r0.children_system)
                results.setdefault(label, []).append((wall, cpu))
        tl = [sys.executable, "-m", "drumtutor.cli", "timeline", str(path), "--json"]
        subprocess.run(tl, cwd=ROOT, env=envs[next(iter(envs))], stdout=subprocess.DEVNULL,
                       check=True)
        tl_walls = []
        for _ in range(CHECK_RUNS):
            t0 = time.perf_counter()
            subprocess.run(tl, cwd=ROOT, env=envs[next(iter(envs))], stdout=subprocess.DEVNULL,
                           check=True)
            tl_walls.append(time.perf_counter() - t0)
        song3, kit3 = load_song(path)
    t0 = time.process_time()
    rig = DrummerRig.for_kit(kit3)
    t_rig = time.process_time() - t0
    t_build, perf = best_cpu(lambda: Performance.build(kit3, song3, rig=rig))
    t_sweep, sw = best_cpu(lambda: sweep(perf))
    t_check, (checks, summary) = best_cpu(lambda: check_performance(perf))
    t_json, _ = best_cpu(lambda: __import__("json").dumps(to_json(checks, summary), indent=1))
    print(f"check-motion, whole process: rock beat x{loops} = {perf.length:.0f} s, "
          f"{len(perf.strokes)} strokes, {summary['frames']} frames at {CHECK_FPS:g} fps, "
          f"{len(sw.model.pairs)} pairs of shapes")
    for label, runs in results.items():
        walls = [w for w, _ in runs]
        cpus = [c for _, c in runs]
        print(f"  {label}: median of {CHECK_RUNS} runs {statistics.median(walls):.2f} s wall "
              f"(best {min(walls):.2f} s), {statistics.median(cpus):.2f} s CPU "
              f"(best {min(cpus):.2f} s)")
    print(f"  drumtutor timeline --json, whole process, warm: median of {CHECK_RUNS} runs "
          f"{statistics.median(tl_walls):.2f} s wall (best {min(tl_walls):.2f} s)")
    print(f"  load average {os.getloadavg()[0]:.1f} (the machine is shared)")
    print("  inside one process, CPU time (best of 3; the set-up's first call includes "
          "numba's first dispatch):")
    print(f"    drummer set up at the kit:                {t_rig * 1000:7.1f} ms")
    print(f"    performance (plan, key poses, clearance): {t_build * 1000:7.1f} ms")
    print(f"    every frame through the collision model:  {t_sweep * 1000:7.1f} ms")
    print(f"    check_performance (sweep + every figure): {t_check * 1000:7.1f} ms")
    print(f"    JSON out:                                 {t_json * 1000:7.1f} ms")
    print("    (the rest of a run: Python, numpy and numba imports and the song file)")


if __name__ == "__main__":
    timeline_bench()  # first: it times the drummer's set-up before anything caches it
    print()
    plan_bench()
    print()
    arm_methods_bench()
    print()
    check_motion_bench()
