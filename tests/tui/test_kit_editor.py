"""The kit editor through keys; every edit shows at once in the song grid's rows."""
from __future__ import annotations

from drumtutor.core.kit import ops
from drumtutor.core.kit.model import ROOT_ID
from tests.tui.conftest import SIZE, make_app, wait_until


async def _select(pilot, app, part_id: str) -> None:
    """Walk the tree's cursor with the arrow keys to the node of ``part_id``."""
    tree = app.query_one("#kit-tree")

    def find(node):
        if node.data == part_id:
            return node
        return next((f for c in node.children if (f := find(c)) is not None), None)

    target = find(tree.root)
    assert target is not None and target.line >= 0, f"{part_id} not in the tree"
    delta = target.line - tree.cursor_line
    for _ in range(abs(delta)):
        await pilot.press("down" if delta > 0 else "up")
    assert tree.cursor_node.data == part_id


async def _add_child(pilot, app, parent: str, type_name: str) -> None:
    from textual.widgets import OptionList

    await _select(pilot, app, parent)
    types = ops.allowed_children(app.doc.kit, parent)
    await pilot.press("i")
    await pilot.pause()
    await pilot.press("f1")  # ignored while the prompt is open
    assert app.mode == "kit"
    options = app.screen.query_one(OptionList)
    assert [options.get_option_at_index(i).id for i in range(options.option_count)] == types
    await pilot.press("home")
    for _ in range(types.index(type_name)):
        await pilot.press("down")
    await pilot.press("enter")
    await pilot.pause()


async def test_mode_switching(rock):
    from textual.widgets import ContentSwitcher

    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        switcher = app.query_one(ContentSwitcher)
        assert switcher.current == "song-editor" and app.focused is app.grid
        await pilot.press("f2")
        assert app.mode == "kit" and switcher.current == "kit-editor"
        assert app.focused is app.query_one("#kit-tree")
        assert "kit editor" in str(app.query_one("#header").render())
        await pilot.press("f1")
        assert app.mode == "song" and app.focused is app.grid
        await pilot.press("tab")
        assert app.mode == "kit"
        await pilot.press("tab")
        assert app.mode == "song"


async def test_adding_a_part_adds_rows_and_undo_spans_modes(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        before = app.doc.kit.hitpoint_ids()
        await pilot.press("f2")
        # Second floor-tom legs at the root, then a floor tom on them: a new row appears.
        await _add_child(pilot, app, ROOT_ID, "floortom-legs")
        legs = next(p.id for p in app.doc.kit.root.children if p.id not in
                    {q.id for q in rock[0].root.children})
        assert app.doc.kit.hitpoint_ids() == before  # legs have no hitpoints
        kinds = ops.allowed_children(app.doc.kit, legs)
        assert kinds
        await _add_child(pilot, app, legs, kinds[0])
        new = [h for h in app.doc.kit.hitpoint_ids() if h not in before]
        assert new, app.message
        assert app.doc.kit.part(legs).children[0].type == kinds[0]
        await pilot.press("f1")
        text = app.grid.render().plain
        assert all(h in text for h in new)
        # Undo in the song editor removes the kit edit; the rows follow.
        await pilot.press("u")
        assert app.doc.kit.hitpoint_ids() == before
        assert not any(h in app.grid.render().plain for h in new)
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)


async def test_move_rotate_priority_remove_mirror(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        await _select(pilot, app, "tom1")
        kit = app.doc.kit
        spec = kit.part("tom1").spec
        axis, key, fine = next((a, k, f) for a, k, f in (("x", "shift+left", "A"), ("z", "w", "W"),
                                                          ("y", "e", "E")) if a in spec.move)
        i = "xyz".index(axis)
        p0 = kit.part("tom1").position[i]
        await pilot.press(key)
        p1 = app.doc.kit.part("tom1").position[i]
        assert p1 != p0, app.message
        await pilot.press(fine)  # the fine step is smaller
        p2 = app.doc.kit.part("tom1").position[i]
        assert 0 < abs(p2 - p1) < abs(p1 - p0)
        pri = app.doc.kit.part("tom1").priority
        await pilot.press("P" if pri < 3 else "p")
        assert app.doc.kit.part("tom1").priority != pri
        rot_axis = next(iter(spec.rotate), None)
        if rot_axis is not None:
            r0 = app.doc.kit.part("tom1").rotation["xyz".index(rot_axis)]
            await pilot.press({"x": "r", "y": "y", "z": "z"}[rot_axis])
            assert app.doc.kit.part("tom1").rotation["xyz".index(rot_axis)] != r0
        # Mirror moves the hi-hat to the other side.
        hh_x = app.doc.kit.hitpoint_world("hihat/bow")[0]
        await pilot.press("M")
        assert abs(app.doc.kit.hitpoint_world("hihat/bow")[0] + hh_x) < 1e-6
        # Removing a part removes its rows (and the notes on them) from the song.
        await _select(pilot, app, "tom1")
        await pilot.press("delete")
        assert "tom1/head" not in app.doc.kit.hitpoint_ids()
        assert "tom1/head" not in app.doc.song.rows
        await pilot.press("f1")
        assert not any(line.startswith("tom1/head ")
                       for line in app.grid.render().plain.splitlines())


async def test_refused_kit_edit_shows_reason(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        await _select(pilot, app, "crash1")  # a cymbal takes nothing
        rev = app.doc.revision
        await pilot.press("i")
        assert app.doc.revision == rev
        assert "nothing more can be added" in app.message
        assert app.query_one("#status").has_class("error")
        # The hi-hat moves only up and down: a sideways move is refused with the reason.
        await _select(pilot, app, "hihat")
        x = app.doc.kit.part("hihat").position
        await pilot.press("shift+left")
        assert app.doc.revision == rev and app.doc.kit.part("hihat").position == x
        assert "cannot move along x" in app.message


async def test_exact_numbers_for_position_and_rotation(rock):
    import math

    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        await _select(pilot, app, "snare")
        await pilot.press("equals_sign")
        await pilot.pause()
        await pilot.press(*"y 3.5", "enter")
        assert abs(app.doc.kit.part("snare").position[1] - 0.035) < 1e-9, app.message
        await pilot.press("equals_sign")
        await pilot.pause()
        await pilot.press(*"rx -4", "enter")
        assert abs(app.doc.kit.part("snare").rotation[0] - math.radians(-4)) < 1e-9
        # Nonsense is refused with a reason; nothing changes.
        rev = app.doc.revision
        await pilot.press("equals_sign")
        await pilot.pause()
        await pilot.press(*"w 3", "enter")
        assert app.doc.revision == rev and "the axis is x, y or z" in app.message
        # Escape cancels.
        await pilot.press("equals_sign")
        await pilot.pause()
        await pilot.press("escape")
        assert app.doc.revision == rev and len(app.screen_stack) == 1
