"""Frame pacing for the app: a thread that renders the *latest* requested time.

The audio clock moves on whether or not a frame is ready, so a late frame is worth
nothing: requests overwrite each other, the thread always renders the newest one, and
frames that were never started are dropped (counted in ``stats``). The GL context must
live on the thread that uses it, so the worker builds its renderer itself by calling
``make_renderer()`` on its own thread.
"""
from __future__ import annotations

import copy
import os
import sys
import threading
import time
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from drumtutor.core.motion.pose import PoseSource

RenderFn = Callable[[float], Any]
# How much nicer than the rest of the process the rendering thread runs. llvmpipe draws on
# the CPU, in threads it starts from the thread that makes the GL context (which inherit
# its priority), and on a 2-core machine those and this thread took the CPU from the UI
# thread: a key's screen update of ~8 ms of work took 16-25 ms while a view played. A
# frame a few ms late goes unnoticed; a key that answers late does not.
RENDER_NICE = 10


def lower_this_threads_priority(step: int = RENDER_NICE) -> bool:
    """Make the calling thread (only it, and the threads it starts after) nicer by
    ``step``; False where that cannot be done (not Linux, where a process's threads each
    have their own nice value, or refused)."""
    if not sys.platform.startswith("linux") or step <= 0:
        return False
    try:
        tid = threading.get_native_id()
        os.setpriority(os.PRIO_PROCESS, tid, min(19, os.getpriority(os.PRIO_PROCESS, tid) + step))
    except OSError:
        return False
    return True


@dataclass
class WorkerStats:
    requested: int = 0
    rendered: int = 0
    dropped: int = 0
    fps: float = 0.0            # finished frames per second over the last ~second
    last_render_s: float = 0.0  # wall time of the last frame


class RenderWorker:
    """``make_renderer()`` -> ``render(t) -> frame`` (e.g. ``Viewport.draw`` after
    posing), called on the worker thread. ``request(t)`` from any thread; ``latest()``
    returns ``(t, frame)`` of the newest finished frame or None."""

    def __init__(self, make_renderer: Callable[[], RenderFn],
                 on_frame: Callable[[float, Any], None] | None = None) -> None:
        self._make = make_renderer
        self._on_frame = on_frame
        self._cond = threading.Condition()
        self._pending: float | None = None
        self._stop = False
        self._latest: tuple[float, Any] | None = None
        self._times: deque[float] = deque(maxlen=120)
        self.stats = WorkerStats()
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="render-worker", daemon=True)
        self._started = False

    def start(self) -> RenderWorker:
        if not self._started:
            self._started = True
            self._thread.start()
        return self

    def request(self, t: float) -> None:
        with self._cond:
            if self._pending is not None:
                self.stats.dropped += 1  # superseded before it was started
            self._pending = float(t)
            self.stats.requested += 1
            self._cond.notify()

    def latest(self) -> tuple[float, Any] | None:
        with self._cond:
            return self._latest

    def wait_for(self, t: float, timeout: float = 5.0) -> tuple[float, Any] | None:
        """Block until a frame for time >= ``t`` is finished (tests, video)."""
        deadline = time.monotonic() + timeout
        with self._cond:
            while (self._latest is None or self._latest[0] < t) and self.error is None:
                left = deadline - time.monotonic()
                if left <= 0:
                    break
                self._cond.wait(left)
            return self._latest

    def stop(self, timeout: float = 2.0) -> None:
        with self._cond:
            self._stop = True
            self._cond.notify_all()
        if self._started:
            self._thread.join(timeout)

    def _run(self) -> None:
        lower_this_threads_priority()  # before the GL context: llvmpipe's threads inherit it
        try:
            render = self._make()
        except Exception as exc:  # noqa: BLE001 - handed to the app through .error
            with self._cond:
                self.error = exc
                self._cond.notify_all()
            return
        while True:
            with self._cond:
                while self._pending is None and not self._stop:
                    self._cond.wait()
                if self._stop:
                    return
                t = self._pending
                self._pending = None
            t0 = time.perf_counter()
            try:
                frame = render(t)
            except Exception as exc:  # noqa: BLE001 - handed to the app through .error
                with self._cond:
                    self.error = exc
                    self._cond.notify_all()
                return
            t1 = time.perf_counter()
            with self._cond:
                self._latest = (t, frame)
                self.stats.rendered += 1
                self.stats.last_render_s = t1 - t0
                self._times.append(t1)
                recent = [x for x in self._times if x > t1 - 1.0]
                self.stats.fps = len(recent) / max(1e-6, min(1.0, t1 - recent[0])) \
                    if len(recent) > 1 else 0.0
                self._cond.notify_all()
            if self._on_frame is not None:
                self._on_frame(t, frame)


