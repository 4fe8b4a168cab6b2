"""``drumtutor view``: the running app's 3D view in another terminal (a tmux pane, an SSH
session), at this terminal's full size, with this terminal's own image protocol and
camera keys (arrows orbit, + - zoom, v the next camera, q quits). It waits for the app
when none is running and when the app restarts."""
from __future__ import annotations

import argparse
import json
import os
import select
import signal
import socket
import sys
import time

import numpy as np

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.render.encode import kitty
from drumtutor.core.render.share import decode_frame, recv_message, send_message, socket_path

CAMERAS = ("front", "drummer", "left", "right", "top")
ORBIT = 0.1745  # 10 degrees
MAX_IMAGE = 1280 * 720
KEYS = {b"\x1b[D": {"orbit": [-ORBIT, 0]}, b"\x1b[C": {"orbit": [ORBIT, 0]},
        b"\x1b[A": {"orbit": [0, ORBIT]}, b"\x1b[B": {"orbit": [0, -ORBIT]},
        b"+": {"zoom": 1.15}, b"=": {"zoom": 1.15}, b"-": {"zoom": 1 / 1.15}}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "view", help="the running app's 3D view in this terminal (a second window)",
        description="Attach to the running drumtutor app and show its 3D view at this "
                    "terminal's size (or in a native window: --window). Keys: arrows "
                    "orbit, + - zoom, v camera, q quit.")
    p.add_argument("--graphics", choices=["kitty", "sixel", "halfblock"], default=None,
                   help="how to draw (default: the best this terminal answers it offers)")
    p.add_argument("--window", action="store_true",
                   help="a native window instead of this terminal (needs a graphical "
                        "display: $DISPLAY)")
    p.set_defaults(func=run)


def pixel_request(mode: str, cols: int, rows: int, cell: tuple[int, int]) -> tuple[int, int]:
    """The frame size to ask for: the whole terminal but the status line."""
    rows = max(1, rows - 1)
    if mode == "halfblock":
        return cols, rows * 2
    w, h = cols * cell[0], rows * cell[1]
    if w * h > MAX_IMAGE:
        f = (MAX_IMAGE / (w * h)) ** 0.5
        w, h = int(w * f), int(h * f)
    return max(8, w), max(6, h)


def halfblock_ansi(image: np.ndarray) -> str:
    """The frame as lines of upper half blocks, one colour code per run of equal cells."""
    h = image.shape[0] - image.shape[0] % 2
    top, bottom = image[0:h:2].astype(np.int32), image[1:h:2].astype(np.int32)
    out = []
    for y in range(top.shape[0]):
        out.append(f"\x1b[{y + 1};1H")
        key = (top[y, :, 0] << 16 | top[y, :, 1] << 8 | top[y, :, 2]).astype(np.int64) << 24 | (
            bottom[y, :, 0] << 16 | bottom[y, :, 1] << 8 | bottom[y, :, 2])
        starts = np.flatnonzero(np.concatenate(([True], key[1:] != key[:-1])))
        ends = np.concatenate((starts[1:], [len(key)]))
        for a, b in zip(starts.tolist(), ends.tolist()):
            t, u = top[y, a], bottom[y, a]
            out.append(f"\x1b[38;2;{t[0]};{t[1]};{t[2]};48;2;{u[0]};{u[1]};{u[2]}m"
                       + "\u2580" * (b - a))
        out.append("\x1b[0m")
    return "".join(out)


class Screen:
    """Draws frames on this terminal in one protocol (pure but for ``write``)."""

    def __init__(self, mode: str, write, passthrough: bool = False,
                 placeholders: bool = True) -> None:
        self.mode = mode
        self.write = write
        self.passthrough = passthrough
        self.placeholders = placeholders
        self.image_id = 16 + os.getpid() % 216
        self._ids = (self.image_id, self.image_id + 256)  # direct placements take turns
        self.cells = (0, 0)
        self._placed = False

    def _delete_images(self) -> None:
        self._kitty("".join(kitty.delete(i) for i in (self.image_id + 256, self.image_id)))

    def resize(self, cols: int, rows: int) -> None:
        if self.mode == "kitty" and self._placed:
            self._delete_images()
        self.cells = (cols, rows)
        self._placed = False
        self.write("\x1b[2J")

    def _kitty(self, cmd: str) -> None:
        self.write(kitty.tmux_passthrough(cmd) if self.passthrough else cmd)

    def draw(self, image: np.ndarray) -> None:
        cols, rows = self.cells
        rows = max(1, rows - 1)
        if self.mode == "kitty":
            c, r = min(cols, kitty.MAX_CELLS), min(rows, kitty.MAX_CELLS)
            wrap = kitty.tmux_passthrough if self.passthrough else None
            if not self.placeholders:
                # At the corner, with two ids in turn: the new frame covers the old one
                # before the old one is deleted (no gap while a frame arrives).
                new, old = self._ids
                self._ids = (old, new)
                self.write("\x1b[1;1H" + kitty.frame(image, new, c, r, wrap=wrap,
                                                     placeholders=False) + kitty.delete(old))
                self._placed = True
                return
            self.write(kitty.frame(image, self.image_id, c, r, wrap=wrap))
            if not self._placed:  # the placeholders, once per size
                lines = kitty.placeholder_lines(c, r)
                self.write("".join(f"\x1b[{y + 1};1H\x1b[38;5;{self.image_id}m{line}\x1b[0m"
                                   for y, line in enumerate(lines)))
                self._placed = True
        elif self.mode == "sixel":
            from drumtutor.core.render.encode import sixel  # numba: only when drawing sixel

            self.write("\x1b[1;1H" + sixel.encode(image))
        else:
            self.write(halfblock_ansi(image))

    def status(self, text: str) -> None:
        cols, rows = self.cells
        self.write(f"\x1b[{rows};1H\x1b[0m\x1b[2K{text[: max(0, cols - 1)]}")

    def close(self) -> None:
        if self.mode == "kitty" and self._placed:
            self._delete_images()


