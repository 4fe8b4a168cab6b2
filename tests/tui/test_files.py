"""Files in the app as a user meets them: a new song from nothing, save as, templates,
asking before replacing or creating, every way out with unsaved work."""
from __future__ import annotations

import sys

from drumtutor.core.song.files import load_song
from tests.tui.conftest import ROOT, SIZE, answer, make_app, wait_until


def _fake_run(monkeypatch):
    from drumtutor.tui import app as tui_app

    seen = {}

    def fake_run(self):
        seen["app"] = self

    monkeypatch.setattr(tui_app.DrumtutorApp, "run", fake_run)
    monkeypatch.setattr(sys.stdout, "isatty", lambda: True, raising=False)
    monkeypatch.setattr(sys.stdin, "isatty", lambda: True, raising=False)
    return seen


async def test_a_new_song_from_nothing_saved_and_reopened(tmp_path, monkeypatch):
    from drumtutor.cli import app as entry

    seen = _fake_run(monkeypatch)
    out = tmp_path / "groove.toml"
    assert entry.run_app(str(out), "none") == 0
    doc = seen["app"].doc
    assert doc.song_path == out.resolve() and not out.exists() and not doc.dirty
    assert doc.song.title == "groove" and doc.kit.path == (ROOT / "kits" / "default.toml")
    app = make_app(doc.kit, doc.song, song_path=doc.song_path)
    async with app.run_test(size=SIZE) as pilot:
        assert "groove.toml (new)" in str(app.query_one("#header").render())
        await pilot.press("space", "right", "right", "space", "ctrl+s")
        await pilot.pause()
        assert app.message == "saved groove.toml" or app.message == f"saved {out}"
        assert len(app.screen_stack) == 1  # its own file: no question
    song, _ = load_song(out)
    assert sorted(song.blocks[0].notes) == [("kick/pedal", 0), ("kick/pedal", 2)]
    # Reopened from the command line it is a song like any other.
    assert entry.run_app(str(out), "none") == 0
    assert seen["app"].doc.song.blocks == song.blocks
    # A new song in a folder that does not exist is refused, nothing created.
    from drumtutor.cli import main

    assert main([str(tmp_path / "nowhere" / "x.toml")]) == 1
    assert not (tmp_path / "nowhere").exists()


async def test_save_as_onto_an_existing_file_asks_and_no_writes_nothing(rock, song_file,
                                                                       monkeypatch):
    monkeypatch.chdir(song_file.parent)
    other = song_file.with_name("other.toml")
    other.write_text("keep me\n")
    app = make_app(*rock, song_path=song_file)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("down", "space", "f12")
        await answer(pilot, "other.toml")
        assert "other.toml exists: replace?" in app.screen.title_text
        await pilot.press("n")
        await pilot.pause()
        assert other.read_text() == "keep me\n" and app.doc.dirty
        assert app.message == "nothing written"
        await pilot.press("f12")
        await answer(pilot, "other.toml")
        await pilot.press("y")
        await pilot.pause()
        assert app.message == "saved other.toml" and not app.doc.dirty
        assert app.doc.song_path == other.resolve()
    assert load_song(other)[0].blocks == app.doc.song.blocks


async def test_missing_folders_are_created_only_when_asked(rock, song_file, monkeypatch):
    monkeypatch.chdir(song_file.parent)
    app = make_app(*rock, song_path=song_file)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f12")
        await answer(pilot, "new/dir/x")
        assert "new/dir does not exist: create it?" in app.screen.title_text
        await pilot.press("escape")
        await pilot.pause()
        assert not (song_file.parent / "new").exists()
        await pilot.press("f12")
        await answer(pilot, "new/dir/x")
        await pilot.press("y")
        await pilot.pause()
        assert (song_file.parent / "new" / "dir" / "x.toml").is_file(), app.message


