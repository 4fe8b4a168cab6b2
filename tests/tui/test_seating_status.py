"""The app says where the drummer's legs cannot clear the kit, and what to change (the
snare head at 0.65 m over a 55 cm throne set 12 cm nearer: both thighs in its shell, and
nothing told the user)."""
from __future__ import annotations

from drumtutor.core.kit import ops
from drumtutor.core.song.files import load_song
from tests.tui.conftest import ROOT, make_app, wait_until


async def test_the_status_line_names_the_collision_and_the_remedy():
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    y = kit.hitpoint_world("snare/head")[1]
    ops.move_part(kit, "snare", "y", 0.65 - y)
    kit.throne_position = (0.0, 0.0, 0.0)
    kit.throne_height = 0.55
    app = make_app(kit, song)
    async with app.run_test(size=(160, 40)) as pilot:
        await wait_until(pilot, lambda: app.seating is not None, timeout=240.0)
        assert not app.seating.clear
        # short enough for an 80-column status line, the remedy included
        assert app.message.startswith("seat: ") and len(app.message) <= 78
        assert "snare/shell" in app.message and "throne" in app.message
        assert app.message.endswith(" up")  # the snare raised: the last remedy


async def test_a_kit_that_seats_clear_says_nothing_of_it(rock):
    kit, song = rock
    app = make_app(kit, song)
    async with app.run_test(size=(160, 40)) as pilot:
        await wait_until(pilot, lambda: app.seating is not None, timeout=240.0)
        assert app.seating.clear
        assert "seated" not in app.message
