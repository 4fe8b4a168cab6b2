from __future__ import annotations

import asyncio
import copy
import os
import shutil
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SIZE = (120, 40)

os.environ.setdefault("DRUMTUTOR_AUDIO", "null")
os.environ.setdefault("DRUMTUTOR_SHARE", "0")  # no view socket from test apps


@pytest.fixture(scope="session")
def _rock_once():
    from drumtutor.core.edit.loading import open_song_or_kit

    kit, song, _ = open_song_or_kit(ROOT / "songs" / "rock-beat.toml")
    return kit, song


@pytest.fixture
def song_file(tmp_path):
    """A copy of the rock demo and the default kit in a private folder."""
    kits = tmp_path / "kits"
    kits.mkdir()
    shutil.copy(ROOT / "kits" / "default.toml", kits / "default.toml")
    shutil.copytree(ROOT / "kits" / "default-sounds", kits / "default-sounds")
    songs = tmp_path / "songs"
    songs.mkdir()
    shutil.copy(ROOT / "songs" / "rock-beat.toml", songs / "rock-beat.toml")
    return songs / "rock-beat.toml"


def make_app(kit, song, song_path=None, graphics="none", transport=None):
    from drumtutor.core.edit.document import Document
    from drumtutor.tui.app import DrumtutorApp

    return DrumtutorApp(Document(copy.deepcopy(kit), copy.deepcopy(song), song_path),
                        transport, graphics)


@pytest.fixture
def rock(_rock_once):
    return copy.deepcopy(_rock_once)


async def wait_until(pilot, cond, timeout: float = 20.0) -> None:
    """Let the app run until ``cond()`` holds (worker threads finish), bounded."""
    deadline = time.monotonic() + timeout
    while not cond():
        if time.monotonic() > deadline:
            raise AssertionError("timed out waiting for the app")
        await pilot.pause()
        await asyncio.sleep(0.02)


@pytest.hookimpl(tryfirst=True)
def pytest_pyfunc_call(pyfuncitem):
    """Run ``async def`` tests here with asyncio (no async plugin is installed)."""
    if asyncio.iscoroutinefunction(pyfuncitem.obj):
        args = {a: pyfuncitem.funcargs[a] for a in pyfuncitem._fixtureinfo.argnames}
        asyncio.run(asyncio.wait_for(pyfuncitem.obj(**args), timeout=60))
        return True
    return None


async def answer(pilot, text: str) -> None:
    """The open prompt: type over the suggested text, then Enter."""
    await pilot.pause()
    await pilot.press(*text, "enter")
    await pilot.pause()


async def choose(pilot, option_id: str) -> None:
    """The open choice: move to the option with that id (arrow keys), then Enter."""
    from textual.widgets import OptionList

    await pilot.pause()
    options = pilot.app.screen.query_one(OptionList)
    want = options.get_option_index(option_id)
    while options.highlighted != want:
        await pilot.press("down" if (options.highlighted or 0) < want else "up")
    await pilot.press("enter")
    await pilot.pause()
