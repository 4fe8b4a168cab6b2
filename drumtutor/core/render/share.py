"""The 3D view shared with other terminals (``drumtutor view``): a Unix socket in the
user's runtime directory (``$XDG_RUNTIME_DIR/drumtutor``, else ``/tmp/drumtutor-UID``,
the folder 0700, the socket 0600) on which the running app serves frames.

Each viewer says its pixel size and camera moves (JSON lines); the app gives it a render
worker of its own (its size, its camera) that draws the app's current time whenever the
app's own view does. Frames go out through one sender thread per viewer holding only the
newest frame: a viewer that lags gets fewer frames, one that dies is dropped; the app
never waits on a viewer. Messages both ways: a 4-byte big-endian length, then the bytes;
a frame is a JSON header line (time, width, height) and zlib-compressed RGB.
"""
from __future__ import annotations

import json
import os
import socket
import struct
import threading
import zlib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

MAX_MESSAGE = 64 << 20


def socket_path(env: dict[str, str] | None = None) -> Path:
    env = os.environ if env is None else env
    base = env.get("XDG_RUNTIME_DIR")
    folder = Path(base) / "drumtutor" if base else Path(f"/tmp/drumtutor-{os.getuid()}")
    return folder / "view.sock"


def _private_folder(folder: Path) -> None:
    folder.mkdir(mode=0o700, parents=True, exist_ok=True)
    st = folder.stat()
    if st.st_uid != os.getuid():
        raise PermissionError(f"{folder}: not ours")
    os.chmod(folder, 0o700)


def send_message(sock: socket.socket, data: bytes) -> None:
    sock.sendall(struct.pack(">I", len(data)) + data)


def recv_message(sock: socket.socket) -> bytes | None:
    """One message, or None when the other side closed."""
    head = _recv_exact(sock, 4)
    if head is None:
        return None
    (n,) = struct.unpack(">I", head)
    if n > MAX_MESSAGE:
        raise ValueError(f"a message of {n} bytes")
    return _recv_exact(sock, n)


def _recv_exact(sock: socket.socket, n: int) -> bytes | None:
    buf = bytearray()
    while len(buf) < n:
        chunk = sock.recv(n - len(buf))
        if not chunk:
            return None
        buf += chunk
    return bytes(buf)


def encode_frame(t: float, image: np.ndarray) -> bytes:
    h, w = image.shape[:2]
    head = json.dumps({"t": t, "w": w, "h": h}).encode() + b"\n"
    return head + zlib.compress(np.ascontiguousarray(image[..., :3]).tobytes(), 1)


def decode_frame(data: bytes) -> tuple[float, np.ndarray]:
    head, _, body = data.partition(b"\n")
    meta = json.loads(head)
    pixels = np.frombuffer(zlib.decompress(body), np.uint8)
    return meta["t"], pixels.reshape(meta["h"], meta["w"], 3)


class _Viewer:
    """One connected viewer: its render worker, its reader and its sender."""

    def __init__(self, server: ViewServer, conn: socket.socket) -> None:
        self.server = server
        self.conn = conn
        self.worker = None
        self.size = (0, 0)
        self._cond = threading.Condition()
        self._outbox: bytes | None = None
        self.sent = 0
        self.dropped = 0
        self.alive = True
        threading.Thread(target=self._read, name="view-share-read", daemon=True).start()
        threading.Thread(target=self._send, name="view-share-send", daemon=True).start()

    def _read(self) -> None:
        try:
            while self.alive:
                data = recv_message(self.conn)
                if data is None:
                    break
                self.server._command(self, json.loads(data))
        except (OSError, ValueError):
            pass
        self.close()

    def offer(self, frame: bytes) -> None:
        """The newest frame replaces one not yet sent (never waits)."""
        with self._cond:
            if self._outbox is not None:
                self.dropped += 1
            self._outbox = frame
            self._cond.notify()

    def _send(self) -> None:
        while True:
            with self._cond:
                while self._outbox is None and self.alive:
                    self._cond.wait()
                if not self.alive:
                    return
                frame, self._outbox = self._outbox, None
            try:
                send_message(self.conn, frame)
                self.sent += 1
            except OSError:
                self.close()
                return

    def close(self) -> None:
        if not self.alive:
            return
        self.alive = False
        with self._cond:
            self._cond.notify_all()
        try:
            # shutdown first: it wakes the reader blocked in recv and tells the viewer now
            # (a bare close from another thread does neither).
            self.conn.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self.conn.close()
        if self.worker is not None:
            self.worker.stop(timeout=0.5)
        self.server._gone(self)


