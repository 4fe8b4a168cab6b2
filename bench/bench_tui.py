"""The live app as a user runs it: a demo song played in tmux, for each view protocol at
120x40 and 80x24. Reports bytes written to the terminal per second (tmux pipe-pane),
view frames shown per second, CPU (% of one core) and RSS of the app while playing, RSS
idle, RSS after the play and two edits of the grid (the app's own, and its motion worker's child
while that still lives: it exits 20 s after its last job), and key-to-screen latency (a velocity key while playing until tmux's screen shows
it; median and worst of several presses: keys sent and the screen read every 2 ms
through one tmux control-mode client, bench/tmux_control.py); first the time to the grid and to the drummer
on a cold start, a new song and a warm start. Prints figures; asserts nothing.

    .venv/bin/python bench/bench_tui.py [--seconds 6] [--sizes 120x40,80x24]
                                        [--modes halfblock,kitty,sixel,none]
                                        [--repeat 3] [--skip-starts] [--presses]

At 80x24 the editor takes the whole width and the view is toggled in instead (V): the
figures with a view there are the view's (and the status line's), and the key is the
camera key ``v`` (the status line names the camera) since the grid's keys go to a grid
that is not shown. With ``--repeat N`` each figure is the median of N runs.

kitty and sixel are measured as written by the app (tmux passes kitty through with
allow-passthrough on; what the terminal outside then draws is not part of the figure).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from tmux_control import ControlClient

from drumtutor.tui.app import CAMERAS, NARROW_BELOW  # the app's own: the cameras' order, the width

ROOT = Path(__file__).resolve().parents[1]
APP = ROOT / ".venv" / "bin" / "drumtutor"
SONG = ROOT / "songs" / "rock-beat.toml"
TICK = os.sysconf("SC_CLK_TCK")


def tmux(sock: str, *args: str, check: bool = True) -> str:
    r = subprocess.run(["tmux", "-L", sock, *args], capture_output=True, text=True, check=False)
    if check and r.returncode != 0:
        raise RuntimeError(f"tmux {' '.join(args)}: {r.stderr.strip()}")
    return r.stdout


def screen(sock: str) -> str:
    return tmux(sock, "capture-pane", "-p", check=False)


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def rss_mib(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def children_rss_mib(pid: int) -> float:
    """RSS of the app's child processes (the motion worker while it lives)."""
    total = 0.0
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            kids = (task / "children").read_text().split()
        except OSError:
            continue
        for kid in kids:
            try:
                total += rss_mib(int(kid))
            except OSError:
                pass
    return total


def wait_for(pred, timeout: float, step: float = 0.05):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        got = pred()
        if got:
            return got
        time.sleep(step)
    return None


