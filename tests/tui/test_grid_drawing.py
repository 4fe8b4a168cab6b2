"""The grid's drawing is link-friendly and cheap on the UI thread: its lines are converted
to strips once and cached, a repaint sends only the cells that changed, and the playhead
is laid over one column of the cached lines, so moving it repaints that column only.
What is on screen stays exactly what Textual's own conversion of the whole text gives."""
from __future__ import annotations

import asyncio
import io
import re

from rich.color import Color
from rich.console import Console

from drumtutor.core.song.textview import velocity_char
from drumtutor.tui import grid_render
from tests.tui.conftest import ROOT, SIZE, make_app, wait_until

GREEN = Color.parse("#005f00")
SGR_OR_MOVE = re.compile(r"\x1b\[[0-9;]*[mH]")
MOVE = re.compile(r"\x1b\[(\d+);(\d+)H")


def _bg(strip, x: int):
    """The background colour of cell ``x`` of a strip."""
    pos = 0
    for seg in strip:
        n = seg.cell_length
        if pos <= x < pos + n:
            return seg.style.bgcolor if seg.style else None
        pos += n
    return None


def _segments(strips):
    return [[(seg.text, seg.style, seg.control) for seg in strip] for strip in strips]


class Written:
    """What the app would write to the terminal: each screen update rendered as a real
    terminal gets it (truecolor), with the cells each piece covers."""

    def __init__(self, app) -> None:
        self.console = Console(color_system="truecolor", force_terminal=True,
                               width=SIZE[0], file=io.StringIO())
        self.updates: list[str] = []
        self.paused = False
        real = app._display

        def display(screen, renderable):
            if (not self.paused and renderable is not None
                    and hasattr(renderable, "render_segments")):
                self.updates.append(renderable.render_segments(self.console))
            return real(screen, renderable)

        app._display = display

    def clear(self) -> None:
        self.updates.clear()

    async def quiet(self, pilot) -> None:
        """Until nothing is written for a while (the start's late paints, under load)."""
        for _ in range(50):
            self.clear()
            for _ in range(5):
                await pilot.pause()
                await asyncio.sleep(0.03)
            if not self.updates:
                return
        raise AssertionError("the app never stops writing")

    @property
    def bytes(self) -> int:
        return sum(len(u.encode()) for u in self.updates)

    def cells(self) -> set[tuple[int, int]]:
        """(x, y) of every cell written (0-based screen cells)."""
        out = set()
        for update in self.updates:
            pieces = MOVE.split(update)
            # [before, row, col, text, row, col, text, ...]
            for i in range(1, len(pieces) - 2, 3):
                y, x = int(pieces[i]) - 1, int(pieces[i + 1]) - 1
                text = SGR_OR_MOVE.sub("", pieces[i + 2]).replace("\r", "").replace("\n", "")
                out.update((x + k, y) for k in range(len(text)))
        return out

    def text(self) -> str:
        return "".join(SGR_OR_MOVE.sub("", u) for u in self.updates)


def _line(app, y: int) -> str:
    return "".join(seg.text for seg in app.grid.render_line(y))


def _grid_origin(app):
    """The screen offset of the grid's content (its padding and the editor's scroll)."""
    grid = app.grid
    region = grid.content_region
    return region.x, region.y


async def test_playhead_repaints_its_column_only(rock, monkeypatch):
    kit, song = rock
    app = make_app(kit, song)
    async with app.run_test(size=SIZE) as pilot:
        # The sticking derived: nothing but the playhead changes the grid below.
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        grid = app.grid
        draws = []
        real = grid_render.draw
        monkeypatch.setattr(grid_render, "draw", lambda st: (draws.append(1), real(st))[1])
        grid.refresh()
        await pilot.pause()
        assert draws, "a full refresh draws the grid"
        line, x0 = grid._cell_lines[1]  # the first hitpoint's row
        # Step 9 sits after one beat separator (8 steps a beat in 4/4).
        grid.set_play_at((0, 9))
        await pilot.pause()
        count = len(draws)
        strip = grid.render_line(line)
        assert _bg(strip, x0 + 9 + 1) == GREEN
        assert _bg(strip, x0 + 8 + 1) != GREEN
        for step in range(10, 20):
            grid.set_play_at((0, step))
            await pilot.pause()
        assert len(draws) == count, "moving the playhead must not draw the grid again"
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
        await wait_until(pilot, lambda: len(draws) > count)
        note = app.doc.song.blocks[0].note(grid.cursor_hid(), 0)
        row, x = grid._cell_lines[1 + grid.row]
        text = "".join(seg.text for seg in grid.render_line(row))
        assert text[x] == velocity_char(note.velocity)


