"""The grid's drawing is link-friendly: the playhead is laid over one column of cached
lines, so moving it repaints that column, never the whole grid."""
from __future__ import annotations

from rich.color import Color

from core.textview import velocity_char
from tests.tui.conftest import SIZE, make_app, wait_until


def _bg(strip, x: int):
    """The background colour of cell ``x`` of a strip."""
    pos = 0
    for seg in strip:
        n = seg.cell_length
        if pos <= x < pos + n:
            return seg.style.bgcolor if seg.style else None
        pos += n
    return None


GREEN = Color.parse("#005f00")


async def test_playhead_repaints_its_column_only(rock):
    kit, song = rock
    app = make_app(kit, song)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.pause()
        grid = app.grid
        renders = []
        real = grid.render
        grid.render = lambda: (renders.append(1), real())[1]
        grid.refresh()
        await pilot.pause()
        assert renders, "a full refresh draws the grid"
        line, x0 = grid._cell_lines[1]  # the first hitpoint's row
        # Step 5 sits after one beat separator (8 steps a beat in 4/4).
        grid.set_play_at((0, 9))
        await pilot.pause()
        count = len(renders)
        strip = grid.render_line(line)
        assert _bg(strip, x0 + 9 + 1) == GREEN
        assert _bg(strip, x0 + 8 + 1) != GREEN
        for step in range(10, 20):
            grid.set_play_at((0, step))
            await pilot.pause()
        assert len(renders) == count, "moving the playhead must not rebuild the grid"
        strip = grid.render_line(line)
        assert _bg(strip, x0 + 19 + 2) == GREEN
        assert _bg(strip, x0 + 9 + 1) != GREEN
        # The beat numbers and the sticking rows carry the playhead too.
        for row, x in grid._cell_lines:
            assert _bg(grid.render_line(row), x + 19 + 2) == GREEN
        # Stopping removes it; an edit still redraws the grid as before.
        grid.set_play_at(None)
        await pilot.pause()
        assert _bg(grid.render_line(line), x0 + 19 + 2) != GREEN
        await pilot.press("space")
        await wait_until(pilot, lambda: len(renders) > count)
        note = app.doc.song.blocks[0].note(grid.cursor_hid(), 0)
        row, x = grid._cell_lines[1 + grid.row]
        text = "".join(seg.text for seg in grid.render_line(row))
        assert text[x] == velocity_char(note.velocity)