class Client:
    """The connection to the app: (re)connects, sends the size and the camera moves,
    yields frames; waits for the app when it is not (or no longer) there."""

    def __init__(self, path=None) -> None:
        self.path = path or socket_path()
        self.sock: socket.socket | None = None
        self.size = (0, 0)

    def connect(self) -> bool:
        s = socket.socket(socket.AF_UNIX, socket.SOCK_STREAM)
        try:
            s.connect(str(self.path))
        except OSError:
            s.close()
            return False
        self.sock = s
        if self.size != (0, 0):
            self.send({"size": list(self.size)})
        return True

    def send(self, cmd: dict) -> None:
        if "size" in cmd:
            self.size = tuple(cmd["size"])
        if self.sock is not None:
            try:
                send_message(self.sock, json.dumps(cmd).encode())
            except OSError:
                self.drop()

    def receive(self):
        """The next frame (t, image), or None when the app went away."""
        try:
            data = recv_message(self.sock) if self.sock is not None else None
        except (OSError, ValueError):
            data = None
        if data is None:
            self.drop()
            return None
        return decode_frame(data)

    def drop(self) -> None:
        if self.sock is not None:
            self.sock.close()
        self.sock = None


def run(args: argparse.Namespace) -> int:
    if args.window:
        if args.graphics:
            raise DrumtutorError("--graphics is for a terminal: a --window draws its own")
        from drumtutor.cli.view_window import run_window

        return run_window()
    import termios
    import tty

    if not (sys.stdin.isatty() and sys.stdout.isatty()):
        raise DrumtutorError("drumtutor view shows the app's 3D view on a terminal: "
                             "run it in one")
    from drumtutor.core.render.encode.detect import Graphics, detect

    found = detect(sys.stdin.fileno(), sys.stdout.fileno())
    tmux = bool(os.environ.get("TMUX"))
    setup = found if args.graphics is None else Graphics(
        args.graphics, found.cell, tmux, "chosen",
        found.placeholders if found.mode == "kitty" else tmux)
    out = sys.stdout.fileno()

    def write(text: str) -> None:
        data = text.encode()
        while data:
            n = os.write(out, data)
            data = data[n:]

    screen = Screen(setup.mode, write, setup.passthrough, setup.placeholders)
    client = Client()
    resized = [True]
    signal.signal(signal.SIGWINCH, lambda *_: resized.__setitem__(0, True))
    old = termios.tcgetattr(sys.stdin.fileno())
    camera = 0
    write("\x1b[?1049h\x1b[?25l")
    try:
        tty.setcbreak(sys.stdin.fileno())
        waiting_since = None
        while True:
            if resized[0]:
                resized[0] = False
                cols, rows = os.get_terminal_size(out)
                screen.resize(cols, rows)
                client.send({"size": list(pixel_request(setup.mode, cols, rows, setup.cell))})
            if client.sock is None:
                if waiting_since is None:
                    waiting_since = time.monotonic()
                    screen.status(f"waiting for drumtutor ({client.path})… q quits")
                if not client.connect():
                    if _key_wait(0.5) == b"q":
                        return 0
                    continue
                waiting_since = None
                screen.status(f"drumtutor view · {setup.mode} · arrows orbit, + - zoom, "
                              "v camera, q quits")
            ready = select.select([client.sock, sys.stdin], [], [], 0.5)[0]
            if sys.stdin in ready:
                key = os.read(sys.stdin.fileno(), 16)
                if key in (b"q", b"\x03"):
                    return 0
                if key == b"v":
                    camera = (camera + 1) % len(CAMERAS)
                    client.send({"camera": CAMERAS[camera]})
                elif key in KEYS:
                    client.send(KEYS[key])
            if client.sock is not None and client.sock in ready:
                got = client.receive()
                if got is None:
                    screen.status("the app has ended: waiting for it to start again… q quits")
                    waiting_since = time.monotonic()
                    continue
                screen.draw(got[1])
    finally:
        screen.close()
        write("\x1b[0m\x1b[?25h\x1b[?1049l")
        termios.tcsetattr(sys.stdin.fileno(), termios.TCSADRAIN, old)
        client.drop()


def _key_wait(timeout: float) -> bytes | None:
    if select.select([sys.stdin], [], [], timeout)[0]:
        return os.read(sys.stdin.fileno(), 16)
    return None
