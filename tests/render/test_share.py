"""The view shared over a Unix socket (``drumtutor view``): a viewer receives frames at
its own size; the app survives a viewer that dies or never reads; the viewer's client
survives the app's exit and reconnects when it starts again."""
from __future__ import annotations

import os
import socket
import stat
import threading
import time
from types import SimpleNamespace

import numpy as np

from drumtutor.cli.view import Client, Screen, halfblock_ansi
from drumtutor.core.render.share import ViewServer, send_message, socket_path
from tests.encode.decoders import kitty_images


class FakeWorker:
    """Stands in for a render worker: a frame of the viewer's size, its camera in it."""

    def __init__(self, w, h, on_frame):
        self.size = (w, h)
        self.on_frame = on_frame
        self.zoomed = 1.0
        self.stopped = False

    def request(self, t):
        w, h = self.size
        img = np.zeros((h, w, 3), np.uint8)
        img[..., 0] = int(t * 10) % 256
        img[..., 1] = min(255, int(self.zoomed * 100))
        img[: h // 2, : w // 2, 2] = 200
        self.on_frame(t, SimpleNamespace(image=img))

    def resize(self, w, h):
        self.size = (w, h)

    def zoom(self, f):
        self.zoomed *= f

    def orbit(self, *a):
        pass

    def use_camera(self, name):
        pass

    def stop(self, timeout=0.5):
        self.stopped = True


def _server(tmp_path, workers=None):
    def make(w, h, on_frame):
        worker = FakeWorker(w, h, on_frame)
        if workers is not None:
            workers.append(worker)
        return worker

    return ViewServer(make, tmp_path / "rt" / "drumtutor" / "view.sock")


def test_socket_is_private_and_in_the_runtime_directory(tmp_path):
    assert socket_path({"XDG_RUNTIME_DIR": "/run/user/7"}) == \
        socket_path({"XDG_RUNTIME_DIR": "/run/user/7"}).parent / "view.sock"
    assert str(socket_path({"XDG_RUNTIME_DIR": "/run/user/7"})).startswith("/run/user/7/")
    assert str(socket_path({})).startswith(f"/tmp/drumtutor-{os.getuid()}/")
    server = _server(tmp_path)
    try:
        assert stat.S_IMODE(server.path.stat().st_mode) == 0o600
        assert stat.S_IMODE(server.path.parent.stat().st_mode) == 0o700
    finally:
        server.close()
    assert not server.path.exists()


def test_viewer_receives_frames_at_its_size_with_its_camera(tmp_path):
    workers = []
    server = _server(tmp_path, workers)
    client = Client(server.path)
    try:
        assert client.connect()
        client.send({"size": [64, 36]})
        t, img = client.receive()  # the first frame comes on attaching
        assert img.shape == (36, 64, 3)
        client.send({"zoom": 2.0})
        t, img = client.receive()
        assert img[0, 0, 1] == 200  # its own camera (zoom) drew this frame
        server.request(3.0)
        t, img = client.receive()
        assert t == 3.0 and img[0, 0, 0] == 30
        # Several may attach, each with its own size.
        other = Client(server.path)
        assert other.connect()
        other.send({"size": [20, 10]})
        assert other.receive()[1].shape == (10, 20, 3)
        other.drop()
    finally:
        client.drop()
        server.close()


def _wait_for(cond, what: str, timeout: float = 30.0) -> None:
    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, what
        threading.Event().wait(0.01)


def test_the_app_survives_a_viewer_that_dies_or_never_reads(tmp_path):
    workers = []
    server = _server(tmp_path, workers)
    try:
        dead = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        dead.connect(str(server.path))
        send_message(dead, b'{"size": [32, 18]}')
        stuck = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)  # never reads
        stuck.connect(str(server.path))
        send_message(stuck, b'{"size": [1280, 720]}')
        _wait_for(lambda: len(workers) >= 2, "the server never took both viewers")
        dead.close()
        done = threading.Event()

        def play():
            for i in range(300):  # a long stretch of frames while one viewer is stuck
                server.request(i / 24)
            done.set()

        threading.Thread(target=play, daemon=True).start()
        assert done.wait(30), "the app waited on a viewer"
        stuck_viewer = next(v for v in server.viewers if v.size == (1280, 720))
        assert stuck_viewer.dropped > 0  # frames dropped, not queued
        # the dead one is gone (once the server has noticed: waited for, not slept on)
        _wait_for(lambda: all(v.size != (32, 18) for v in server.viewers),
                  "the dead viewer is still served")
        stuck.close()
    finally:
        server.close()


def test_the_viewer_waits_for_the_app_and_reconnects(tmp_path):
    path = tmp_path / "rt" / "drumtutor" / "view.sock"
    client = Client(path)
    assert not client.connect()  # no app yet: the viewer waits
    server = _server(tmp_path)
    assert client.connect()
    client.send({"size": [16, 8]})
    assert client.receive() is not None
    server.close()  # the app exits
    assert client.receive() is None and client.sock is None
    server = _server(tmp_path)  # and starts again
    try:
        assert client.connect()  # the size is sent again on reconnecting
        assert client.receive()[1].shape == (8, 16, 3)
    finally:
        client.drop()
        server.close()


def test_viewer_screen_draws_each_protocol():
    img = np.zeros((10, 12, 3), np.uint8)
    img[:5] = (250, 10, 10)
    out = []
    s = Screen("kitty", out.append)
    s.resize(12, 6)
    s.draw(img)
    s.draw(img)
    stream = "".join(out)
    assert stream.count("\U0010EEEE") == 12 * 5  # placeholders written once
    images = kitty_images(stream)
    assert len(images) == 2 and np.array_equal(images[-1][1], img)
    s.close()
    assert "a=d" in out[-1]
    # A kitty without placeholders: at the corner, two ids in turn, the covered one deleted.
    out.clear()
    s = Screen("kitty", out.append, placeholders=False)
    s.resize(12, 6)
    for _ in range(3):
        s.draw(img)
    stream = "".join(out)
    assert "\U0010EEEE" not in stream and stream.count("\x1b[1;1H\x1b_G") == 3
    shown = [k for k, _ in kitty_images(stream)]
    assert [k["i"] for k in shown] == [str(s.image_id), str(s.image_id + 256), str(s.image_id)]
    assert all(k["p"] == "1" and k["C"] == "1" and "U" not in k for k in shown)
    s.close()
    assert out[-1].count("a=d") == 2
    text = halfblock_ansi(img)
    assert text.count("\u2580") == 12 * 5
    assert text.count("\x1b[38;2;250;10;10;48;2;250;10;10m") == 2  # one run a line
