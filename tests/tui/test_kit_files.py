"""The kit editor's kit files: load another kit for the song, save the kit as a new file."""
from __future__ import annotations

import copy

from drumtutor.core.kit import ops
from drumtutor.core.kit.files import load_kit, save_kit
from tests.tui.conftest import SIZE, make_app


async def _answer(pilot, text: str) -> None:
    """Open prompt: type over the suggested text, then Enter."""
    await pilot.pause()
    await pilot.press(*text, "enter")
    await pilot.pause()


async def test_load_another_kit_rows_follow_and_bad_files_change_nothing(rock, tmp_path,
                                                                       monkeypatch):
    kit, song = rock
    small = copy.deepcopy(kit)
    ops.remove_part(small, "crash1")
    small.name = "small"
    save_kit(small, tmp_path / "small.toml")
    (tmp_path / "bad.toml").write_text("name = [\n")
    monkeypatch.chdir(tmp_path)  # typed relative paths start here
    app = make_app(kit, song)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        # A broken file and a missing one: one line each, nothing changes.
        rev = app.doc.revision
        await pilot.press("o")
        await _answer(pilot, "bad.toml")
        assert app.doc.revision == rev and "invalid TOML" in app.message
        assert app.query_one("#status").has_class("error")
        await pilot.press("o")
        await _answer(pilot, "nowhere.toml")
        # The prompt stays open with the text as typed and says what is wrong.
        prompt = app.screen
        assert "file not found" in prompt.problem and prompt.input.value == "nowhere.toml"
        await pilot.press("escape")
        assert app.doc.revision == rev and len(app.screen_stack) == 1
        assert app.doc.kit.name == kit.name and "crash1/edge" in app.doc.kit.hitpoint_ids()
        # The smaller kit: its rows replace the old ones; the crash's notes go, reported.
        assert any(h == "crash1/edge" for b in app.doc.song.blocks for h, _ in b.notes)
        await pilot.press("o")
        await _answer(pilot, "small.toml")
        assert app.doc.kit.name == "small", app.message
        assert app.doc.kit.path == (tmp_path / "small.toml").resolve()
        assert "crash1/edge" not in app.doc.kit.hitpoint_ids()
        assert not any(h == "crash1/edge" for b in app.doc.song.blocks for h, _ in b.notes)
        assert "crash1" in app.message and not app.query_one("#status").has_class("error")
        assert "kit: small" in str(app.query_one("#header").render())
        assert str(app.kit_editor.tree.root.label) == "small"
        await pilot.press("f1")
        assert "crash1/edge" not in app.grid.render().plain
        # Undo brings the old kit and its notes back.
        await pilot.press("u")
        assert app.doc.kit.name == kit.name
        assert app.doc.song.blocks == song.blocks


async def test_save_the_kit_as_a_new_file(rock, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2", "M")  # an edit, so the copy differs from the file
        rev, path = app.doc.revision, app.doc.kit.path
        await pilot.press("O")
        await _answer(pilot, "mine.toml")
        out = tmp_path / "mine.toml"
        assert out.is_file(), app.message
        assert app.message == "saved the kit as mine.toml (sounds in mine-sounds/)"
        saved = load_kit(out)
        assert saved.hitpoint_ids() == app.doc.kit.hitpoint_ids()
        a, b = saved.hitpoint_world("hihat/bow"), app.doc.kit.hitpoint_world("hihat/bow")
        assert max(abs(x - y) for x, y in zip(a, b)) < 1e-6  # the mirrored kit was saved
        sounds = {lv.sound for r in saved.hitpoints() for lv in r.hitpoint.levels}
        assert sounds and all((tmp_path / "mine-sounds" / s).is_file() for s in sounds)
        # The open kit is now that file (no new edit); the song will refer to it.
        assert app.doc.revision == rev and app.doc.kit.path == out and path != out
        # A name that is not a .toml file is refused in the prompt, the text kept.
        await pilot.press("O")
        await _answer(pilot, "mine.txt")
        assert not (tmp_path / "mine.txt").exists() and ".toml" in app.screen.problem
        await pilot.press("escape")
        await pilot.press("O")
        await pilot.pause()
        await pilot.press("escape")
        assert len(app.screen_stack) == 1


async def test_a_loaded_kit_is_referred_to_not_copied(rock, tmp_path, monkeypatch):
    from drumtutor.core.song.files import load_song

    kit, song = rock
    other = copy.deepcopy(kit)
    other.name = "other"
    save_kit(other, tmp_path / "other.toml")
    monkeypatch.chdir(tmp_path)
    app = make_app(kit, song, song_path=tmp_path / "mine.toml")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2", "o")
        await _answer(pilot, "other.toml")
        assert app.doc.kit.name == "other", app.message
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert "saved" in app.message, app.message
    saved, saved_kit = load_song(tmp_path / "mine.toml")
    assert saved_kit.path == (tmp_path / "other.toml").resolve()
    assert not (tmp_path / "mine-kit.toml").exists()
    # An edited kit, though, is saved beside the song so the song keeps its edits.
    app = make_app(load_kit(tmp_path / "other.toml"), saved, song_path=tmp_path / "mine.toml")
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2", "down", "x")  # remove the first part under the root
        await pilot.pause()
        assert app.doc.dirty, app.message
        await pilot.pause()
        await pilot.press("ctrl+s")
        await pilot.pause()
    assert (tmp_path / "mine-kit.toml").exists()
