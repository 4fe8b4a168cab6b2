"""``drumtutor view --window``: the running app's 3D view in a native window, where a
graphical display exists (X11, or XWayland). The same socket, frames and camera keys as
the terminal viewer (``drumtutor.cli.view``), drawn by Tk, which comes with Python: no other
dependency, and nothing of it is loaded by the terminal viewer or the app.

The window asks the app for frames at its own pixel size (at most ``MAX_IMAGE`` pixels,
scaled up by Tk's zoom when the window is larger), follows resizes, waits for the app when
none is running and when it ends, and says so in its title. The socket is read by a
thread that hands each frame to Tk's loop (Tk itself is used from one thread only); when
frames come faster than Tk draws, only the newest is drawn.
"""
from __future__ import annotations

import os
import queue
import threading

import numpy as np

from drumtutor.core.base.errors import DrumtutorError

TITLE = "drumtutor view"
START_SIZE = (960, 540)
POLL_MS = 15
RETRY_S = 0.5


def ppm(image: np.ndarray) -> bytes:
    """A frame (h, w, 3 uint8) as binary PPM, which Tk's photo images read directly."""
    h, w = image.shape[:2]
    return b"P6 %d %d 255\n" % (w, h) + np.ascontiguousarray(image[..., :3], np.uint8).tobytes()