class ViewServer:
    """Serves the app's view on ``path``. ``make_worker(width, height, on_frame)`` builds a
    started render worker for a viewer (the app's pose source, kit and drummer);
    ``request(t)`` after the app asks its own view for ``t``."""

    def __init__(self, make_worker: Callable[[int, int, Callable], Any],
                 path: Path | None = None) -> None:
        self.path = path or socket_path()
        self.make_worker = make_worker
        self.viewers: list[_Viewer] = []
        self._lock = threading.Lock()
        self._last_t = 0.0
        self._closed = False
        _private_folder(self.path.parent)
        if self.path.exists() or self.path.is_symlink():
            if _answers(self.path):
                raise OSError(f"{self.path}: another drumtutor serves its view there")
            self.path.unlink()  # left by an app that ended without closing it
        self._sock = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        old = os.umask(0o177)
        try:
            self._sock.bind(str(self.path))
        finally:
            os.umask(old)
        os.chmod(self.path, 0o600)
        self._sock.listen(8)
        threading.Thread(target=self._accept, name="view-share", daemon=True).start()

    def _accept(self) -> None:
        while not self._closed:
            try:
                conn, _ = self._sock.accept()
            except OSError:
                return
            with self._lock:
                self.viewers.append(_Viewer(self, conn))

    def _command(self, viewer: _Viewer, cmd: dict) -> None:
        if "size" in cmd:
            w, h = (max(8, min(int(v), 4096)) for v in cmd["size"])
            viewer.size = (w, h)
            if viewer.worker is None:
                viewer.worker = self.make_worker(
                    w, h, lambda t, frame, v=viewer: self._frame(v, t, frame))
            else:
                viewer.worker.resize(w, h)
        elif viewer.worker is None:
            return
        if "camera" in cmd:
            viewer.worker.use_camera(str(cmd["camera"]))
        if "orbit" in cmd:
            yaw, pitch = (float(v) for v in cmd["orbit"])
            viewer.worker.orbit(yaw, pitch)
        if "zoom" in cmd:
            viewer.worker.zoom(float(cmd["zoom"]))
        viewer.worker.request(self._last_t)

    def _frame(self, viewer: _Viewer, t: float, frame: Any) -> None:
        if frame.image is not None and viewer.alive:
            viewer.offer(encode_frame(t, frame.image))

    def _gone(self, viewer: _Viewer) -> None:
        with self._lock:
            if viewer in self.viewers:
                self.viewers.remove(viewer)

    def request(self, t: float) -> None:
        self._last_t = t
        with self._lock:
            viewers = list(self.viewers)
        for v in viewers:
            if v.worker is not None:
                v.worker.request(t)

    def each_worker(self, command: Callable[[Any], None]) -> None:
        """Run ``command(worker)`` for every viewer's worker (a new kit, say)."""
        with self._lock:
            viewers = list(self.viewers)
        for v in viewers:
            if v.worker is not None:
                command(v.worker)

    def close(self) -> None:
        self._closed = True
        try:
            try:
                self._sock.shutdown(socket.SHUT_RDWR)  # wakes the accepting thread
            except OSError:
                pass
            self._sock.close()
        finally:
            try:
                self.path.unlink()
            except OSError:
                pass
        with self._lock:
            viewers = list(self.viewers)
        for v in viewers:
            v.close()


def _answers(path: Path) -> bool:
    s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
    try:
        s.settimeout(0.5)
        s.connect(str(path))
        return True
    except OSError:
        return False
    finally:
        s.close()
