"""Grid editing after tracker habits: a range selected across rows and steps, copied,
cut, pasted, cleared and duplicated; fill; velocity presets; the edit step; jumps by beat;
the block's length; a note's hand, grace note and hi-hat state."""
from __future__ import annotations

from drumtutor.core.song.model import Block, Note, Song
from tests.tui.conftest import SIZE, answer, make_app


def _blank(kit, length=32, meter=None):
    from drumtutor.core.song.model import Meter

    return Song(title="blank", meter=meter or Meter(), blocks=[Block(length=length)])


def _row(app, hid):
    return app.doc.kit.hitpoint_ids().index(hid)


async def _go(pilot, app, hid, step):
    grid = app.grid
    for _ in range(abs(_row(app, hid) - grid.row)):
        await pilot.press("down" if _row(app, hid) > grid.row else "up")
    for _ in range(abs(step - grid.step)):
        await pilot.press("right" if step > grid.step else "left")


async def test_range_copy_paste_across_rows_and_blocks(rock):
    kit, _ = rock
    song = _blank(kit)
    b = song.blocks[0]
    b.notes[("snare/head", 0)] = Note(100)
    b.notes[("snare/head", 2)] = Note(60)
    b.notes[("hihat/bow", 0)] = Note(80)
    b.notes[("hihat/bow", 3)] = Note(70)
    song.blocks.append(Block())
    app = make_app(kit, song)
    async with app.run_test(size=SIZE) as pilot:
        hids = kit.hitpoint_ids()
        top, bottom = sorted([_row(app, "snare/head"), _row(app, "hihat/bow")])
        await _go(pilot, app, hids[top], 0)
        for _ in range(bottom - top):
            await pilot.press("shift+down")
        await pilot.press("shift+right", "shift+right", "shift+right")
        assert app.grid.selection() == (top, bottom, 0, 3)
        await pilot.press("y")
        assert "copied 4 note(s)" in app.message
        # Paste into block 2 at step 8: every row keeps its place relative to the cursor.
        await pilot.press("n")
        await _go(pilot, app, hids[top], 8)
        await pilot.press("ctrl+v")
        b2 = app.doc.song.blocks[1]
        assert {(h, s): n.velocity for (h, s), n in b2.notes.items()} == {
            (h, s + 8): n.velocity for (h, s), n in b.notes.items()}
        assert app.doc.song.blocks[0].notes == b.notes  # the source is untouched
        # One undo takes the whole paste back.
        await pilot.press("u")
        assert app.doc.song.blocks[1].notes == {}
        # Cut empties the source, paste puts it back somewhere else; x clears a range.
        await pilot.press("p")
        await _go(pilot, app, hids[top], 0)
        for _ in range(bottom - top):
            await pilot.press("shift+down")
        await pilot.press("shift+right", "shift+right", "shift+right", "ctrl+x")
        assert app.doc.song.blocks[0].notes == {}
        await pilot.press("escape")
        await _go(pilot, app, hids[top], 16)
        await pilot.press("ctrl+v")
        assert sorted(s for (_, s) in app.doc.song.blocks[0].notes) == [16, 16, 18, 19]
        await pilot.press("shift+right", "shift+right", "shift+right", "x")
        assert all(h != hids[top] for (h, _) in app.doc.song.blocks[0].notes)


async def test_duplicate_fill_presets_and_edit_step(rock):
    kit, _ = rock
    app = make_app(kit, _blank(kit))
    async with app.run_test(size=SIZE) as pilot:
        await _go(pilot, app, "hihat/bow", 0)
        # Fill the hi-hat row with eighths (every 4 steps) from the cursor.
        await pilot.press("4", "f")  # loud first
        await answer(pilot, "4")
        notes = app.doc.song.blocks[0].notes
        assert sorted(s for (h, s) in notes if h == "hihat/bow") == list(range(0, 32, 4))
        assert {n.velocity for n in notes.values()} == {100}
        # A fill of "0" is refused in the prompt, the text kept.
        await pilot.press("f")
        await answer(pilot, "0")
        assert "every 1..32" in app.screen.problem and app.screen.input.value == "0"
        await pilot.press("escape")
        # Presets on a selection: ghost notes on the off-beats of beat 1.
        await pilot.press("right", "right", "right", "right", "shift+right", "shift+right",
                          "shift+right", "shift+right", "1")
        assert app.doc.song.blocks[0].note("hihat/bow", 4).velocity == 25
        assert app.doc.song.blocks[0].note("hihat/bow", 8).velocity == 25
        assert app.doc.song.blocks[0].note("hihat/bow", 0).velocity == 100
        # Duplicate the selection right after itself.
        await pilot.press("escape", "home", "shift+right", "shift+right", "shift+right", "D")
        assert app.grid.selection() == (app.grid.row, app.grid.row, 4, 7)
        # The edit step moves the cursor on after each Space.
        await pilot.press("escape")
        await _go(pilot, app, "tom1/head", 0)
        await pilot.press("e", "e", "e")  # 0 -> 1 -> 2 -> 4
        assert app.grid.edit_step == 4
        await pilot.press("space", "space", "space")
        hid = app.grid.cursor_hid()
        assert sorted(s for (h, s) in app.doc.song.blocks[0].notes if h == hid) == [0, 4, 8]
        assert app.grid.step == 12