def request_size(width: int, height: int, max_pixels: int) -> tuple[int, int, int]:
    """(w, h, zoom): the frame to ask for so that, shown ``zoom`` times larger, it fills
    a ``width`` x ``height`` window within ``max_pixels``."""
    width, height = max(8, width), max(6, height)
    zoom = 1
    while (width // zoom) * (height // zoom) > max_pixels:
        zoom += 1
    return max(8, width // zoom), max(6, height // zoom), zoom


class Receiver(threading.Thread):
    """Connects (and reconnects) to the app and puts what happens on ``events``:
    ("frame", image), ("connected", None), ("gone", None). Commands to the app go through
    ``send`` from any thread."""

    def __init__(self, client, events: queue.Queue) -> None:
        super().__init__(name="drumtutor-view-window", daemon=True)
        self.client = client
        self.events = events
        self.stopping = threading.Event()
        self._lock = threading.Lock()

    def send(self, cmd: dict) -> None:
        with self._lock:
            self.client.send(cmd)

    def run(self) -> None:
        while not self.stopping.is_set():
            if self.client.sock is None:
                with self._lock:
                    connected = self.client.connect()
                if not connected:
                    self.stopping.wait(RETRY_S)
                    continue
                self.events.put(("connected", None))
            got = self.client.receive()
            if got is None:
                if not self.stopping.is_set():
                    self.events.put(("gone", None))
                continue
            self.events.put(("frame", got[1]))

    def stop(self) -> None:
        self.stopping.set()
        self.client.drop()


class ViewWindow:
    """The Tk window. ``client`` is a ``drumtutor.cli.view.Client`` (or one that behaves so)."""

    def __init__(self, client, root=None, max_pixels: int | None = None) -> None:
        import tkinter as tk

        from drumtutor.cli.view import CAMERAS, MAX_IMAGE, ORBIT

        self.tk = tk
        self.cameras = CAMERAS
        self.max_pixels = max_pixels or MAX_IMAGE
        self.root = root or tk.Tk()
        self.root.title(f"{TITLE} · waiting for drumtutor")
        self.root.configure(background="black")
        self.root.geometry(f"{START_SIZE[0]}x{START_SIZE[1]}")
        self.label = tk.Label(self.root, background="black", borderwidth=0,
                              highlightthickness=0)
        self.label.pack(fill="both", expand=True)
        self.photo = None    # the last frame, at the size it came
        self.shown = None    # what the label shows (the frame, zoomed)
        self.zoom = 1
        self.frames = 0
        self.camera = 0
        self.closed = False
        self.events: queue.Queue = queue.Queue()
        self.receiver = Receiver(client, self.events)
        self._asked: tuple[int, int] | None = None
        moves = {"<Left>": {"orbit": [-ORBIT, 0]}, "<Right>": {"orbit": [ORBIT, 0]},
                 "<Up>": {"orbit": [0, ORBIT]}, "<Down>": {"orbit": [0, -ORBIT]},
                 "<plus>": {"zoom": 1.15}, "<equal>": {"zoom": 1.15},
                 "<KP_Add>": {"zoom": 1.15}, "<minus>": {"zoom": 1 / 1.15},
                 "<KP_Subtract>": {"zoom": 1 / 1.15}}
        for key, cmd in moves.items():
            self.root.bind(key, lambda _e, c=cmd: self.receiver.send(c))
        self.root.bind("<v>", lambda _e: self.next_camera())
        for key in ("<q>", "<Escape>", "<Control-c>"):
            self.root.bind(key, lambda _e: self.close())
        self.root.protocol("WM_DELETE_WINDOW", self.close)
        self.root.bind("<Configure>", lambda _e: self._ask_size())

    # ---- what the user does -------------------------------------------------------------
    def next_camera(self) -> None:
        self.camera = (self.camera + 1) % len(self.cameras)
        self.receiver.send({"camera": self.cameras[self.camera]})

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        self.receiver.stop()
        self.root.destroy()

    # ---- the loop -----------------------------------------------------------------------
    def start(self) -> None:
        self._ask_size()
        self.receiver.start()
        self.root.after(POLL_MS, self._poll)

    def run(self) -> None:
        self.start()
        self.root.mainloop()

    def _ask_size(self) -> None:
        w, h = self.label.winfo_width(), self.label.winfo_height()
        if w <= 1 or h <= 1:  # not mapped yet: the size it opens at
            w, h = START_SIZE
        fw, fh, zoom = request_size(w, h, self.max_pixels)
        self.zoom = zoom
        if (fw, fh) != self._asked:
            self._asked = (fw, fh)
            self.receiver.send({"size": [fw, fh]})

    def _poll(self) -> None:
        if self.closed:
            return
        newest = None
        try:
            while True:
                kind, value = self.events.get_nowait()
                if kind == "frame":
                    newest = value
                elif kind == "connected":
                    self.root.title(f"{TITLE} · arrows orbit, + - zoom, v camera, q quits")
                    self._asked = None
                    self._ask_size()  # a restarted app learns this window's size
                elif kind == "gone":
                    self.root.title(f"{TITLE} · the app has ended: waiting for it")
        except queue.Empty:
            pass
        if newest is not None:
            self.show(newest)
        self.root.after(POLL_MS, self._poll)

    def show(self, image: np.ndarray) -> None:
        """Draw one frame (zoomed to fill the window when it was asked for smaller)."""
        self.photo = self.tk.PhotoImage(data=ppm(image), format="PPM")
        self.shown = self.photo.zoom(self.zoom) if self.zoom > 1 else self.photo
        self.label.configure(image=self.shown)
        self.frames += 1


def display_problem(env: dict[str, str] | None = None) -> str | None:
    """Why no native window can open here, or None."""
    env = dict(os.environ) if env is None else env
    if not env.get("DISPLAY"):
        return ("drumtutor view --window needs a graphical display (DISPLAY is not set); "
                "without one, drumtutor view shows the view in this terminal")
    try:
        import tkinter  # noqa: F401
    except ImportError:
        return "drumtutor view --window needs Tk (Debian: apt-get install python3-tk)"
    return None


def run_window() -> int:
    problem = display_problem()
    if problem:
        raise DrumtutorError(problem)
    import tkinter as tk

    from drumtutor.cli.view import Client

    try:
        root = tk.Tk()
    except tk.TclError as exc:
        raise DrumtutorError(f"drumtutor view --window: cannot open the display "
                             f"{os.environ.get('DISPLAY')}: {exc}") from None
    window = ViewWindow(Client(), root)
    try:
        window.run()
    except KeyboardInterrupt:
        pass
    finally:
        window.receiver.stop()
    return 0
