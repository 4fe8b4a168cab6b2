"""The app's layout at small sizes, compared with stored SVG snapshots
(pytest-textual-snapshot; after a deliberate change of the layout:
``pytest tests/tui/test_snapshots.py --snapshot-update`` and look at the report)."""
from __future__ import annotations

import asyncio
import time

import pytest

from tests.tui.conftest import ROOT

pytest.importorskip("pytest_textual_snapshot")


def _app(song="rock-beat.toml"):
    from drumtutor.core.edit.loading import open_song_or_kit
    from tests.tui.conftest import make_app

    kit, s, _ = open_song_or_kit(ROOT / "songs" / song)
    # No 3D view: its pixels depend on the machine's OpenGL, the layout does not.
    return make_app(kit, s, song_path=ROOT / "songs" / song, graphics="none")


async def _settled(pilot) -> None:
    """The sticking derived (no stale rows), then a quiet moment."""
    app = pilot.app
    # Bounded generously and failing by name: on a loaded machine the derive can take long,
    # and a picture taken before it would differ from the reference for the wrong reason.
    deadline = time.monotonic() + 120
    while app.sticking_revision != app.doc.revision:
        assert time.monotonic() < deadline, "the sticking was never derived"
        await pilot.pause()
        await asyncio.sleep(0.05)
    app.status("? lists every key")
    await pilot.pause()


@pytest.mark.parametrize("size", [(80, 24), (60, 20)])
def test_song_editor_small(snap_compare, size):
    async def before(pilot):
        await pilot.press("down", "down", "right", "right", "shift+right", "shift+down")
        await _settled(pilot)

    assert snap_compare(_app(), terminal_size=size, run_before=before)


@pytest.mark.parametrize("size", [(80, 24), (60, 20)])
def test_kit_editor_small(snap_compare, size):
    async def before(pilot):
        await pilot.press("f2", "j", "j")
        await _settled(pilot)

    assert snap_compare(_app(), terminal_size=size, run_before=before)


def test_help_screen_80x24(snap_compare):
    async def before(pilot):
        await _settled(pilot)
        await pilot.press("question_mark")
        await pilot.pause()

    assert snap_compare(_app(), terminal_size=(80, 24), run_before=before)


def test_a_six_eight_block_at_80x24(snap_compare):
    async def before(pilot):
        from drumtutor.core.edit.document import SetMeter

        pilot.app.apply(SetMeter(6, 8))
        await _settled(pilot)

    assert snap_compare(_app("waltz.toml"), terminal_size=(80, 24), run_before=before)
