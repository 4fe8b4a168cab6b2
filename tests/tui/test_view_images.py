"""The view pane with terminal images: kitty frames replace each other under one id (never
stacked) and are deleted on resize, mode switch and exit; sixel frames are written at the
pane's corner and again after Textual repaints the pane; half-blocks repaint only what
changed. What the pane writes is captured and decoded back to pixels."""
from __future__ import annotations

import itertools

import numpy as np

from drumtutor.core.render.encode.detect import Graphics
from tests.encode.decoders import kitty_commands, kitty_images, sixel_image
from tests.tui.conftest import SIZE, make_app, wait_until


def _app(rock, mode: str, placeholders: bool = True):
    app = make_app(*rock, graphics="halfblock")
    app.graphics_setup = Graphics(mode, (8, 16), placeholders=placeholders)
    return app


async def _frames(pilot, view, n: int) -> None:
    start = view.frames
    for i in range(n):
        view.request(0.1 * (i + 1))
        await wait_until(pilot, lambda i=i: view.frames >= start + i + 1)


async def _settled(pilot, view) -> None:
    """Until the render worker has finished or dropped every frame asked of it, and then
    no frame has come for a while (the app asks for none while idle). The worker's count
    is what tells a quiet moment from a frame still rendering on a loaded machine."""
    import asyncio

    def worker_idle() -> bool:
        s = view.worker.stats
        return s.rendered + s.dropped >= s.requested

    for _ in range(100):
        await wait_until(pilot, worker_idle, timeout=60.0)
        n = view.frames
        await asyncio.sleep(0.4)
        await pilot.pause()
        if view.frames == n and worker_idle():
            return
    raise AssertionError("the view never stops rendering")


async def test_kitty_frames_replace_each_other_and_are_deleted(rock):
    app = _app(rock, "kitty")
    written: list[str] = []
    async with app.run_test(size=SIZE) as pilot:
        view = app.view
        view.sink = written.append
        await wait_until(pilot, lambda: view.frames >= 1 and app.performance is not None)
        if view.worker.viewport is None or not view.worker.viewport.available:
            return  # no OpenGL here: the schematic is text in every mode (tested elsewhere)
        view.budget.max_fps = 1000.0
        await _frames(pilot, view, 3)
        stream = "".join(written)
        images = kitty_images(stream)
        assert len(images) >= 3
        assert {keys["i"] for keys, _ in images} == {str(view.image_id)}
        assert all(keys["a"] == "T" and keys["U"] == "1" for keys, _ in images)
        # The frame is the pane's pixel size (8x16 cells), within the pixel budget.
        cols, rows = view.size.width, view.size.height
        keys, pixels = images[-1]
        assert (keys["c"], keys["r"]) == (str(cols), str(rows))
        assert pixels.shape[1] * pixels.shape[0] <= 640 * 360
        assert abs(pixels.shape[1] / pixels.shape[0] - (cols * 8) / (rows * 16)) < 0.05
        assert pixels.std() > 5  # a picture, not a blank
        # The cells are placeholders naming the image, written once, not per frame.
        line = "".join(seg.text for seg in view.render_line(3))
        assert line.startswith("\U0010EEEE")
        # A resize deletes the image before the next one is sent.
        written.clear()
        await pilot.resize_terminal(100, 30)
        await wait_until(pilot, lambda: any(k.get("a") == "d" for k, _ in kitty_commands(
            "".join(written))))
        # Switching to half-blocks deletes it too; exit deletes it (below).
        written.clear()
        view.set_mode("halfblock")
        assert kitty_commands("".join(written))[0][0]["a"] == "d"
        view.set_mode("kitty")
        await _frames(pilot, view, 1)
        written.clear()
    deletes = [k for k, _ in kitty_commands("".join(written)) if k.get("a") == "d"]
    assert deletes and deletes[-1]["i"] == str(view.image_id)


async def test_kitty_direct_placement_puts_each_frame_over_the_last_then_deletes_it(rock):
    # For a kitty older than 0.28, WezTerm, Konsole: no Unicode placeholders.
    app = _app(rock, "kitty", placeholders=False)
    written: list[str] = []
    async with app.run_test(size=SIZE) as pilot:
        view = app.view
        view.sink = written.append
        await wait_until(pilot, lambda: view.frames >= 1 and app.performance is not None)
        if view.worker.viewport is None or not view.worker.viewport.available:
            return  # no OpenGL here: the schematic is text in every mode (tested elsewhere)
        view.budget.max_fps = 1000.0
        written.clear()
        await _frames(pilot, view, 4)
        stream = "".join(written)
        region = view.content_region
        corner = f"\x1b7\x1b[{region.y + 1};{region.x + 1}H\x1b_G"
        assert stream.count(corner) >= 4  # every frame drawn at the pane's corner
        commands = [k for k, _ in kitty_commands(stream) if "a" in k]
        shown = [k for k in commands if k["a"] == "T"]
        assert len(shown) >= 4
        assert all(k["p"] == "1" and k["C"] == "1" and "U" not in k for k in shown)
        # Two ids in turn; each new frame is followed by the delete of the one it covers,
        # so at most one frame is kept and the pane never shows a gap.
        for before, after in itertools.pairwise(shown):
            assert before["i"] != after["i"]
        for n, k in enumerate(commands):
            if k["a"] == "T" and n + 1 < len(commands):
                assert commands[n + 1] == {"a": "d", "d": "I", "i": next(
                    i for i in {str(view.image_id), str(view.image_id + 256)} if i != k["i"]),
                    "q": "2"}
        images = kitty_images(stream)
        assert images[-1][1].std() > 5  # a picture, not a blank
        # The cells under the image are blank (no placeholder characters), in the pane's
        # background, not the terminal's default (white in a stock xterm).
        line = view.render_line(3)
        assert "".join(seg.text for seg in line).strip() == ""
        assert all(seg.style is not None and seg.style.bgcolor is not None for seg in line)
        written.clear()
    deletes = {k["i"] for k, _ in kitty_commands("".join(written)) if k.get("a") == "d"}
    assert deletes == {str(view.image_id), str(view.image_id + 256)}  # nothing left at exit


