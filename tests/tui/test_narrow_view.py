"""In a narrow terminal V shows the 3D view instead of the editor and V again brings the
editor back: its keys must then reach it (the hidden editor had lost the focus)."""
from __future__ import annotations

from tests.tui.conftest import make_app


async def test_after_the_view_and_back_the_grid_takes_its_keys_again(rock):
    kit, song = rock
    app = make_app(kit, song, graphics="halfblock")
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause(0.3)
        before = app.grid.velocity
        await pilot.press("V")
        await pilot.pause(0.2)
        assert app.has_class("show-view")
        await pilot.press("V")
        await pilot.pause(0.2)
        assert not app.has_class("show-view")
        await pilot.press("plus")
        await pilot.pause(0.1)
        assert app.grid.velocity == before + 8
        assert app.focused is app.grid
