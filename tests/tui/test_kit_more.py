"""Kit editor: hjkl in the tree, a hitpoint's place / kind / name, hearing a hitpoint,
a new empty kit."""
from __future__ import annotations

import numpy as np

from tests.tui.conftest import SIZE, answer, make_app
from tests.tui.test_kit_hitpoints import _select_leaf


async def test_hjkl_and_a_hitpoints_place_kind_and_name(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        tree = app.kit_editor.tree
        await pilot.pause()
        await pilot.press("j", "j")
        assert tree.cursor_line == 2
        await pilot.press("k")
        assert tree.cursor_line == 1
        node = tree.cursor_node
        await pilot.press("h")  # fold the part
        assert not node.is_expanded
        await pilot.press("l")  # unfold it again
        assert node.is_expanded
        # A hitpoint: its place, its kind, its name (the song's notes follow the name).
        await _select_leaf(pilot, app, "snare/head")
        notes = sum(1 for b in app.doc.song.blocks for (h, _) in b.notes if h == "snare/head")
        assert notes
        await pilot.press("equals_sign")
        await answer(pilot, "x 3")
        assert app.doc.kit.part("snare").hitpoint("head").position[0] == 0.03, app.message
        await pilot.press("equals_sign")
        await answer(pilot, "kind sideways")
        assert "a kind is" in app.screen.problem
        app.screen.input.value = "name centre"
        await pilot.press("enter")
        await pilot.pause()
        assert "snare/centre" in app.doc.kit.hitpoint_ids(), app.message
        assert sum(1 for b in app.doc.song.blocks for (h, _) in b.notes
                   if h == "snare/centre") == notes
        await pilot.press("u", "u")
        assert app.doc.kit.part("snare").hitpoint("head").position[0] == 0.0


async def test_enter_on_a_hitpoint_schedules_its_sound(rock):
    from drumtutor.core.audio.transport import Transport

    kit, song = rock
    tr = Transport.for_song(kit, song, output=False)
    app = make_app(kit, song, transport=tr)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        await _select_leaf(pilot, app, "snare/head")
        assert not tr.auditioning
        await pilot.press("enter")
        assert tr.auditioning and "heard" in app.message and not tr.playing
        audio = np.concatenate([tr.render(1024) for _ in range(20)])
        assert np.abs(audio).max() > 0.01  # the snare, while the song stays stopped


async def test_a_new_empty_kit(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2", "K")
        await pilot.pause()
        assert app.doc.kit.hitpoint_ids() == [] and app.doc.kit.name == "new kit"
        assert all(not b.notes for b in app.doc.song.blocks)
        # Parts added to it have their sounds (read from the shipped kit's folder).
        await pilot.press("a")
        from tests.tui.conftest import choose

        await choose(pilot, "kick")
        assert app.doc.kit.hitpoint_ids() == ["kick/pedal"], app.message
        await pilot.press("u", "u")
        assert "snare/head" in app.doc.kit.hitpoint_ids()
