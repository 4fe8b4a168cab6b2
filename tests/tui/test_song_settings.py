"""The song's own settings through keys: meter, title and each row's volume."""
from __future__ import annotations

import pytest

from tests.tui.conftest import ROOT, SIZE, choose, make_app


async def test_meter_toggles_and_a_refusal_says_why():
    from drumtutor.core.edit.loading import open_song_or_kit

    kit, song, _ = open_song_or_kit(ROOT / "songs" / "waltz.toml")
    app = make_app(kit, song)
    async with app.run_test(size=SIZE) as pilot:
        assert str(app.doc.song.meter) == "3/4"
        await pilot.press("M")
        await choose(pilot, "4/4")
        assert str(app.doc.song.meter) == "4/4", app.message
        assert all(b.length == 32 for b in app.doc.song.blocks)
        assert "4/4" in str(app.query_one("#header").render())
        await pilot.press("M")
        await choose(pilot, "3/4")
        assert str(app.doc.song.meter) == "3/4"
        assert all(b.length == 24 for b in app.doc.song.blocks)
        await pilot.press("u")
        assert str(app.doc.song.meter) == "4/4"
        # A note a third of a step late: 3/4 cannot hold it, and the status says so.
        grid = app.grid
        await pilot.press("end", "left")  # step 31 of the bar's 32
        await pilot.press("full_stop", "space")
        assert app.doc.song.blocks[0].note(grid.cursor_hid(), 30).offset == 1, app.message
        before = app.doc.snapshot()[1]
        rev = app.doc.revision
        await pilot.press("M")
        await choose(pilot, "3/4")
        assert app.doc.revision == rev and app.doc.song == before
        assert "no triplet offsets" in app.message
        assert app.query_one("#status").has_class("error")


async def test_title_prompt(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        old = app.doc.song.title
        await pilot.press("N")
        await pilot.pause()
        assert len(app.screen_stack) == 2
        await pilot.press(*"My beat", "enter")  # the old title is selected: typing replaces it
        assert app.doc.song.title == "My beat", app.message
        assert "My beat" in str(app.query_one("#header").render())
        rev = app.doc.revision
        await pilot.press("N")
        await pilot.pause()
        await pilot.press("escape")
        assert app.doc.revision == rev and len(app.screen_stack) == 1
        await pilot.press("N")
        await pilot.pause()
        await pilot.press("space", "enter")  # blank: refused
        assert app.doc.revision == rev and app.doc.song.title == "My beat"
        assert "needs a title" in app.screen.problem
        await pilot.press("escape")
        await pilot.press("u")
        assert app.doc.song.title == old


async def test_row_volume_steps_and_clamps(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        hid = app.grid.cursor_hid()
        assert app.doc.song.row(hid).volume == 1.0
        rev = app.doc.revision
        await pilot.press("greater_than_sign")  # already 100 %: nothing changes
        assert app.doc.revision == rev and "already 100 %" in app.message
        await pilot.press("less_than_sign", "less_than_sign", "less_than_sign")
        assert app.doc.song.row(hid).volume == pytest.approx(0.7)
        assert "row volume 70 %" in app.grid.render().plain.splitlines()[-1]
        for _ in range(8):
            await pilot.press("less_than_sign")
        assert app.doc.song.row(hid).volume == 0.0
        await pilot.press("greater_than_sign")
        assert app.doc.song.row(hid).volume == pytest.approx(0.1)
        other = app.doc.kit.hitpoint_ids()[1]
        assert app.doc.song.row(other).volume == 1.0
        await pilot.press("u")
        assert app.doc.song.row(hid).volume == 0.0


async def test_a_block_moves_earlier_and_later_with_the_cursor(rock):
    """K / J put sections in order after they are written (one undo step each)."""
    app = make_app(*rock)
    async with app.run_test() as pilot:
        await pilot.pause()
        b = [blk.notes for blk in app.doc.song.blocks]
        assert len(b) == 4 and b[0] != b[1]  # the first block has the crash

        await pilot.press("J", "J")
        assert app.grid.block == 2 and app.doc.song.blocks[2].notes == b[0]
        await pilot.press("K", "K")
        assert app.grid.block == 0 and [x.notes for x in app.doc.song.blocks] == b
        await pilot.press("K")  # already the first: said, nothing moves
        assert app.grid.block == 0 and "first block" in app.message
        await pilot.press("u", "u")  # the two K undone: back where J J put it
        assert app.doc.song.blocks[2].notes == b[0]
        assert app.doc.song.blocks[0].notes == b[1]