async def test_shipped_demos_are_templates(rock, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    demo = ROOT / "songs" / "rock-beat.toml"
    before = demo.read_bytes()
    kit_before = (ROOT / "kits" / "default.toml").read_bytes()
    app = make_app(*rock, song_path=demo)
    async with app.run_test(size=SIZE) as pilot:
        assert "(template)" in str(app.query_one("#header").render())
        await pilot.press("down", "space", "ctrl+s")
        await pilot.pause()
        prompt = app.screen
        assert "shipped demo" in prompt.title_text
        # Its own name (or anything in the shipped folders) is refused, the text kept.
        prompt.input.value = str(demo)
        await pilot.press("enter")
        assert "templates" in prompt.problem and app.screen is prompt
        prompt.input.value = str(ROOT / "kits" / "default.toml")
        await pilot.press("enter")
        assert "templates" in prompt.problem
        prompt.input.value = "my-rock"
        await pilot.press("enter")
        await pilot.pause()
        assert app.message == "saved my-rock.toml", app.message
        # The kit editor's save as refuses the default kit's place too.
        await pilot.press("f2", "M", "O")
        await pilot.pause()
        app.screen.input.value = str(ROOT / "kits" / "default.toml")
        await pilot.press("enter")
        assert "templates" in app.screen.problem
        await pilot.press("escape")
    assert demo.read_bytes() == before
    assert (ROOT / "kits" / "default.toml").read_bytes() == kit_before
    assert (tmp_path / "my-rock.toml").is_file()


async def test_messages_name_the_files_written_after_a_kit_edit(rock, song_file, monkeypatch):
    from drumtutor.core.edit.loading import open_song_or_kit

    monkeypatch.chdir(song_file.parent)
    kit, song, _ = open_song_or_kit(song_file)
    app = make_app(kit, song, song_path=song_file)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2", "M", "ctrl+s")
        await pilot.pause()
        assert app.message == ("saved rock-beat.toml and its kit rock-beat-kit.toml "
                               "(sounds in rock-beat-kit-sounds/)"), app.message
        assert song_file.with_name("rock-beat-kit.toml").is_file()
        # Saved as another song, the kit beside it is a new file too; an existing one asks.
        song_file.with_name("t-kit.toml").write_text("not mine\n")
        await pilot.press("M", "f12")
        await answer(pilot, "t")
        assert "t-kit.toml exists: replace?" in app.screen.title_text
        await pilot.press("n")
        await pilot.pause()
        assert song_file.with_name("t-kit.toml").read_text() == "not mine\n"
        assert not song_file.with_name("t.toml").exists()


async def test_every_way_out_asks_with_unsaved_edits(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("down", "space")
        # The command palette's Quit.
        await pilot.press("ctrl+p")
        await pilot.pause()
        await pilot.press(*"quit")
        await pilot.pause(0.5)
        await pilot.press("enter")
        await pilot.pause()
        from drumtutor.tui.files import QuitScreen

        assert isinstance(app.screen, QuitScreen) and app.is_running
        await pilot.press("escape")
        await pilot.pause()
        assert app.message == "kept working" and app.is_running
        # SIGTERM asks the same question (the handler the event loop runs).
        app._terminated()
        await pilot.pause()
        assert isinstance(app.screen, QuitScreen)
        assert "SIGTERM" in app.screen.title_text
        await pilot.press("escape")
        await pilot.pause()
        # ctrl+q asks; ctrl+q again quits without saving.
        await pilot.press("ctrl+q")
        await pilot.pause()
        assert isinstance(app.screen, QuitScreen)
        await pilot.press("ctrl+q")
        await wait_until(pilot, lambda: not app.is_running, timeout=5)


async def test_new_and_open_ask_about_unsaved_edits(rock, song_file, monkeypatch):
    monkeypatch.chdir(song_file.parent)
    app = make_app(*rock, song_path=song_file)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("down", "space", "ctrl+n")
        await pilot.pause()
        assert "unsaved edits" in app.screen.title_text
        await pilot.press("escape")
        await pilot.pause()
        assert app.doc.song_path == song_file
        await pilot.press("ctrl+n")
        await pilot.pause()
        await pilot.press("down", "down", "enter")  # discard the edits
        await pilot.pause()
        assert app.doc.song_path is None and not app.doc.song.blocks[0].notes
        assert "(not saved yet)" in str(app.query_one("#header").render())
        assert not app.doc.can_undo
        # Open completes the path with Tab.
        await pilot.press("ctrl+o")
        await pilot.pause()
        app.screen.input.value = "rock-b"
        await pilot.press("tab")
        assert app.screen.input.value == "rock-beat.toml"
        await pilot.press("enter")
        await pilot.pause()
        assert app.doc.song_path == song_file.resolve() and app.doc.song.title == "Rock beat"


async def test_a_new_song_sketched_in_sixteen_bars_takes_its_files_name(rock, tmp_path,
                                                                       monkeypatch):
    monkeypatch.chdir(tmp_path)
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("ctrl+n", "space", "C")
        await answer(pilot, "15")
        assert len(app.doc.song.blocks) == 16 and app.grid.block == 0
        assert all(b.notes == app.doc.song.blocks[0].notes for b in app.doc.song.blocks)
        await pilot.press("u")
        assert len(app.doc.song.blocks) == 1  # one undo step
        await pilot.press("ctrl+r", "ctrl+s")
        await answer(pilot, "my-groove")
        assert app.message == "saved my-groove.toml" and not app.doc.dirty
    song, _ = load_song(tmp_path / "my-groove.toml")
    assert song.title == "my groove" and len(song.blocks) == 16