async def _same_as_textuals_conversion(app) -> None:
    grid = app.grid
    ours = _segments(grid._strips_now())
    grid._render_content()  # Textual's own conversion of the whole text
    theirs = _segments(grid._render_cache.lines)
    assert ours == theirs


async def test_lines_convert_exactly_as_the_whole_text_would(rock):
    """Line by line, cached, the strips are Textual's own: the same cells, styles and
    segments (an earlier conversion of our own changed the snapshots)."""
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        await _same_as_textuals_conversion(app)  # focused, the sticking derived
        await pilot.press("down", "down", "right", "shift+right", "shift+down", "plus", "e")
        await _same_as_textuals_conversion(app)  # a selection, another velocity, edit step
        await pilot.press("escape", "space", "R", "g")  # a note set to the right hand, a flam
        await _same_as_textuals_conversion(app)  # the sticking stale until derived again
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        await _same_as_textuals_conversion(app)  # the hand the user set, drawn as such
        app.grid.blur()
        await pilot.pause()
        await _same_as_textuals_conversion(app)  # unfocused: another background


async def test_six_eight_at_80x24_converts_the_same(rock):
    from drumtutor.core.edit.loading import open_song_or_kit

    kit, song, _ = open_song_or_kit(ROOT / "songs" / "waltz.toml")
    app = make_app(kit, song)
    async with app.run_test(size=(80, 24)) as pilot:
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        await pilot.press("n", "comma")  # the next block; no offsets in 6/8: refused
        await _same_as_textuals_conversion(app)


async def test_a_key_repaints_only_the_cells_it_changes(rock):
    app = make_app(*rock)
    written = Written(app)
    async with app.run_test(size=SIZE) as pilot:
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        await written.quiet(pilot)
        _, gy = _grid_origin(app)
        status_y = app.query_one("#status").region.y
        await pilot.press("plus")  # the velocity for new notes: the header says it
        await wait_until(pilot, lambda: "vel 108" in _line(app, 0) and written.updates)
        grid_cells = {(x, y) for x, y in written.cells() if y != status_y}
        # "vel 100 O" became "vel 108 O": the changed characters, on the header line only.
        assert grid_cells and all(y == gy for _, y in grid_cells), sorted(grid_cells)
        assert len(grid_cells) <= 3, sorted(grid_cells)
        # A cursor move: the old and the new cell, the two labels and the cursor's line.
        await written.quiet(pilot)
        await pilot.press("right")
        cursor_line = 2 + len(app.grid.hids()) + 3
        await wait_until(pilot, lambda: "step 2 (beat 1" in _line(app, cursor_line)
                         and written.updates)
        rows = {y - gy for _, y in written.cells() if y != status_y}
        first_hitpoint = 2
        assert rows == {first_hitpoint, cursor_line}, rows
        # The playhead into the next block: only the cells in which the blocks differ
        # (the rock demo's blocks differ in a few notes), never the whole grid again.
        grid = app.grid
        grid.set_play_at((0, 31))
        await pilot.pause()
        old = grid._lines()
        await written.quiet(pilot)
        grid.set_play_at((1, 0))
        await wait_until(pilot, lambda: grid.block == 1 and written.updates)
        await pilot.pause()
        new = grid._lines()
        differ = sum(a != b for old_line, new_line in zip(old.lines, new.lines)
                     for a, b in zip(grid_render.line_cells(old_line),
                                     grid_render.line_cells(new_line)))
        cells = {(x, y) for x, y in written.cells() if y != status_y}
        playhead = 2 * len(grid._cell_lines)  # the cells it left and those it is on
        assert 0 < len(cells) <= differ + playhead < 200, (len(cells), differ)
        # The column it left (the last step) is repainted even where the blocks agree:
        # it stayed lit (seen in tmux: a green last column after the song had stopped).
        gx, _ = _grid_origin(app)
        left_x = gx + old.x0 + old.step_columns[31]
        rows_lit = {y for x, y in cells if x == left_x}
        assert len(rows_lit) >= len(grid._cell_lines), (left_x, sorted(cells))