async def test_beat_jumps_follow_the_meter(rock):
    from drumtutor.core.song.model import Meter

    kit, _ = rock
    app = make_app(kit, _blank(kit, 28, Meter(7, 8)))
    async with app.run_test(size=SIZE) as pilot:
        seen = [app.grid.step]
        for _ in range(2):
            await pilot.press("w")
            seen.append(app.grid.step)
        assert seen == [0, 8, 16]  # 2+2+3 eighths
        await pilot.press("b", "b")
        assert app.grid.step == 0
        # The beat separators sit where the meter's beats start.
        line = next(x for x in app.grid.render().plain.splitlines()
                    if x.startswith("kick/pedal"))
        cells = line[max(len(h) for h in kit.hitpoint_ids()) + 3:]
        assert [len(g) for g in cells.split("│")] == [8, 8, 12]


async def test_block_length_prompt(rock):
    kit, _ = rock
    app = make_app(kit, _blank(kit))
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("number_sign")
        await answer(pilot, "40")
        assert "1..32 steps" in app.screen.problem
        app.screen.input.value = "3b"
        await pilot.press("enter")
        await pilot.pause()
        assert app.doc.song.blocks[0].length == 24
        await pilot.press("number_sign")
        await answer(pilot, "5")
        assert app.doc.song.blocks[0].length == 5


async def test_hand_grace_and_hihat_on_a_note(rock):
    from drumtutor.core.song.files import song_to_toml

    kit, _ = rock
    app = make_app(kit, _blank(kit))
    async with app.run_test(size=SIZE) as pilot:
        await _go(pilot, app, "snare/head", 0)
        await pilot.press("space", "L")
        note = app.doc.song.blocks[0].note("snare/head", 0)
        assert note.hand == "L"
        await pilot.press("L")
        assert app.doc.song.blocks[0].note("snare/head", 0).hand is None
        await pilot.press("R", "g")
        note = app.doc.song.blocks[0].note("snare/head", 0)
        assert (note.hand, note.grace) == ("R", "flam")
        await pilot.press("g")
        assert app.doc.song.blocks[0].note("snare/head", 0).grace == "drag"
        # A hi-hat state only on a hi-hat stick row: elsewhere the reason is said.
        await pilot.press("o")
        assert "not a stick hitpoint of a hi-hat" in app.message
        await _go(pilot, app, "hihat/bow", 4)
        await pilot.press("space", "o")
        assert app.doc.song.blocks[0].note("hihat/bow", 4).hihat == "open"
        await pilot.press("o", "o")
        assert app.doc.song.blocks[0].note("hihat/bow", 4).hihat == "closed"
        text = song_to_toml(app.doc.song, app.doc.kit)
        assert '"0:100:R:drag"' in text and '"4:100:closed"' in text
        # The grid draws them: d for the drag, + for a closed hi-hat.
        grid = app.grid.render().plain.splitlines()
        assert next(x for x in grid if x.startswith("snare/head")).split()[1].startswith("d")
        assert "+" in next(x for x in grid if x.startswith("hihat/bow"))


async def test_a_paradiddle_with_set_sticking_is_played_as_written(rock, tmp_path,
                                                                    monkeypatch):
    """RLRR LRLL cannot be inferred from the notes alone: set by hand in the grid, saved,
    and the drummer's limbs (the timeline) follow it."""
    from tests.tui.conftest import wait_until

    monkeypatch.chdir(tmp_path)
    kit, _ = rock
    app = make_app(kit, _blank(kit))
    sticking = "RLRRLRLLRLRRLRLL"
    async with app.run_test(size=SIZE) as pilot:
        await _go(pilot, app, "snare/head", 0)
        await pilot.press("3", "f")  # medium sixteenths: every 2 steps
        await answer(pilot, "2")
        for i, hand in enumerate(sticking):
            await _go(pilot, app, "snare/head", 2 * i)
            await pilot.press(hand)
        notes = app.doc.song.blocks[0].notes
        assert "".join(notes[("snare/head", 2 * i)].hand for i in range(16)) == sticking
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        limbs = {s.step: s.limb for s in app.strokes if s.hitpoint == "snare/head"}
        assert "".join(limbs[2 * i][0] for i in range(16)) == sticking
        # Set hands are drawn as set (underlined, on their own field) in the hand rows.
        assert app.grid.sticking.set_steps == {(h, 2 * i) for i, h in enumerate(sticking)}
        await pilot.press("f12")
        await answer(pilot, "paradiddle")
    strokes = [s for s in _timeline(tmp_path / "paradiddle.toml")
               if s["hitpoint"] == "snare/head"]
    assert "".join(s["limb"][0] for s in strokes) == sticking
    assert all(s["set"] for s in strokes)


def _timeline(path):
    """``drumtutor timeline PATH --json``, as a user runs it."""
    import json
    import subprocess
    import sys

    from tests.tui.conftest import ROOT

    out = subprocess.run([sys.executable, "-m", "drumtutor.cli", "timeline", str(path), "--json"],
                         capture_output=True, text=True, cwd=ROOT, timeout=120, check=True)
    return json.loads(out.stdout)["strokes"]
