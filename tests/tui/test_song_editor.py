"""The song editor through keys: notes, refusals, undo/redo, blocks, saving, sticking."""
from __future__ import annotations

from drumtutor.core.song.files import load_song
from tests.tui.conftest import SIZE, make_app, wait_until


def _row(app, hid: str) -> int:
    return app.doc.kit.hitpoint_ids().index(hid)


async def _go(pilot, app, hid: str, step: int) -> None:
    """Move the cursor with the arrow keys (as a user would) to ``hid`` at ``step``."""
    grid = app.grid
    for _ in range(abs(_row(app, hid) - grid.row)):
        await pilot.press("down" if _row(app, hid) > grid.row else "up")
    for _ in range(abs(step - grid.step)):
        await pilot.press("right" if step > grid.step else "left")
    assert (grid.cursor_hid(), grid.step) == (hid, step)


async def test_space_writes_notes_at_the_cursor(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await _go(pilot, app, "tom1/head", 3)
        await pilot.press("space")
        assert app.doc.song.blocks[0].note("tom1/head", 3).velocity == 100
        await pilot.press("minus", "minus", "l", "space")  # softer, one step right (vi key)
        assert app.doc.song.blocks[0].note("tom1/head", 4).velocity == 84
        await pilot.press("comma", "right", "space")  # a third of a step early
        note = app.doc.song.blocks[0].note("tom1/head", 5)
        assert (note.velocity, note.offset) == (84, -1)
        # Striking again softens by 20, and x deletes.
        await pilot.press("space")
        assert app.doc.song.blocks[0].note("tom1/head", 5).velocity == 64
        await pilot.press("x")
        assert app.doc.song.blocks[0].note("tom1/head", 5) is None
        # The grid draws what is in the document: velocity char and offset mark.
        text = app.grid.render().plain
        tom_line = next(line for line in text.splitlines() if line.startswith("tom1/head"))
        assert "-··OO··" in tom_line.replace("│", "")  # 100 and 84 are both "O"


async def test_refused_note_leaves_song_unchanged_and_says_why(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        before = app.doc.snapshot()[1]
        rev = app.doc.revision
        # Beat 2 already has the snare and the hi-hat: a tom would be a third stick.
        await _go(pilot, app, "tom1/head", 8)
        await pilot.press("space")
        assert app.doc.revision == rev
        assert app.doc.song.blocks == before.blocks
        assert "more than two stick strokes" in app.message
        assert app.query_one("#status").has_class("error")


async def test_undo_redo_keys(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await _go(pilot, app, "tom2/head", 2)
        await pilot.press("space")
        assert app.doc.song.blocks[0].note("tom2/head", 2) is not None
        await pilot.press("u")
        assert app.doc.song.blocks[0].note("tom2/head", 2) is None
        await pilot.press("ctrl+r")
        assert app.doc.song.blocks[0].note("tom2/head", 2) is not None
        await pilot.press("ctrl+z")
        assert app.doc.song.blocks[0].note("tom2/head", 2) is None
        await pilot.press("ctrl+y")
        assert app.doc.song.blocks[0].note("tom2/head", 2) is not None
        await pilot.press("ctrl+y")
        assert app.message == "nothing to redo"


async def test_block_add_copy_delete_and_paging(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        song = app.doc.song
        n = len(song.blocks)
        first = dict(song.blocks[0].notes)
        await pilot.press("a")  # an empty block after the current one
        assert len(app.doc.song.blocks) == n + 1 and app.grid.block == 1
        assert app.doc.song.blocks[1].notes == {}
        await pilot.press("p", "c")  # back to block 1, copy it
        assert len(app.doc.song.blocks) == n + 2 and app.grid.block == 1
        assert app.doc.song.blocks[1].notes == first
        await pilot.press("d")
        assert len(app.doc.song.blocks) == n + 1
        assert app.doc.song.blocks[1].notes == {}
        await pilot.press("pagedown", "pagedown")
        assert app.grid.block == 3
        assert app.grid.render().plain.startswith(f"block 4/{n + 1}")


async def test_tempo_mute_solo_keys(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        t0 = app.doc.song.tempo
        await pilot.press("right_curly_bracket", "right_curly_bracket", "left_curly_bracket")
        assert app.doc.song.tempo == t0 + 1
        # Typed exactly: t, then the number (a wrong one is said in the prompt, kept).
        await pilot.press("t")
        await pilot.pause()
        await pilot.press(*"7x", "enter")
        assert "not a number" in app.screen.problem and app.screen.input.value == "7x"
        await pilot.press("backspace", "2", "enter")
        await pilot.pause()
        assert app.doc.song.tempo == 72
        await pilot.press("u")
        assert app.doc.song.tempo == t0 + 1
        await pilot.press("m")
        assert app.doc.song.row("kick/pedal").mute
        await pilot.press("down", "s")
        assert app.doc.song.row("tom1/head").solo
        header = str(app.query_one("#header").render())
        assert f"{t0 + 1:g} BPM" in header


async def test_offsets_refused_in_three_four(tmp_path):
    from drumtutor.core.edit.loading import open_song_or_kit
    from tests.tui.conftest import ROOT

    kit, song, _ = open_song_or_kit(ROOT / "songs" / "waltz.toml")
    app = make_app(kit, song)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("full_stop")
        assert app.grid.note_offset == 0
        assert "no triplet offsets" in app.message


async def test_ctrl_s_saves_a_song_that_loads_back_equal(rock, song_file):
    from drumtutor.core.edit.loading import open_song_or_kit

    kit, song, _ = open_song_or_kit(song_file)
    app = make_app(kit, song, song_path=song_file)
    async with app.run_test(size=SIZE) as pilot:
        await _go(pilot, app, "floortom1/head", 30)
        await pilot.press("space", "a", "right_curly_bracket")
        await pilot.press("ctrl+s")
        assert "saved" in app.message and not app.doc.dirty
        loaded, _ = load_song(song_file)
        assert loaded.blocks == app.doc.song.blocks
        assert loaded.tempo == app.doc.song.tempo
        assert loaded.blocks[0].note("floortom1/head", 30).velocity == 100


async def test_a_song_opened_from_a_kit_asks_for_its_name(tmp_path, song_file, monkeypatch):
    from drumtutor.core.edit.loading import open_song_or_kit
    from tests.tui.conftest import answer

    monkeypatch.chdir(tmp_path)
    kit, song, _ = open_song_or_kit(song_file.parent.parent / "kits" / "default.toml")
    app = make_app(kit, song)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space", "ctrl+s")
        await answer(pilot, "mine")  # .toml is added
        out = tmp_path / "mine.toml"
        assert out.exists(), app.message
        assert app.message == "saved mine.toml"
        loaded, loaded_kit = load_song(out)
        assert loaded.blocks[0].note("kick/pedal", 0).velocity == 100
        assert loaded_kit.hitpoint_ids() == kit.hitpoint_ids()
        assert not app.doc.dirty and app.doc.song_path == out.resolve()


async def test_sticking_row_appears_and_follows_edits(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)

        def line(name):
            return next(x for x in app.grid.render().plain.splitlines() if x.startswith(name))

        right = line("right hand").replace("│", "")
        assert right[len("right hand"):].strip().startswith("R")  # the crash on 1
        assert "L" in line("left hand")  # the backbeat
        assert "R" in line("feet")  # the kick
        # An edit marks the rows stale until the worker has re-planned.
        await _go(pilot, app, "floortom1/head", 31)
        await pilot.press("space")
        assert "right hand…" in app.grid.render().plain or app.sticking_revision == app.doc.revision
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        assert "…" not in line("right hand")
        plan = {(s.block, s.step, s.hitpoint): s.limb for s in app.strokes}
        assert plan[(0, 31, "floortom1/head")] in ("RH", "LH")


async def test_mouse_click_strikes_and_right_click_deletes(rock):
    from drumtutor.tui.song_grid import SongGrid

    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        grid = app.grid
        width = max(len(h) for h in app.doc.kit.hitpoint_ids())
        row = _row(app, "tom2/head")
        # Step 10 sits after the first beat separator: label, space, flag, space, 8
        # cells, the separator, then steps 8 and 9.
        x = 1 + width + 3 + 8 + 1 + 2  # the widget's left padding is one cell
        await pilot.click(SongGrid, offset=(x, row + 2))
        assert (grid.cursor_hid(), grid.step) == ("tom2/head", 10)
        assert app.doc.song.blocks[0].note("tom2/head", 10).velocity == 100
        await pilot.click(SongGrid, offset=(x, row + 2))
        assert app.doc.song.blocks[0].note("tom2/head", 10).velocity == 80
        await pilot.click(SongGrid, offset=(x, row + 2), button=3)
        assert app.doc.song.blocks[0].note("tom2/head", 10) is None
        # A click on the separator or the labels does nothing.
        rev = app.doc.revision
        await pilot.click(SongGrid, offset=(1 + width + 3 + 8, row + 2))
        await pilot.click(SongGrid, offset=(2, row + 2))
        assert app.doc.revision == rev


async def test_cursor_stays_on_its_row_when_rows_change(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await _go(pilot, app, "ride/bow", 0)
        await pilot.press("f2")
        from tests.tui.test_kit_editor import _select

        await _select(pilot, app, "tom1")
        await pilot.press("delete", "f1")
        assert app.grid.cursor_hid() == "ride/bow"


async def test_quit_asks_again_with_unsaved_changes(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("down", "space", "ctrl+q")
        assert app.is_running and "unsaved changes" in app.message
        await pilot.press("ctrl+q")
        await wait_until(pilot, lambda: not app.is_running, timeout=5)


async def test_saving_an_edited_kit_writes_it_beside_the_song(rock, song_file):
    from drumtutor.core.edit.loading import open_song_or_kit
    from tests.tui.test_kit_editor import _add_child

    kit, song, _ = open_song_or_kit(song_file)
    app = make_app(kit, song, song_path=song_file)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        await _add_child(pilot, app, "kick", "cymbal-arm")
        arm = next(c.id for c in app.doc.kit.part("kick").children if c.type == "cymbal-arm")
        from drumtutor.core.kit import ops

        await _add_child(pilot, app, arm, ops.allowed_children(app.doc.kit, arm)[0])
        new = sorted(set(app.doc.kit.hitpoint_ids()) - set(kit.hitpoint_ids()))
        assert new
        await pilot.press("ctrl+s")
        kit_copy = song_file.with_name(song_file.stem + "-kit.toml")
        assert kit_copy.exists(), app.message
        loaded, loaded_kit = load_song(song_file)
        assert sorted(set(loaded_kit.hitpoint_ids()) - set(kit.hitpoint_ids())) == new
        assert loaded.blocks == app.doc.song.blocks
        # The original kit file is untouched.
        assert not set(new) & set(open_song_or_kit(song_file.parent.parent / "kits"
                                                   / "default.toml")[0].hitpoint_ids())
