"""The 3D view pane: frames from ``core.render.worker.ViewportWorker`` drawn as
half-blocks. The worker renders off the UI thread and always the newest requested time
(older requests are dropped), and converts each frame to strips there too; this widget
only swaps the finished strips in."""
from __future__ import annotations

from typing import Any

from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget

from core.motion.pose import PoseSource
from tui.halfblock import HalfBlockEncoder, text_strips


class FrameReady(Message):
    def __init__(self, time: float, strips: list[Strip]) -> None:
        super().__init__()
        self.time = time
        self.strips = strips


class ViewPane(Widget):
    DEFAULT_CSS = """
    ViewPane { width: 1fr; height: 1fr; min-width: 20; }
    """

    def __init__(self, pose_at: PoseSource, figure=None, **kwargs) -> None:
        super().__init__(**kwargs)
        self.pose_at = pose_at
        self.figure = figure  # core.motion.figure.Figure (--drummer), None: the default
        self.strips: list[Strip] = []
        self.frame_time: float | None = None
        self.frames = 0
        self.worker = None
        self._encoder = HalfBlockEncoder()
        self._cells = (0, 0)

    def start(self, kit) -> None:
        from core.render.loading import load_drummer
        from core.render.worker import ViewportWorker

        cols, rows = max(8, self.size.width), max(4, self.size.height)
        self._cells = (cols, rows)
        self.worker = ViewportWorker(cols, rows * 2, self._pose, cols=cols, rows=rows,
                                     on_frame=self._on_frame)
        self.worker.start()
        self.worker.set_kit(kit)
        humanoid = self.figure.humanoid if self.figure is not None else None
        self.worker.do(lambda vp: vp.set_drummer(humanoid or load_drummer()))

    def _pose(self, t: float):
        return self.pose_at(t)

    def _on_frame(self, t: float, frame: Any) -> None:
        """On the render thread: encode, then hand the strips to the UI thread."""
        cols, _ = self._cells
        strips = (self._encoder.strips(frame.image) if frame.image is not None
                  else text_strips(frame.text or [], cols))
        self.post_message(FrameReady(t, strips))

    def on_frame_ready(self, message: FrameReady) -> None:
        # Drop frames older than what is shown (the newest always wins).
        self.strips = message.strips
        self.frame_time = message.time
        self.frames += 1
        self.refresh()

    def on_resize(self, event) -> None:
        cols, rows = max(8, self.size.width), max(4, self.size.height)
        if self.worker is not None and (cols, rows) != self._cells:
            self._cells = (cols, rows)
            self.worker.resize(cols, rows * 2, cols, rows)

    def request(self, t: float) -> None:
        if self.worker is not None:
            self.worker.request(t)

    @property
    def error(self) -> BaseException | None:
        return self.worker.error if self.worker is not None else None

    def render_line(self, y: int) -> Strip:
        if y < len(self.strips):
            return self.strips[y].crop(0, self.size.width)
        return Strip.blank(self.size.width)

    def stop(self) -> None:
        if self.worker is not None:
            self.worker.stop()
            self.worker = None