async def test_sixel_frames_at_the_pane_corner_and_after_repaints(rock):
    app = _app(rock, "sixel")
    written: list[str] = []
    async with app.run_test(size=SIZE) as pilot:
        view = app.view
        view.sink = written.append
        await wait_until(pilot, lambda: view.frames >= 1 and app.performance is not None)
        if view.worker.viewport is None or not view.worker.viewport.available:
            return
        view.budget.max_fps = 1000.0
        await _frames(pilot, view, 2)
        region = view.content_region
        last = written[-1]
        assert last.startswith(f"\x1b7\x1b[{region.y + 1};{region.x + 1}H\x1bPq")
        assert last.endswith("\x1b\\\x1b8")
        pixels = sixel_image(last)
        assert pixels.shape[:2] == (region.height * 16, region.width * 8) or \
            pixels.shape[0] * pixels.shape[1] <= 640 * 360
        assert pixels.std() > 5
        # A repaint of the pane (here: a full refresh) erases a sixel: it is written again,
        # with no new frame rendered for it.
        await _settled(pilot, view)
        last, frames, n = written[-1], view.frames, len(written)
        view.refresh()
        await wait_until(pilot, lambda: len(written) > n)
        assert written[-1] == last and view.frames == frames


async def test_half_blocks_repaint_only_the_cells_that_changed(rock):
    app = make_app(*rock, graphics="halfblock")
    async with app.run_test(size=SIZE) as pilot:
        view = app.view
        await wait_until(pilot, lambda: view.frames >= 1 and app.performance is not None)
        if view.worker.viewport is None or not view.worker.viewport.available:
            return
        regions = []
        real = view.refresh

        def spy(*r, **kw):
            regions.append(r)
            return real(*r, **kw)

        view.refresh = spy
        view.budget.max_fps = 1000.0
        await _frames(pilot, view, 3)
        partial = [r for r in regions if r]
        assert partial, "later frames repaint regions, not the whole pane"
        cells = sum(reg.width * reg.height for r in partial for reg in r) / len(partial)
        assert cells < 0.6 * view.size.width * view.size.height
        # What is shown is still the whole latest frame.
        assert len(view.strips) == view.size.height
        assert np.all([s.cell_length == view.size.width for s in view.strips])


async def test_a_progress_line_until_the_drummer_is_ready(rock):
    app = make_app(*rock, graphics="halfblock")
    async with app.run_test(size=SIZE) as pilot:
        # Shown from the start (the grid works meanwhile), gone once the drummer is ready.
        assert "preparing the drummer" in app._preparing_line
        before = app._preparing_line.split(" s… · ", 1)[1]
        await wait_until(pilot, lambda: app.performance is not None)
        await wait_until(pilot, lambda: "preparing" not in app.message)
        assert app.message == before  # the line as it was


async def test_an_image_waits_for_the_paint_that_is_due(rock):
    """A frame that arrives while a key's paint is due is written after that paint, so
    the key's answer is never queued behind an image the terminal must decode first; and
    of two frames that arrive before it, only the newest is written."""
    from drumtutor.tui.view_pane import FrameReady

    app = _app(rock, "sixel")
    order: list[str] = []
    async with app.run_test(size=SIZE) as pilot:
        view = app.view
        view.sink = lambda data: order.append(f"image {data.count('OLD')}{data.count('NEW')}")
        await wait_until(pilot, lambda: view.frames >= 1 and app.performance is not None)
        await _settled(pilot, view)
        view.request = lambda t: None  # no frames of its own from now on
        for _ in range(5):
            await pilot.pause()
        real = app._display

        def display(screen, update):
            if update is not None and app.grid.velocity == 108:
                order.append("paint")
            return real(screen, update)

        app._display = display
        order.clear()
        app.grid.action_velocity(1)  # the header changes: a paint is due
        for payload in ("OLD", "NEW"):
            view.on_frame_ready(FrameReady(view.frame_time, None, payload, None, view._cells))
        await wait_until(pilot, lambda: any(o.startswith("image") for o in order))
        await pilot.pause()
    images = [o for o in order if o.startswith("image")]
    assert order and order[0] == "paint", order
    assert images == ["image 01"], order  # the newest frame, once