def run_one(mode: str, cols: int, rows: int, seconds: float, tmp: Path, run: int = 0) -> dict:
    sock = f"bench-tui-{os.getpid()}-{mode}-{cols}-{run}"  # a fresh server and files a run
    stats = tmp / f"stats-{mode}-{cols}-{run}.json"
    out = tmp / f"pipe-{mode}-{cols}-{run}.bin"
    env = (f"DRUMTUTOR_AUDIO=null COLORTERM=truecolor DRUMTUTOR_VIEW_STATS={stats} "
           f"TERM=tmux-256color DRUMTUTOR_CACHE={os.environ.get('DRUMTUTOR_CACHE', '')}")
    cmd = f"exec env {env} {APP} {SONG} --graphics {mode}"
    t0 = time.monotonic()
    tmux(sock, "new-session", "-d", "-s", "bench", "-x", str(cols), "-y", str(rows), cmd)
    control = None
    try:
        # Keys and screen reads without a process each; attached first, as a terminal
        # would be, so its arrival (a focus event, a redraw) is over before any figure.
        control = ControlClient(sock, "bench")
        tmux(sock, "set-option", "-p", "allow-passthrough", "on", check=False)
        pid = int(tmux(sock, "display-message", "-p", "#{pane_pid}").strip())
        grid = wait_for(lambda: "kick/pedal" in screen(sock), 60)
        t_grid = time.monotonic() - t0 if grid else float("nan")
        view_instead = cols < NARROW_BELOW and mode != "none"
        if view_instead:  # a narrow terminal: the view instead of the editor
            tmux(sock, "send-keys", "V")
            wait_for(lambda: "kick/pedal" not in screen(sock), 10)
        time.sleep(3.0)  # the drummer's performance and the first frames
        rss_idle = rss_mib(pid)
        tmux(sock, "pipe-pane", "-o", f"cat > {out}")
        tmux(sock, "send-keys", "F5")
        time.sleep(0.5)
        size0, cpu0, w0 = out.stat().st_size if out.exists() else 0, cpu_seconds(pid), \
            time.monotonic()
        time.sleep(seconds)
        size1, cpu1, w1 = out.stat().st_size, cpu_seconds(pid), time.monotonic()
        rss_play = rss_mib(pid)
        # Key to screen, while playing: + and - alternately; the grid's header shows it
        # (with the view instead of the editor: the next camera, named in the status line).
        lat = []
        velocity = 100
        for i in range(8):
            if view_instead:
                key, name = "v", CAMERAS[(i + 1) % len(CAMERAS)]
                want = re.compile(rf"camera: {name}\b")
            else:
                key, velocity = ("+", velocity + 8) if i % 2 == 0 else ("-", velocity - 8)
                want = re.compile(rf"\bvel(ocity)? {velocity}\b")  # the grid's header
            k0 = time.monotonic()
            control.command(f"send-keys -- {key}")
            if wait_for(lambda want=want: want.search(control.screen()), 5, step=0.002):
                lat.append((time.monotonic() - k0) * 1000)
            time.sleep(0.15)
        tmux(sock, "pipe-pane")
        # After two edits (a stroke added at the cursor and taken away again: each a new
        # song whose performance is built anew, by the motion worker's child process) and
        # the play, the app stopped and left alone.
        tmux(sock, "send-keys", "F5")
        if not view_instead:
            for _ in range(2):
                tmux(sock, "send-keys", "Space")
                time.sleep(3.0)
        time.sleep(4.0)
        rss_after, rss_child = rss_mib(pid), children_rss_mib(pid)
        tmux(sock, "send-keys", "C-q")  # quit (unsaved: asks again)
        time.sleep(0.3)
        tmux(sock, "send-keys", "C-q", check=False)
        wait_for(lambda: stats.exists(), 10)
    finally:
        if control is not None:
            control.close()
        tmux(sock, "kill-server", check=False)
    frames = 0.0
    if stats.exists():
        st = json.loads(stats.read_text())
        shown = [t for t in st["frame_times"] if w0 <= t <= w1]
        frames = len(shown) / (w1 - w0)
    return {"mode": mode, "size": f"{cols}x{rows}", "kbps": (size1 - size0) / (w1 - w0) / 1024,
            "fps": frames, "cpu": 100 * (cpu1 - cpu0) / (w1 - w0), "rss_idle": rss_idle,
            "rss_play": rss_play, "rss_after": rss_after, "rss_child": rss_child,
            "grid_s": t_grid, "lat_med": statistics.median(lat) if lat else float("nan"),
            "lat_max": max(lat) if lat else float("nan"), "lat_n": len(lat), "lat_all": lat,
            "key": "v" if view_instead else "+/-"}


def median_run(mode: str, cols: int, rows: int, seconds: float, tmp: Path,
               repeat: int) -> dict:
    """The median of each figure over ``repeat`` runs (the worst latency: the worst)."""
    runs = [run_one(mode, cols, rows, seconds, tmp, i) for i in range(repeat)]
    out = dict(runs[0])
    for k in ("kbps", "fps", "cpu", "rss_idle", "rss_play", "rss_after", "rss_child", "grid_s",
              "lat_med"):
        out[k] = statistics.median(r[k] for r in runs)
    out["lat_max"] = max(r["lat_max"] for r in runs)
    out["lat_n"] = sum(r["lat_n"] for r in runs)
    out["lat_all"] = [r["lat_all"] for r in runs]
    out["runs"] = repeat
    return out