class ViewportWorker(RenderWorker):
    """The app's 3D pane: a ``Viewport`` living on the worker thread, drawing
    ``pose_at(t)``. View changes (kit, camera, size, markers) are queued with ``do`` and
    run on that thread before the next frame, since the GL context belongs to it; each
    also asks for a fresh frame at the last time, so a paused view still redraws.
    ``tick()`` asks for a frame at ``clock()`` (the audio position during playback)."""

    def __init__(self, width: int, height: int, pose_at: PoseSource,
                 clock: Callable[[], float] | None = None, cols: int = 60, rows: int = 24,
                 samples: int = 0, on_frame: Callable[[float, Any], None] | None = None) -> None:
        self.pose_at = pose_at
        self.clock = clock or (lambda: 0.0)
        self._commands: deque[Callable[[Any], None]] = deque()
        self._last_t = 0.0
        self.viewport = None

        def make() -> RenderFn:
            from drumtutor.core.render.viewport import Viewport

            vp = Viewport(width, height, cols=cols, rows=rows, samples=samples)
            self.viewport = vp

            def render(t: float) -> Any:
                while self._commands:
                    self._commands.popleft()(vp)
                return vp.draw(self.pose_at(t))

            return render

        super().__init__(make, on_frame)

    def do(self, command: Callable[[Any], None]) -> None:
        """Run ``command(viewport)`` on the worker thread, then redraw."""
        self._commands.append(command)
        self.request(self._last_t)

    def request(self, t: float) -> None:
        self._last_t = float(t)
        super().request(t)

    def tick(self) -> None:
        self.request(self.clock())

    # Common view changes, as commands.
    def set_kit(self, kit) -> None:
        """Show ``kit``; a copy is taken here, so the editor may go on changing its own
        kit while this thread draws (call again after each edit)."""
        snapshot = copy.deepcopy(kit)
        self.do(lambda vp: vp.set_kit(snapshot))

    def set_drummer(self, humanoid) -> None:
        self.do(lambda vp: vp.set_drummer(humanoid))

    def use_camera(self, name: str) -> None:
        self.do(lambda vp: vp.use_camera(name))

    def orbit(self, d_yaw: float, d_pitch: float) -> None:
        self.do(lambda vp: vp.orbit(d_yaw, d_pitch))

    def zoom(self, factor: float) -> None:
        self.do(lambda vp: vp.zoom(factor))

    def resize(self, width: int, height: int, cols: int | None = None,
               rows: int | None = None) -> None:
        self.do(lambda vp: vp.resize(width, height, cols, rows))

    def show_markers(self, on: bool) -> None:
        self.do(lambda vp: vp.show_markers(on))

    def select(self, part_id: str | None) -> None:
        self.do(lambda vp: vp.select(part_id))


class FrameBudget:
    """How often the view may send a frame, and at what share of its full resolution,
    so that what it writes stays within ``bytes_per_s`` (a link's budget): the interval
    between frames is the last frames' size over the budget, between ``1/max_fps`` and
    ``1/min_fps``; when even ``min_fps`` would overrun it, the resolution goes down
    (``scale``), and back up when frames fit easily. ``ready(now)`` before asking for a
    frame; ``record(nbytes, now)`` after writing one."""

    def __init__(self, bytes_per_s: float, max_fps: float = 15.0, min_fps: float = 2.0,
                 min_scale: float = 0.35) -> None:
        self.bytes_per_s = float(bytes_per_s)
        self.max_fps = max(0.5, float(max_fps))
        self.min_fps = min(float(min_fps), self.max_fps)
        self.min_scale = min_scale
        self.scale = 1.0
        self._avg = 0.0          # recent bytes per frame (moving average)
        self._last = -1e9        # when the last frame was written
        self._sent: deque[tuple[float, int]] = deque()
        self.frames = 0

    @property
    def interval(self) -> float:
        by_size = self._avg / self.bytes_per_s if self.bytes_per_s > 0 else 0.0
        return min(max(1.0 / self.max_fps, by_size), 1.0 / self.min_fps)

    def ready(self, now: float) -> bool:
        return now - self._last >= self.interval

    def record(self, nbytes: int, now: float) -> None:
        self.frames += 1
        self._avg = nbytes if self.frames == 1 else 0.7 * self._avg + 0.3 * nbytes
        self._last = now
        self._sent.append((now, nbytes))
        while self._sent and self._sent[0][0] < now - 2.0:
            self._sent.popleft()
        # Resolution: fit min_fps within the budget; recover when at max_fps there is room.
        if self._avg * self.min_fps > self.bytes_per_s and self.scale > self.min_scale:
            self.scale = max(self.min_scale, self.scale * 0.85)
        elif self._avg * self.max_fps < 0.5 * self.bytes_per_s and self.scale < 1.0:
            self.scale = min(1.0, self.scale * 1.1)

    def rate(self, now: float) -> float:
        """Bytes per second written over the last two seconds."""
        recent = [n for t, n in self._sent if t >= now - 2.0]
        return sum(recent) / 2.0
