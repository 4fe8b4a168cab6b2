"""The 3D view pane: frames from ``drumtutor.core.render.worker.ViewportWorker`` drawn with the
best image protocol the terminal offers (``drumtutor.core.render.encode.detect``):

- **half-blocks**: two pixels a cell; only the cells that changed since the last frame
  are repainted (the strips are diffed on the render thread);
- **kitty**: the frame at up to the pane's pixel size, sent under one image id, either with a
  virtual placement (the pane's cells hold Unicode placeholders naming that id, written
  once; a resize or a mode switch deletes the image and writes them anew) or, where the
  terminal draws no placeholders, placed directly at the pane's corner;
- **sixel**: the frame at the pane's pixel size written at the pane's corner; whenever
  Textual repaints the pane's cells (which erases a sixel) the last frame is written
  again.

The worker renders off the UI thread, always the newest requested time, and encodes
there too; this widget swaps the strips in and writes the image bytes (through the
app's driver, in order with Textual's own output). A ``FrameBudget`` spaces the frames
so the bytes written stay within the link's budget (``--max-fps``, ``--low-bandwidth``).
"""
from __future__ import annotations

import os
import time
from typing import Any

from rich.color import Color
from rich.segment import Segment
from rich.style import Style
from textual.geometry import Region
from textual.message import Message
from textual.strip import Strip
from textual.widget import Widget

from drumtutor.core.motion.pose import PoseSource
from drumtutor.core.render.encode import kitty, sixel
from drumtutor.core.render.encode.detect import Graphics
from drumtutor.core.render.worker import FrameBudget, ViewportWorker
from drumtutor.tui.halfblock import HalfBlockEncoder, changed_spans, text_strips

# Bytes per second the view may write (the aim for a link: ≤ 150 KB/s half-blocks, ≤ 1 MB/s
# images), and a quarter of that on a low-bandwidth link.
BUDGET = {"halfblock": 120_000, "kitty": 900_000, "sixel": 900_000}
LOW_BANDWIDTH = 0.25
MAX_FPS = 15.0
MAX_PIXELS = 640 * 360  # an image frame's pixels at most (kitty scales it to the pane)


class FrameReady(Message):
    def __init__(self, time: float, strips: list[Strip] | None, payload: str | None,
                 spans: list[tuple[int, int, int]] | None, size: tuple[int, int]) -> None:
        super().__init__()
        self.time = time
        self.strips = strips      # None: keep the strips (kitty placeholders, sixel blanks)
        self.payload = payload    # image bytes to write, or None
        self.spans = spans        # half-blocks: the cells that changed; None: all
        self.size = size          # (cols, rows) the frame was made for


