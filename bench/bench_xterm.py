"""Key to screen in a real sixel terminal: the app in xterm (``-ti vt340``, the X server a
virtual one, Xvfb), a demo song playing, a velocity key pressed (XTEST, from this process:
bench/xtest_keys.py) and the time until xterm's window shows the grid header's new
velocity, read back as pixels.
The same for half-blocks in the same xterm, as the peer, and (mode ``echo``) for the least
a program can do: bench/echo_peer.py answers the same keys in the same cells with one
small write, the floor of this terminal, X server and measurement. Prints figures;
asserts nothing.

    .venv/bin/python bench/bench_xterm.py [--presses 12] [--modes echo,sixel,halfblock,none] [--all]

tmux (bench/bench_tui.py) cannot draw sixel: it parses the images and drops them, so its
figure is the app's side only. Here the terminal decodes and draws every frame, and a key
waits for whatever xterm is busy with. Each latency runs from just before the key event
is sent to the first screen grab that differs in the header's cells, polled every ~2 ms
(a grab takes ~1-3 ms), so a figure may be that much late. (Until 2026-12-23 the key was
sent by an ``xdotool`` process, whose ~18 ms start was counted in every figure.)
Needs Xvfb, xterm and xdotool (Debian: ``apt-get install xvfb xterm xdotool``).
"""
from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_tui import wait_for  # the same polling, bounded
from xtest_keys import XKeys

ROOT = Path(__file__).resolve().parents[1]
APP = ROOT / ".venv" / "bin" / "drumtutor"
SONG = ROOT / "songs" / "rock-beat.toml"
COLS, ROWS = 120, 40
CELL_W, CELL_H, BORDER = 6, 13, 2  # xterm's "6x13" font and its default inner border
# The grid header's velocity ("vel 100 O"): row 1, after "block 1/4  32/32 steps  4/4  ".
HEADER = (1, 28, 44)  # row, first and last column


def grab(display: str, box: tuple[int, int, int, int]) -> bytes:
    from PIL import ImageGrab

    return ImageGrab.grab(bbox=box, xdisplay=display).tobytes()


def xdotool(display: str, *args: str) -> str:
    r = subprocess.run(["xdotool", *args], env={**os.environ, "DISPLAY": display},
                       capture_output=True, text=True, check=False)
    return r.stdout.strip()


def run(mode: str, display: str, presses: int, tmp: Path) -> dict:
    cache = tmp / "cache"
    cmd = ["xterm", "-display", display, "-ti", "vt340", "-fn", "6x13",
           "-geometry", f"{COLS}x{ROWS}+0+0", "-xrm", "XTerm*allowWindowOps: true",
           "-e", "env", "DRUMTUTOR_AUDIO=null", f"DRUMTUTOR_CACHE={cache}",
           f"DRUMTUTOR_HOME={tmp / 'home'}", "DRUMTUTOR_SHARE=0",
           *([sys.executable, str(Path(__file__).with_name("echo_peer.py"))] if mode == "echo"
             else [str(APP), str(SONG), "--graphics", mode])]
    log = open(tmp / f"xterm-{mode}.log", "w")  # noqa: SIM115 - closed with the terminal
    term = subprocess.Popen(cmd, stdout=log, stderr=log)
    row, c0, c1 = HEADER
    box = (BORDER + c0 * CELL_W, BORDER + row * CELL_H,
           BORDER + (c1 + 1) * CELL_W, BORDER + (row + 1) * CELL_H)
    lat: list[float] = []
    spawn: list[float] = []  # how long sending the key itself took
    keys = None
    try:
        win = wait_for(lambda: xdotool(display, "search", "--pid", str(term.pid)), 20, 0.1)
        if not win:
            log.flush()
            raise RuntimeError(f"xterm's window did not appear on {display} (exit {term.poll()}): "
                               f"{(tmp / f'xterm-{mode}.log').read_text()[-500:]}")
        win = win.split()[0]
        xdotool(display, "windowfocus", "--sync", win)
        blank = grab(display, box)
        if not wait_for(lambda: grab(display, box) != blank, 60, 0.1):
            raise RuntimeError("the app's grid never appeared in xterm")
        time.sleep(4.0)  # the drummer's performance (cached after the first run) and a frame
        keys = XKeys(display)
        keys.press("F5")
        time.sleep(1.0)
        for i in range(presses):
            key = "plus" if i % 2 == 0 else "minus"
            before = grab(display, box)
            time.sleep(0.1)
            if grab(display, box) != before:  # the header is not still: no figure
                continue
            t0 = time.monotonic()
            keys.press(key)
            sent = time.monotonic()
            if wait_for(lambda b=before: grab(display, box) != b, 5, 0.002):
                lat.append((time.monotonic() - t0) * 1000)
                spawn.append((sent - t0) * 1000)
            time.sleep(0.25)
        keys.press("F5")
    finally:
        if keys is not None:
            keys.close()
        term.terminate()
        try:
            term.wait(5)
        except subprocess.TimeoutExpired:
            term.kill()
        log.close()
    return {"mode": mode, "n": len(lat), "med": statistics.median(lat) if lat else float("nan"),
            "max": max(lat) if lat else float("nan"), "all": lat,
            "send": statistics.median(spawn) if spawn else float("nan")}


def started(measure):
    """``measure()``, tried once more if xterm did not start (seen now and then right
    after another run's X server went away: "Can't open display")."""
    try:
        return measure()
    except RuntimeError as exc:
        print(f"bench_xterm: {str(exc).splitlines()[0]}; trying once more", flush=True)
        return measure()


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--presses", type=int, default=12)
    ap.add_argument("--modes", default="echo,sixel,halfblock")
    ap.add_argument("--all", action="store_true", help="also print every press's latency")
    args = ap.parse_args()
    missing = [t for t in ("Xvfb", "xterm", "xdotool") if shutil.which(t) is None]
    if missing:
        print(f"bench_xterm: {', '.join(missing)} not installed: skipped")
        return 0
    # -displayfd: the server picks a free display and says which.
    r, w = os.pipe()
    server = subprocess.Popen(["Xvfb", "-displayfd", str(w), "-screen", "0", "1280x800x24",
                               "-nolisten", "tcp"], pass_fds=(w,), stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    os.close(w)
    with os.fdopen(r) as f:
        number = f.readline().strip()
    display = ":" + number
    try:
        def answers() -> bool:  # the socket may be there before the server listens
            return subprocess.run(["xdotool", "getdisplaygeometry"], capture_output=True,
                                  env={**os.environ, "DISPLAY": display},
                                  check=False).returncode == 0

        if not number or not wait_for(answers, 10, 0.05):  # no number: it never started
            print("bench_xterm: Xvfb did not start")
            return 1
        with tempfile.TemporaryDirectory() as tmp:
            print(f"{'mode (xterm -ti vt340, 120x40)':<32} {'key ms median':>13} {'worst':>6} "
                  f"{'presses seen':>12} {'of which sending ms':>20}")
            started(lambda: run("halfblock", display, 2, Path(tmp)))  # warm-up: cached
            for mode in args.modes.split(","):
                r = started(lambda mode=mode: run(mode, display, args.presses, Path(tmp)))
                print(f"{mode:<32} {r['med']:13.0f} {r['max']:6.0f} "
                      f"{r['n']:>5}/{args.presses} {r['send']:20.1f}", flush=True)
                if args.all:
                    print("    presses (ms): " + " ".join(f"{v:.0f}" for v in r["all"]))
        print(f"load average {os.getloadavg()[0]:.1f}")
    finally:
        server.terminate()
        server.wait()
    return 0


if __name__ == "__main__":
    sys.exit(main())
