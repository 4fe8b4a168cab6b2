from __future__ import annotations

import copy
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
TESTDATA = SHARED / "testdata"


@pytest.fixture(autouse=True)
def _private_user_dirs(tmp_path, monkeypatch):
    """Settings, recovery files and imported kits of a test go to its own temp folder,
    never to the user's (and one test's autosave is never offered to the next)."""
    monkeypatch.setenv("DRUMTUTOR_HOME", str(tmp_path / "userhome"))
    # No performance cache (drumtutor.core.base.diskcache) unless a test asks for one: every test derives
    # what it checks, and leaves no cache folder behind (tests/motion/test_cached.py).
    monkeypatch.setenv("DRUMTUTOR_CACHE", "off")


@pytest.fixture(scope="session")
def _default_kit_once():
    from drumtutor.core.kit.files import load_kit

    return load_kit(ROOT / "kits" / "default.toml")


@pytest.fixture
def default_kit(_default_kit_once):
    """A private copy of the embedded default kit."""
    return copy.deepcopy(_default_kit_once)


@pytest.fixture
def rock_song():
    from drumtutor.core.song.files import load_song

    return load_song(ROOT / "songs" / "rock-beat.toml")