class ViewPane(Widget):
    DEFAULT_CSS = """
    ViewPane { width: 1fr; height: 1fr; min-width: 20; }
    """

    def __init__(self, pose_at: PoseSource, figure=None, graphics: Graphics | str = "halfblock",
                 max_fps: float | None = None, low_bandwidth: bool = False, **kwargs) -> None:
        super().__init__(**kwargs)
        self.pose_at = pose_at
        self.figure = figure  # drumtutor.core.motion.figure.Figure (--drummer), None: the default
        self.setup = graphics if isinstance(graphics, Graphics) else Graphics(graphics)
        self.mode = self.setup.mode if self.setup.mode != "none" else "halfblock"
        self.max_fps = max_fps or MAX_FPS
        self.low_bandwidth = low_bandwidth
        self.strips: list[Strip] = []
        self.frame_time: float | None = None
        self.frames = 0
        self.bytes_written = 0     # image bytes and half-block cells written (estimated)
        self.worker = None
        self.sink = None           # writes to the terminal; default: the app's driver
        self.image_id = 16 + os.getpid() % 216  # an 8-bit colour: survives 256-colour mode
        self._direct_ids = (self.image_id, self.image_id + 256)  # direct kitty placements
        self._encoder = HalfBlockEncoder()
        self._keys = None
        self._cells = (0, 0)
        self._pixels = (0, 0)
        self._last_payload: str | None = None
        self._pending: float | None = None
        self._timer = None
        self._resend_queued = False
        self._image_queued = False  # an image frame waits for the screen's paint
        self._frame_stamps: list[float] = []  # when frames were shown (monotonic)
        self.serve = os.environ.get("DRUMTUTOR_SHARE", "1") != "0"  # drumtutor view
        self.share = None
        self.share_error: str | None = None
        self._kit = None  # the kit as drawn, for viewers that attach later
        self.budget = self._new_budget()

    # ---- set-up --------------------------------------------------------------------------
    def _new_budget(self) -> FrameBudget:
        rate = BUDGET[self.mode] * (LOW_BANDWIDTH if self.low_bandwidth else 1.0)
        return FrameBudget(rate, max_fps=self.max_fps)

    def _cells_now(self) -> tuple[int, int]:
        return max(8, self.size.width), max(4, self.size.height)

    def pixel_size(self, cols: int, rows: int) -> tuple[int, int]:
        """The frame's pixels for ``cols`` x ``rows`` cells in the current mode."""
        if self.mode == "halfblock":
            return cols, rows * 2
        cw, ch = self.setup.cell
        w, h = cols * cw, rows * ch
        area = MAX_PIXELS * self.budget.scale ** 2
        if w * h > area:
            f = (area / (w * h)) ** 0.5
            w, h = int(w * f), int(h * f)
        return max(8, w), max(6, h)

    def start(self, kit) -> None:
        from drumtutor.core.render.loading import load_drummer

        cols, rows = self._cells_now()
        self._cells = (cols, rows)
        self._pixels = self.pixel_size(cols, rows)
        self._reset_strips()
        self.worker = _PaneWorker(self, *self._pixels, self._pose, cols=cols, rows=rows,
                                  on_frame=self._on_frame)
        self.worker.start()
        self.worker.set_kit(self.drawn_kit(kit))
        humanoid = self.figure.humanoid if self.figure is not None else None
        self.worker.do(lambda vp: vp.set_drummer(humanoid or load_drummer()))
        if self.serve:
            self._serve()

    def _serve(self) -> None:
        """Share the view with ``drumtutor view`` in other terminals (drumtutor.core.render.share):
        each viewer gets a worker of its own, drawing the same time as this pane."""
        from drumtutor.core.render.loading import load_drummer
        from drumtutor.core.render.share import ViewServer
        from drumtutor.core.render.worker import ViewportWorker

        def make_worker(w: int, h: int, on_frame):
            worker = ViewportWorker(w, h, self._pose, on_frame=on_frame)
            worker.start()
            if self._kit is not None:
                worker.set_kit(self._kit)
            humanoid = self.figure.humanoid if self.figure is not None else None
            worker.do(lambda vp: vp.set_drummer(humanoid or load_drummer()))
            return worker

        try:
            self.share = ViewServer(make_worker)
        except OSError as exc:  # another app serves there, or no private folder
            self.share_error = str(exc)

    def drawn_kit(self, kit):
        """The kit as drawn: with another figure (--drummer), its throne where that
        figure sits (drumtutor.core.motion.figure.Figure.fit_kit); the document's kit is untouched."""
        return self.figure.fit_kit(kit) if self.figure is not None else kit

    def _pose(self, t: float):
        return self.pose_at(t)

    def _reset_strips(self) -> None:
        """The cells for the mode: placeholders (kitty), blanks (sixel), or none yet."""
        cols, rows = self._cells
        self._keys = None
        if self.mode == "kitty" and self.setup.placeholders:
            style = Style(color=Color.from_ansi(self.image_id))
            lines = kitty.placeholder_lines(min(cols, kitty.MAX_CELLS), min(rows, kitty.MAX_CELLS))
            self.strips = [Strip([Segment(line, style)], min(cols, kitty.MAX_CELLS))
                           for line in lines]
        elif self.mode in ("sixel", "kitty"):  # the image lies over blank cells
            # in the pane's own background: where a frame is smaller than the pane (the
            # budget lowered its resolution) the rest is not the terminal's default (white
            # in a stock xterm, seen there)
            self.strips = [Strip.blank(cols, self.rich_style)] * rows
        else:
            self.strips = []

    # ---- on the render thread ------------------------------------------------------------
    def _on_frame(self, t: float, frame: Any) -> None:
        cols, rows = self._cells
        if frame.image is None:  # no OpenGL: the text schematic, whatever the mode
            self.post_message(FrameReady(t, text_strips(frame.text or [], cols), None, None,
                                         (cols, rows)))
            return
        image = frame.image
        if self.mode == "kitty":
            wrap = kitty.tmux_passthrough if self.setup.passthrough else None
            c, r = min(cols, kitty.MAX_CELLS), min(rows, kitty.MAX_CELLS)
            if self.setup.placeholders:
                payload = kitty.frame(image, self.image_id, c, r, wrap=wrap)
            else:
                # Two ids in turn: the new frame is placed over the old one before the old
                # one is deleted, so the pane never shows the gap while a frame arrives.
                new, old = self._direct_ids
                self._direct_ids = (old, new)
                payload = kitty.frame(image, new, c, r, wrap=wrap, placeholders=False) + \
                    kitty.delete(old)
            self.post_message(FrameReady(t, None, payload, None, (cols, rows)))
        elif self.mode == "sixel":
            self.post_message(FrameReady(t, None, sixel.encode(image), None, (cols, rows)))
        else:
            strips, keys = self._encoder.encode(image)
            spans = changed_spans(self._keys, keys)
            self._keys = keys
            self.post_message(FrameReady(t, strips, None, spans, (cols, rows)))

    # ---- on the UI thread ----------------------------------------------------------------
    def on_frame_ready(self, message: FrameReady) -> None:
        if message.size != self._cells:
            return  # made for the size before a resize
        self.frame_time = message.time
        self.frames += 1
        now = time.monotonic()
        self._frame_stamps.append(now)
        if len(self._frame_stamps) > 4000:
            del self._frame_stamps[:2000]
        if message.payload is not None:
            # Written after the screen's paint that is due, not before it: a key's answer
            # is then never queued behind an image the terminal must decode first (the
            # newest frame, once, however many arrived meanwhile).
            self._last_payload = message.payload
            if not self._image_queued:
                self._image_queued = True
                self.call_after_refresh(self._write_queued_image)
            return
        if message.strips is None:
            return
        text_frame = self.mode != "halfblock"
        self.strips = message.strips
        if message.spans is None or text_frame:
            self.refresh()
            self.budget.record(_strips_bytes(self.strips, None), now)
        else:
            regions = [Region(a, y, b - a + 1, 1) for y, a, b in message.spans]
            if regions:
                self.refresh(*regions)
            self.budget.record(_strips_bytes(self.strips, message.spans), now)

    def _write(self, data: str) -> None:
        if self.sink is not None:
            self.sink(data)
            return
        driver = getattr(self.app, "_driver", None)
        if driver is not None:
            driver.write(data)
            driver.flush()

    def _write_image(self) -> int:
        """Write the last image frame; returns the bytes written (0 when hidden)."""
        payload = self._last_payload
        if payload is None or not self.screen.is_active or not self.display:
            return 0
        if self.mode == "sixel" or (self.mode == "kitty" and not self.setup.placeholders):
            # Drawn at the cursor: put it at the pane's corner, and back where Textual left it.
            region = self.content_region
            data = f"\x1b7\x1b[{region.y + 1};{region.x + 1}H{payload}\x1b8"
        else:
            data = payload
        self._write(data)
        self.bytes_written += len(data)
        return len(data)

    def render_line(self, y: int) -> Strip:
        if self.mode == "sixel" and y == 0 and not self._resend_queued:
            # Textual is repainting the pane's cells, which erases the sixel: draw it again.
            self._resend_queued = True
            self.call_after_refresh(self._resend)
        if y < len(self.strips):
            return self.strips[y].crop(0, self.size.width)
        return Strip.blank(self.size.width, self.rich_style)

    def _write_queued_image(self) -> None:
        self._image_queued = False
        self.budget.record(self._write_image(), time.monotonic())

    def _resend(self) -> None:
        self._resend_queued = False
        self._write_image()

    def on_resize(self, event) -> None:
        cells = self._cells_now()
        if self.worker is not None and cells != self._cells:
            self._reconfigure(cells)

    def _reconfigure(self, cells: tuple[int, int]) -> None:
        if self.mode == "kitty":
            self._delete_image()
        self._cells = cells
        self._pixels = self.pixel_size(*cells)
        self._last_payload = None
        self._reset_strips()
        self.refresh()
        if self.worker is not None:
            self.worker.resize(*self._pixels, *cells)

    def set_mode(self, mode: str) -> None:
        """Switch the protocol (the kitty image is deleted when leaving kitty)."""
        if mode == self.mode:
            return
        if self.mode == "kitty":
            self._delete_image()
        self.mode = mode
        self.budget = self._new_budget()
        self._reconfigure(self._cells_now())

    def hide(self) -> None:
        """No view (the app's G key to none): the kitty image is deleted (the terminal
        keeps it until told), a sixel is painted over by the editors taking its place,
        and nothing is rendered for the pane meanwhile."""
        if self.mode == "kitty":
            self._delete_image()
        self._last_payload = None
        self._pending = None

    def show(self, mode: str) -> None:
        """Back from none, in ``mode``: the cells for it and a frame at once."""
        if mode != self.mode:
            self.set_mode(mode)
        else:
            self._reconfigure(self._cells_now())

    def _delete_image(self) -> None:
        ids = sorted({self.image_id, *self._direct_ids}, key=lambda i: i == self.image_id)
        cmd = "".join(kitty.delete(i) for i in ids)
        self._write(kitty.tmux_passthrough(cmd) if self.setup.passthrough else cmd)

    def request(self, t: float) -> None:
        """Ask for the frame at ``t``, now if the budget allows, else as soon as it does
        (the newest time wins)."""
        if self.worker is None:
            return
        if not (self.size.width and self.size.height and self.display):  # no room (narrow
            if self.share is not None:  # terminal, or no view): render for viewers only
                self.share.request(t)
            return
        now = time.monotonic()
        if self.budget.ready(now):
            self._pending = None
            self.worker.request(t)
            if self.share is not None:
                self.share.request(t)
            self._check_resolution()
            return
        self._pending = t
        if self._timer is None:
            delay = max(0.005, self.budget.interval - (now - self.budget._last))
            self._timer = self.set_timer(delay, self._flush)

    def _flush(self) -> None:
        self._timer = None
        if self._pending is not None:
            t, self._pending = self._pending, None
            self.request(t)

    def _check_resolution(self) -> None:
        """Follow the budget's resolution (image modes): a new pixel size when it moved."""
        if self.mode == "halfblock" or self.worker is None:
            return
        pixels = self.pixel_size(*self._cells)
        if abs(pixels[0] - self._pixels[0]) > self._pixels[0] * 0.1:
            self._pixels = pixels
            self.worker.resize(*pixels, *self._cells)

    @property
    def error(self) -> BaseException | None:
        return self.worker.error if self.worker is not None else None

    def on_unmount(self) -> None:
        self.stop()

    def stop(self) -> None:
        stats = os.environ.get("DRUMTUTOR_VIEW_STATS")  # bench/bench_tui.py reads these
        if stats and self.frames:
            import json

            with open(stats, "w", encoding="utf-8") as f:
                json.dump({"mode": self.mode, "frames": self.frames, "pixels": self._pixels,
                           "image_bytes": self.bytes_written, "stamp": time.monotonic(),
                           "frame_times": self._frame_stamps[-2000:]}, f)
        if self.mode == "kitty" and self._last_payload is not None:
            self._delete_image()  # the terminal keeps images until told: not after we exit
            self._last_payload = None
        if self.share is not None:
            self.share.close()
            self.share = None
        if self.worker is not None:
            self.worker.stop()
            self.worker = None


class _PaneWorker(ViewportWorker):
    """The pane's worker: a new kit goes to the viewers' workers too."""

    def __init__(self, pane: ViewPane, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.pane = pane

    def set_kit(self, kit) -> None:
        super().set_kit(kit)
        self.pane._kit = kit
        if self.pane.share is not None:
            self.pane.share.each_worker(lambda w: w.set_kit(kit))


def _strips_bytes(strips: list[Strip], spans) -> int:
    """About what Textual writes for these cells: each segment's text and its colours."""
    if spans is None:
        return sum(len(seg.text) * 3 + 40 for strip in strips for seg in strip)
    total = 0
    for y, a, b in spans:
        if y < len(strips):
            total += 10 + sum(len(seg.text) * 3 + 40 for seg in strips[y].crop(a, b + 1))
    return total