async def test_playing_with_graphics_none_repaints_only_the_playhead(rock):
    """While playing, each frame writes the playhead's old and new cells of the lines of
    cells (a new block: the cells that differ from the last), nothing else: no clock, no
    header, no footer."""
    from drumtutor.core.audio.transport import Transport

    tr = Transport.for_song(*rock)
    tr.prepare()
    app = make_app(*rock, graphics="none", transport=tr)
    written = Written(app)
    try:
        async with app.run_test(size=SIZE) as pilot:
            await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
            grid = app.grid
            await written.quiet(pilot)
            await pilot.press("f5")
            await wait_until(pilot, lambda: grid.play_at is not None and grid.play_at[1] >= 2)
            await pilot.pause()  # what the start of playing repaints is sent
            block = grid.play_at[0]
            steps = {grid.play_at[1]}  # where the playhead is drawn, and where it goes
            real = grid.set_play_at

            def set_play_at(at):
                if at is not None and at[0] == block:
                    steps.add(at[1])
                else:
                    written.paused = True  # a new block (or the end): not this test's
                real(at)

            grid.set_play_at = set_play_at
            gx, gy = _grid_origin(app)
            x0 = grid._cell_lines[0][1]
            cell_rows = {gy + row for row, _ in grid._cell_lines}
            written.clear()
            await wait_until(pilot, lambda: len(steps) >= 7 or grid.play_at is None
                             or grid.play_at[0] != block)
            await pilot.pause()
            cells = written.cells()
            assert len(steps) >= 2, "the playhead moved on"
            playhead_x = {gx + x0 + grid._grid.step_columns[s] for s in steps}
            assert cells, "the playhead was repainted"
            assert {y for _, y in cells} <= cell_rows, sorted(cells)
            assert {x for x, _ in cells} <= playhead_x, (sorted(cells), written.updates[:3])
            # Two cells a line of cells a step, a few escape codes each: well under a line.
            per_step = written.bytes / (len(steps) - 1)
            assert per_step < len(cell_rows) * 2 * 60, per_step
            await pilot.press("f5")
    finally:
        tr.close()


def test_a_line_that_grows_or_shrinks_is_repainted_to_its_longer_end():
    # The cursor line from "kick/pedal  step 32 ..." to "tom1/head  step 1 ...": the
    # same words at the end stand one cell further left, so they are repainted too (a
    # shared tail once left "row   row volume" on screen, seen in tmux).
    from rich.style import Style

    plain = Style()
    old = (("kick/pedal  step 32 (beat 4 + 7/32): empty   row volume 100 %", plain),)
    new = (("tom1/head  step 1 (beat 1 + 0/32): empty   row volume 100 %", plain),)
    first, end = grid_render.changed_span(old, new)
    assert first == 0 and end == len(old[0][0])
    first, end = grid_render.changed_span(new, old)
    assert first == 0 and end == len(old[0][0])
    # Lines of one length: only the cells between the first and the last difference.
    a = (("-···O···│-···", plain),)
    b = (("-···-···│-···", plain),)
    assert grid_render.changed_span(a, b) == (4, 5)
    assert grid_render.changed_span(a, a) is None


