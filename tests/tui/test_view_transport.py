"""The 3D view pane, the transport keys, the half-block encoder and the entry point."""
from __future__ import annotations

import numpy as np
import pytest

from tests.tui.conftest import ROOT, SIZE, make_app, wait_until


@pytest.fixture
def transport(rock):
    from drumtutor.core.audio.transport import Transport

    tr = Transport.for_song(*rock)
    tr.prepare()
    yield tr
    tr.close()


async def test_starts_without_the_view(rock):
    app = make_app(*rock, graphics="none")
    async with app.run_test(size=SIZE) as pilot:
        assert app.view is None
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        assert app.performance is None  # nothing builds the drummer's motion for no view
        assert app.query_one("#editors").has_class("wide")


async def test_view_draws_half_blocks_at_the_cursor_time(rock):
    app = make_app(*rock, graphics="halfblock")
    async with app.run_test(size=SIZE) as pilot:
        view = app.view
        await wait_until(pilot, lambda: app.performance is not None and view.frames >= 1)
        assert view.error is None
        # The sticking under the grid is the drummer's own (the same plan as the view).
        assert app.strokes is app.performance.strokes
        assert app.sticking_revision == app.performance_revision == app.doc.revision
        assert len(view.strips) == view.size.height
        assert all(s.cell_length == view.size.width for s in view.strips)
        text = "".join(seg.text for seg in view.strips[view.size.height // 2])
        # OpenGL draws half-blocks; without it the schematic is text: either way, a picture.
        assert set(text) == {"\u2580"} or text.strip()
        # Moving the cursor asks for the pose at the cursor's time.
        await pilot.press("right", "right", "right", "right")
        want = app.grid.cursor_seconds()
        assert want > 0
        await wait_until(pilot, lambda: view.frame_time == pytest.approx(want))
        # Camera keys: another preset, an orbit, a zoom; each gives a new frame.
        for key in ("v", "ctrl+right", "f8"):
            n = view.frames
            await pilot.press(key)
            await wait_until(pilot, lambda n=n: view.frames > n)
        assert app.camera == "drummer" and app._orbit[0] > 0 and app._zoom > 1
        assert view.worker.viewport.camera_name == "drummer"
        # The kit editor shows the kit alone, the selected part highlighted.
        n = view.frames
        await pilot.press("f2", "down")
        await wait_until(pilot, lambda: view.frames > n)
        assert view.worker.stats.rendered >= view.frames - 1


async def test_play_stop_and_loop_keys(rock, transport):
    app = make_app(*rock, transport=transport)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f5")
        assert transport.playing
        await wait_until(pilot, lambda: app.grid.play_at is not None)
        assert "playing" in str(app.query_one("#header").render())
        # The position moves on; the grid highlights where the music is.
        first = app.grid.play_at
        await wait_until(pilot, lambda: app.grid.play_at != first)
        await pilot.press("f5")
        assert not transport.playing
        await wait_until(pilot, lambda: app.grid.play_at is None)
        # Loop the third block: playing starts there and stays in it.
        await pilot.press("n", "n", "f6")
        assert transport.playing and transport.looping == 2
        await wait_until(pilot, lambda: app.grid.play_at is not None)
        assert app.grid.play_at[0] == 2
        # Editing while playing re-derives the sound (no crash, the loop holds).
        await pilot.press("space")
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        assert transport.playing and transport.looping == 2
        await pilot.press("f6")  # back to the whole song
        assert transport.looping is None
        await pilot.press("f5")
        assert not transport.playing


async def test_no_transport_says_so(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f5")
        assert "no sound output" in app.message


def test_half_block_encoder_puts_top_pixel_in_front():
    from drumtutor.tui.halfblock import HalfBlockEncoder

    img = np.zeros((4, 3, 3), np.uint8)
    img[0, :] = (255, 0, 0)      # row 0 (top of cell row 0) red
    img[1, :] = (0, 0, 255)      # bottom of cell row 0 blue
    img[2, 1] = (0, 255, 0)      # one green top pixel in cell row 1
    strips = HalfBlockEncoder().strips(img)
    assert len(strips) == 2 and all(s.cell_length == 3 for s in strips)
    segs = list(strips[0])
    assert len(segs) == 1 and segs[0].text == "\u2580" * 3  # one run of equal cells
    assert segs[0].style.color.triplet == (252, 0, 0)
    assert segs[0].style.bgcolor.triplet == (0, 0, 252)
    row1 = list(strips[1])
    assert [s.text for s in row1] == ["\u2580"] * 3
    assert row1[1].style.color.triplet == (0, 252, 0)


def test_deriver_delivers_the_newest_revision(rock):
    import threading

    from drumtutor.tui.derive import Deriver, Job

    got: list[int] = []
    done = threading.Event()

    def on_sticking(rev, strokes):
        got.append(rev)
        if rev == 3:
            done.set()

    d = Deriver(on_sticking, debounce_s=0.2)
    try:
        for rev in range(4):  # a burst: only the last is computed
            d.submit(Job(rev, *rock))
        assert done.wait(10)
        assert got == [3]
    finally:
        d.stop()


def test_entry_point_opens_the_app_on_a_terminal(monkeypatch):
    import sys

    from drumtutor.cli import app as entry
    from drumtutor.tui import app as tui_app

    seen = {}

    def fake_run(self):
        seen["doc"] = self.doc
        seen["graphics"] = self.graphics
        seen["transport"] = self.transport
        seen["notices"] = self._notices

    monkeypatch.setattr(tui_app.DrumtutorApp, "run", fake_run)
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True, raising=False)
    monkeypatch.setattr(sys.stdin, "isatty", lambda: True, raising=False)
    assert entry.run_app(str(ROOT / "songs" / "shuffle.toml"), "kitty") == 0
    assert seen["doc"].song.title == "Shuffle"
    assert seen["doc"].song_path == (ROOT / "songs" / "shuffle.toml").resolve()
    # The protocol asked for is used (the cell size from the terminal, here none to ask).
    assert seen["graphics"] == "kitty"
    assert any(n.startswith("view: kitty") for n in seen["notices"])
    assert seen["transport"] is not None
    # A kit opens with a new song that saves to the untitled path.
    assert entry.run_app(str(ROOT / "kits" / "default.toml"), "none") == 0
    assert seen["doc"].song_path is None and seen["graphics"] == "none"
