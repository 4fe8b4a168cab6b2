"""``drumtutor view --window``: the app's 3D view in a native (Tk) window on a virtual X
display (Debian's Xvfb; skipped without it or without Tk): frames at the window's size,
pixel for pixel, the camera keys reaching the app, and the window outliving the app."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from drumtutor.cli.view import Client
from drumtutor.cli.view_window import ViewWindow, display_problem, ppm, request_size
from tests.render.test_share import _server

tk = pytest.importorskip("tkinter")


@pytest.fixture(scope="module")
def display():
    if shutil.which("Xvfb") is None:
        pytest.skip("no Xvfb (Debian package xvfb)")
    for n in range(91, 140):
        if not Path(f"/tmp/.X11-unix/X{n}").exists() and not Path(f"/tmp/.X{n}-lock").exists():
            break
    proc = subprocess.Popen(["Xvfb", f":{n}", "-screen", "0", "1280x800x24", "-nolisten",
                             "tcp"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 15
    while not Path(f"/tmp/.X11-unix/X{n}").exists():
        if time.monotonic() > deadline or proc.poll() is not None:
            proc.kill()
            pytest.skip("Xvfb did not start")
        time.sleep(0.05)
    yield f":{n}"
    proc.terminate()
    proc.wait(5)


def _pump(window, cond, timeout=20.0):
    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, "timed out waiting for the window"
        window.root.update()
        time.sleep(0.01)


def test_frames_at_the_window_size_keys_reach_the_app_and_it_waits_for_the_app(
        tmp_path, display):
    workers = []
    server = _server(tmp_path, workers)
    root = tk.Tk(screenName=display)
    window = ViewWindow(Client(server.path), root, max_pixels=320 * 200)
    try:
        root.geometry("640x400")
        window.start()
        _pump(window, lambda: window.frames >= 1 and workers)
        # The window is 640x400, the budget 320x200: half the size asked, shown twice as big.
        _pump(window, lambda: workers[-1].size == (320, 200) and window.photo.width() == 320)
        assert window.zoom == 2
        assert (window.shown.width(), window.shown.height()) == (640, 400)
        # What is shown is the app's frame, pixel for pixel (the fake worker's: a blue
        # top-left quarter).
        server.request(2.0)
        _pump(window, lambda: window.photo.get(300, 150)[0] == 20)
        assert window.photo.get(10, 10) == (20, 100, 200)
        assert window.shown.get(20, 20) == window.photo.get(10, 10)
        # The camera keys go to the app (the fake worker zooms its frame's green).
        window.root.focus_force()
        window.root.event_generate("<plus>", when="tail")
        _pump(window, lambda: workers[-1].zoomed > 1.1)
        # The app ends: the window stays and says it waits; the app starts again: frames.
        server.close()
        _pump(window, lambda: "waiting" in root.title())
        server = _server(tmp_path, workers)
        frames = window.frames
        _pump(window, lambda: window.frames > frames)
        assert "q quits" in root.title()
        assert workers[-1].size == (320, 200)  # the new app learned the window's size
        window.root.event_generate("<q>", when="tail")
        _pump(window, lambda: window.closed)
    finally:
        if not window.closed:
            window.close()
        server.close()


def test_the_frame_size_asked_for_a_window():
    assert request_size(640, 360, 640 * 360) == (640, 360, 1)
    assert request_size(1920, 1080, 640 * 360) == (640, 360, 3)
    assert request_size(2, 2, 100) == (8, 6, 1)


def test_frames_become_ppm_exactly():
    img = np.arange(4 * 3 * 3, dtype=np.uint8).reshape(3, 4, 3)
    data = ppm(img)
    assert data.startswith(b"P6 4 3 255\n") and data.endswith(img.tobytes())


def test_without_a_display_it_says_so_in_one_line(tmp_path):
    assert "DISPLAY is not set" in display_problem({})
    env = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "view", "--window"], env=env,
                       capture_output=True, text=True, timeout=60, check=False,
                       cwd=Path(__file__).resolve().parents[2])
    assert r.returncode == 1 and r.stderr.count("\n") == 1
    assert "needs a graphical display" in r.stderr