def test_the_playhead_overlay_is_the_cell_restyled_and_nothing_else():
    """One strip made a line a step: the cell under the playhead gets its field, the
    segments around it stay as they were (split where the cell cuts them)."""
    from rich.segment import Segment
    from rich.style import Style
    from textual.strip import Strip

    red, bold = Style(color="#ff0000"), Style(color="#00ff00", bold=True)
    strip = Strip([Segment("abc", red), Segment("d", bold), Segment("efgh"), Segment("i", red)])
    for x in range(strip.cell_length):
        laid = grid_render.with_playhead(strip, x)
        cells = [(ch, seg.style) for seg in laid for ch in seg.text]
        want = [(ch, seg.style) for seg in strip for ch in seg.text]
        assert [c for c, _ in cells] == [c for c, _ in want]
        for i, ((_, got), (_, was)) in enumerate(zip(cells, want)):
            if i == x:
                assert got.bgcolor == GREEN and got.color == (was.color if was else None)
            else:
                assert got == was
    assert grid_render.with_playhead(strip, 99) is strip  # past the end: as it was


class _VirtualScreen:
    """The cells a terminal holds after the app's screen updates: each update applied
    as it is written (the full paint, then the partial updates' spans)."""

    def __init__(self, app) -> None:
        from textual._compositor import ChopsUpdate, LayoutUpdate

        self.cells: dict[tuple[int, int], tuple[str, object]] = {}
        real = app._display

        def display(screen, update):
            if isinstance(update, LayoutUpdate):
                for y, strips in enumerate(update.strips):
                    self._put(0, y, [seg for strip in strips for seg in strip], 0, 10**6)
            elif isinstance(update, ChopsUpdate):
                for y, x1, x2 in update.spans:
                    for end, (x, strip) in zip(update.chop_ends[y], update.chops[y].items()):
                        if strip is not None and x <= x2 and end > x1:
                            self._put(x, y, list(strip), x1, x2)
            return real(screen, update)

        app._display = display

    def _put(self, x: int, y: int, segments, x1: int, x2: int) -> None:
        for seg in segments:
            for ch in seg.text:
                if x1 <= x < x2:
                    self.cells[(x, y)] = (ch, seg.style)
                x += 1


def _fresh_cells(app, region) -> dict[tuple[int, int], tuple[str, object]]:
    """What a paint of the whole screen from nothing shows in ``region``: every widget's
    rendered lines thrown away first."""
    screen = app.screen
    for widget in screen.walk_children(with_self=True):
        widget._styles_cache.clear()
    out = {}
    for y, strip in enumerate(screen._compositor.render_strips()):
        if region.y <= y < region.bottom:
            x = 0
            for seg in strip:
                for ch in seg.text:
                    if region.x <= x < region.right:
                        out[(x, y)] = (ch, seg.style)
                    x += 1
    return out


async def test_what_reaches_the_screen_is_a_fresh_paint_after_every_key(rock):
    """The grid repaints only the lines a key changed and keeps Textual's rendered copy of
    the others (SongGrid.repaint): after each of many kinds of keys, playing and not, the
    grid's cells on the terminal are exactly those of a paint from nothing."""
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        seen = _VirtualScreen(app)
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        app.refresh(repaint=True)  # one full paint, so every cell is known
        for _ in range(5):
            await pilot.pause()
        keys = ["plus", "right", "right", "space", "down", "minus", "shift+right",
                "shift+down", "escape", "3", "e", "left", "x", "end", "n", "p", "home",
                "comma", "period", "5", "up", "space", "u", "ctrl+r", "f5", "plus",
                "right", "minus", "down", "f5"]
        for key in keys:
            await pilot.press(key)
            for _ in range(3):
                await pilot.pause()
            await asyncio.sleep(0.02)
            await pilot.pause()
            region = app.grid.region
            fresh = _fresh_cells(app, region)
            shown = {xy: seen.cells.get(xy) for xy in fresh}
            wrong = sorted(xy for xy in fresh if shown[xy] != fresh[xy])
            assert not wrong, (key, wrong[:8], [(shown[xy], fresh[xy]) for xy in wrong[:3]])
