"""Import from the app: I in the song editor asks for a file; a MIDI groove becomes a new
song on the kit in use, a Hydrogen kit becomes the song's kit; a bad path changes nothing."""
from __future__ import annotations

from pathlib import Path

import pytest

from tests.conftest import TESTDATA

from .conftest import SIZE, answer, choose, make_app

GMD = sorted((TESTDATA / "gmd").glob("*.mid")) if (TESTDATA / "gmd").is_dir() else []
ROCKKIT = Path("/usr/share/hydrogen/data/drumkits/GMRockKit/drumkit.xml")


@pytest.mark.skipif(not GMD, reason="../shared/testdata/gmd is absent")
async def test_import_a_midi_groove_from_the_song_editor(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        kit_before = app.doc.kit.name
        await pilot.press("I")
        await pilot.pause()
        assert len(app.screen_stack) == 2
        await answer(pilot, str(GMD[0]))
        assert len(app.screen_stack) == 1
        song = app.doc.song
        assert "imported" in app.message and "quantisation median" in app.message, app.message
        assert len(song.blocks) > 10 and app.doc.kit.name == kit_before
        assert app.doc.song_path is None  # a new song: ctrl+s asks for its name
        assert app.doc.dirty  # in no file yet: quitting asks
        # Repeats are separate blocks in the editor: editing one leaves the others.
        assert len({id(b) for b in song.blocks}) == len(song.blocks)


async def test_a_missing_file_changes_nothing(rock, tmp_path):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        rev = app.doc.revision
        await pilot.press("I")
        await answer(pilot, str(tmp_path / "nothing.mid"))
        assert app.doc.revision == rev and "file not found" in app.message
        assert app.query_one("#status").has_class("error")


@pytest.mark.skipif(not ROCKKIT.is_file(), reason="hydrogen-data is not installed")
async def test_pick_a_hydrogen_kit_by_name(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("I")
        await answer(pilot, "GMRockKit")
        assert app.doc.kit.name == "GMRockKit", app.message
        assert any(r.part.role == "cowbell" for r in app.doc.kit.hitpoints())
        await pilot.press("u")  # undoable like any kit change
        assert app.doc.kit.name != "GMRockKit"


@pytest.mark.skipif(not GMD, reason="../shared/testdata/gmd is absent")
async def test_an_import_asks_before_it_replaces_unsaved_edits(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("space")  # an unsaved edit
        edited = app.doc.song
        assert app.doc.dirty
        await pilot.press("I")
        await answer(pilot, str(GMD[0]))
        assert len(app.screen_stack) == 2  # the question
        await pilot.press("escape")  # keep working
        await pilot.pause()
        assert app.doc.song is edited and "kept working" in app.message
        await pilot.press("I")
        await answer(pilot, str(GMD[0]))
        await choose(pilot, "discard")
        await pilot.pause()
        assert app.doc.song is not edited and "imported" in app.message