def start_time(tmp: Path, label: str, cache: str, numba_cache: str | None,
               cols: int = 120, rows: int = 40) -> dict:
    """Seconds from launch to the grid, and to the drummer (the "preparing the drummer"
    line gone: the performance is in and its first frame requested); RSS then."""
    sock = f"bench-tui-start-{os.getpid()}-{label}"
    env = f"DRUMTUTOR_AUDIO=null TERM=tmux-256color DRUMTUTOR_CACHE={cache}"
    if numba_cache:
        env += f" NUMBA_CACHE_DIR={numba_cache}"
    cmd = f"exec env {env} {APP} {SONG} --graphics halfblock"
    t0 = time.monotonic()
    tmux(sock, "new-session", "-d", "-x", str(cols), "-y", str(rows), cmd)
    try:
        pid = int(tmux(sock, "display-message", "-p", "#{pane_pid}").strip())
        grid = wait_for(lambda: "kick/pedal" in screen(sock), 120, step=0.02)
        t_grid = time.monotonic() - t0 if grid else float("nan")
        # The progress line is shown from the grid's first paint until the performance is
        # in (a warm start may have it before the line is ever drawn).
        shown = wait_for(lambda: "preparing the drummer" in screen(sock), 3.0, step=0.02)
        ready = not shown or wait_for(lambda: "preparing the drummer" not in screen(sock), 180,
                                      step=0.02)
        t_drummer = time.monotonic() - t0 if ready else float("nan")
        time.sleep(2.0)
        rss = rss_mib(pid)
        tmux(sock, "send-keys", "C-q")
        time.sleep(0.3)
        # Nothing edited: the first ctrl+q quits, and the session may be gone already.
        tmux(sock, "send-keys", "C-q", check=False)
        time.sleep(0.5)
    finally:
        tmux(sock, "kill-server", check=False)
    return {"label": label, "grid_s": t_grid, "drummer_s": t_drummer, "rss": rss}


def start_bench() -> None:
    """Cold start (numba's cache and drumtutor's both empty), numba warm but the
    performance not cached (a new song), and warm (the second start of the same song)."""
    with tempfile.TemporaryDirectory() as tmp:
        t = Path(tmp)
        print(f"{'start':<44} {'grid s':>6} {'drummer s':>9} {'RSS 2 s later':>13}")
        for label, cache, numba in (
                ("cold (both caches empty)", str(t / "c1"), str(t / "n1")),
                ("numba warm, performance not cached", str(t / "c2"), None),
                ("warm (performance cached)", str(t / "c2"), None)):
            r = start_time(t, label.split()[0], cache, numba)
            print(f"{label:<44} {r['grid_s']:6.1f} {r['drummer_s']:9.1f} {r['rss']:12.0f}M",
                  flush=True)
        print(f"load average {os.getloadavg()[0]:.1f}")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=6.0)
    ap.add_argument("--sizes", default="120x40,80x24")
    ap.add_argument("--modes", default="halfblock,kitty,sixel,none")
    ap.add_argument("--starts-only", action="store_true", help="only the start times")
    ap.add_argument("--skip-starts", action="store_true", help="no start times")
    ap.add_argument("--repeat", type=int, default=1, help="runs per row (medians)")
    ap.add_argument("--presses", action="store_true",
                    help="also print every key press's latency, in order, run by run")
    args = ap.parse_args()
    if shutil.which("tmux") is None:
        print("bench_tui: tmux is not installed (apt-get install -y tmux): skipped")
        return 0
    if not args.skip_starts:
        start_bench()
    if args.starts_only:
        return 0
    print(f"{'mode':<10} {'size':<7} {'KB/s':>7} {'fps':>5} {'CPU%':>5} {'RSS idle':>8} "
          f"{'RSS play':>8} {'RSS after':>9} {'+child':>6} {'grid s':>6} "
          f"{'key ms med/max':>15} key")
    with tempfile.TemporaryDirectory() as tmp:
        # Every run starts warm, as a user's second start: the song's performance cached
        # (by one start of the app, whose kit and song are the cache's key).
        cache = Path(tmp) / "cache"
        start_time(Path(tmp), "warmup", str(cache), None)
        os.environ["DRUMTUTOR_CACHE"] = str(cache)
        for size in args.sizes.split(","):
            cols, rows = (int(v) for v in size.split("x"))
            for mode in args.modes.split(","):
                r = median_run(mode, cols, rows, args.seconds, Path(tmp), args.repeat)
                keys = 8 * args.repeat
                seen = "" if r["lat_n"] == keys else f" ({r['lat_n']}/{keys} keys seen)"
                print(f"{r['mode']:<10} {r['size']:<7} {r['kbps']:7.1f} {r['fps']:5.1f} "
                      f"{r['cpu']:5.0f} {r['rss_idle']:7.0f}M {r['rss_play']:7.0f}M "
                      f"{r['rss_after']:8.0f}M {r['rss_child']:5.0f}M "
                      f"{r['grid_s']:6.1f} {r['lat_med']:7.0f}/{r['lat_max']:<5.0f}  "
                      f"{r['key']}{seen}",
                      flush=True)
                if args.presses:
                    for n, lat in enumerate(r["lat_all"]):
                        print(f"    run {n + 1} presses (ms): "
                              + " ".join(f"{v:.0f}" for v in lat), flush=True)
        print(f"load average {os.getloadavg()[0]:.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
