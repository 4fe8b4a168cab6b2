"""The kit editor on a hitpoint leaf: its dynamic levels and its force."""
from __future__ import annotations

import pytest
from textual.widgets import OptionList

from drumtutor.tui.kit_editor import parse_force, parse_level
from tests.tui.conftest import SIZE, make_app


def test_parse_level_and_force():
    assert parse_level(" kick-1.wav 1 50 ") == ("kick-1.wav", 1, 50)
    assert parse_level("my kick.wav 51 95") == ("my kick.wav", 51, 95)
    for bad, reason in (("kick-1.wav 50", "a sound and two velocities"),
                        ("kick-1.wav soft loud", "whole numbers")):
        with pytest.raises(ValueError, match=reason):
            parse_level(bad)
    assert parse_force(" 150 % ") == 150.0
    for bad in ("loud", "nan", ""):
        with pytest.raises(ValueError, match="number"):
            parse_force(bad)


async def _select_leaf(pilot, app, hid: str) -> None:
    tree = app.kit_editor.tree
    await pilot.pause()
    line = next(n.line for n in _nodes(tree.root) if tree.leaf_hids.get(n.id) == hid)
    delta = line - tree.cursor_line
    for _ in range(abs(delta)):
        await pilot.press("down" if delta > 0 else "up")
    assert tree.selected_hitpoint() == hid


def _nodes(node):
    yield node
    for c in node.children:
        yield from _nodes(c)


def _levels(app, hid: str):
    part, name = hid.split("/")
    return [(lv.sound, lv.vmin, lv.vmax) for lv in app.doc.kit.part(part).hitpoint(name).levels]


async def _choose(pilot, app, index: int) -> list[str]:
    """In the open ChoiceScreen: the option labels; then the option at ``index`` (-1: the
    last) is chosen."""
    await pilot.pause()
    options = app.screen.query_one(OptionList)
    labels = [str(options.get_option_at_index(i).prompt) for i in range(options.option_count)]
    keys = ["end"] if index < 0 else ["home", *["down"] * index]
    await pilot.press(*keys, "enter")
    await pilot.pause()
    return labels


async def _type(pilot, *keys: str) -> None:
    """In the open TextScreen: the keys (each character of a longer string), then Enter."""
    await pilot.pause()
    await pilot.press(*[k for key in keys for k in ([key] if key in _KEYS else key)], "enter")
    await pilot.pause()


_KEYS = {"home", "end", "backspace"}


async def test_levels_and_force_of_a_hitpoint(rock):
    hid = "kick/pedal"
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        (s1, _, _), (s2, _, _), (s3, _, hi3) = _levels(app, hid)
        # On a part (not a leaf) l unfolds or steps in (hjkl in the tree), no edit.
        rev = app.doc.revision
        await pilot.press("l")
        assert app.doc.revision == rev and app.kit_editor.tree.cursor_line == 1
        await _select_leaf(pilot, app, hid)
        assert "dynamic levels:" in str(app.query_one("#part-info").render())
        # The list: each level as "sound  vmin..vmax", then "add a level".
        await pilot.press("l")
        labels = await _choose(pilot, app, 0)
        assert labels == [f"{s}  {a}..{b}" for s, a, b in _levels(app, hid)] + ["add a level"]
        assert await _choose(pilot, app, 0) == ["edit: its sound, then its velocities",
                                                "remove"]
        assert app.screen.input.value == s1  # the sound (a file prompt), kept
        await _type(pilot)
        await _type(pilot, "end", "backspace", "backspace", "40")  # edits "1 50"
        assert _levels(app, hid)[0] == (s1, 1, 40), app.message
        assert app.kit_editor.tree.selected_hitpoint() == hid  # the cursor stays on the leaf
        # Remove the middle one; add one back.
        await pilot.press("l")
        await _choose(pilot, app, 1)
        await _choose(pilot, app, 1)
        assert [x[0] for x in _levels(app, hid)] == [s1, s3]
        await pilot.press("l")
        await _choose(pilot, app, -1)
        await _type(pilot, s2)  # over the suggested sound
        await _type(pilot, "41 95")
        assert _levels(app, hid) == [(s1, 1, 40), (s2, 41, 95), (s3, 96, hi3)], app.message
        # Refused: a sound the kit's folder lacks (the suggested "s3 96 128" as "xs3 96 128").
        rev = app.doc.revision
        await pilot.press("l")
        await _choose(pilot, app, -1)
        await _type(pilot, "home", "x")
        assert app.doc.revision == rev and "no such sound file" in app.screen.problem
        assert app.screen.input.value == "x" + s3  # kept as typed, to fix
        # Tab completes a sound's name from the kit's sounds folder.
        app.screen.input.value = s3[:-4]
        await pilot.press("tab")
        assert app.screen.input.value == s3
        await pilot.press("escape")
        # Escape at the list leaves everything as it was.
        await pilot.press("l")
        await pilot.pause()
        await pilot.press("escape")
        assert len(app.screen_stack) == 1 and app.doc.revision == rev
        await pilot.press("u")
        assert [x[0] for x in _levels(app, hid)] == [s1, s3]
        # The force, in %.
        force = app.doc.kit.part("kick").hitpoint("pedal").force
        await pilot.press("f")
        await _type(pilot, "150")
        assert app.doc.kit.part("kick").hitpoint("pedal").force == 150.0, app.message
        assert "force 150 %" in str(app.query_one("#part-info").render())
        rev = app.doc.revision
        await pilot.press("f")
        await _type(pilot, "500")
        assert app.doc.revision == rev and "0..400" in app.message
        assert app.doc.kit.part("kick").hitpoint("pedal").force == 150.0
        await pilot.press("u")
        assert app.doc.kit.part("kick").hitpoint("pedal").force == force
