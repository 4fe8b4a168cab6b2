"""G switches the view's protocol while the app runs, through what the terminal offers,
half-blocks and none; leaving kitty deletes its image (the terminal keeps images until
told); none gives the editors the width; from none the view comes back, made then if the
app started without one."""
from __future__ import annotations

from drumtutor.core.render.encode.detect import Graphics
from drumtutor.tui.graphics_modes import cycle, next_mode
from tests.encode.decoders import kitty_commands
from tests.tui.conftest import SIZE, make_app, wait_until


def test_the_cycle_is_what_the_terminal_offers_then_half_blocks_and_none():
    both = Graphics("kitty", offered=("kitty", "sixel"))
    assert cycle(both, "kitty") == ["kitty", "sixel", "halfblock", "none"]
    assert [next_mode(both, m) for m in cycle(both, "kitty")] == [
        "sixel", "halfblock", "none", "kitty"]
    # Nothing detected (--graphics halfblock / none): half-blocks and none only.
    assert cycle(None, "none") == ["halfblock", "none"]
    assert cycle(Graphics("halfblock"), "halfblock") == ["halfblock", "none"]
    # A protocol chosen by hand is in the cycle even when the terminal did not say so.
    assert cycle(Graphics("sixel"), "sixel") == ["sixel", "halfblock", "none"]


def _screen_width_of(widget) -> int:
    return widget.region.width if widget.display else 0


async def test_g_hides_the_view_and_brings_it_back(rock):
    app = make_app(*rock, graphics="halfblock")
    async with app.run_test(size=SIZE) as pilot:
        view = app.view
        await wait_until(pilot, lambda: view.frames >= 1)
        editors = app.query_one("#editors")
        narrow = editors.region.width
        assert _screen_width_of(view) > 0
        await pilot.press("G")
        await wait_until(pilot, lambda: _screen_width_of(view) == 0)
        assert app.graphics == "none" and "no view" in app.message
        assert editors.region.width == SIZE[0] > narrow  # the editors take the width
        frames = view.frames
        await pilot.press("right", "right")  # no frames are made for a hidden view
        await pilot.pause()
        assert view.frames == frames
        await pilot.press("G")
        await wait_until(pilot, lambda: _screen_width_of(view) > 0 and view.frames > frames)
        assert app.graphics == "halfblock" and "half-blocks" in app.message
        assert editors.region.width == narrow


async def test_g_from_none_makes_the_view_it_started_without(rock):
    app = make_app(*rock, graphics="none")
    async with app.run_test(size=SIZE) as pilot:
        assert app.view is None
        await pilot.press("G")
        await wait_until(pilot, lambda: app.view is not None and app.view.frames >= 1
                         and app.performance is not None)
        assert app.graphics == "halfblock"
        assert _screen_width_of(app.view) > 0
        assert not app.query_one("#editors").has_class("wide")
        await pilot.press("G")  # and away again
        await wait_until(pilot, lambda: _screen_width_of(app.view) == 0)
        assert app.query_one("#editors").has_class("wide")


async def test_leaving_kitty_deletes_its_image_first(rock):
    app = make_app(*rock, graphics=Graphics("kitty", (8, 16), offered=("kitty", "sixel")))
    written: list[str] = []
    async with app.run_test(size=SIZE) as pilot:
        view = app.view
        view.sink = written.append
        await wait_until(pilot, lambda: view.frames >= 1)
        assert view.mode == "kitty"
        written.clear()
        await pilot.press("G")  # kitty -> sixel
        await wait_until(pilot, lambda: app.graphics == "sixel")
        commands = kitty_commands("".join(written))
        assert commands and commands[0][0]["a"] == "d"
        assert str(view.image_id) in {k["i"] for k, _ in commands if k.get("a") == "d"}
        assert view.mode == "sixel" and "sixel" in app.message
        line = "".join(seg.text for seg in view.render_line(3))
        assert "\U0010EEEE" not in line  # no kitty placeholders left in the cells
        await pilot.press("G", "G")  # half-blocks, none
        await wait_until(pilot, lambda: app.graphics == "none")
        written.clear()
        await pilot.press("G")  # back to kitty: placeholders and a frame again
        await wait_until(pilot, lambda: view.mode == "kitty" and _screen_width_of(view) > 0)
        frames = view.frames
        app._request_frame()
        await wait_until(pilot, lambda: view.frames > frames)
        line = "".join(seg.text for seg in view.render_line(3))
        assert line.startswith("\U0010EEEE")
