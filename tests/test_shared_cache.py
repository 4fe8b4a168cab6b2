"""The session's shared performance cache (tests/conftest.py): a test reads it, cannot add
to it or change it, and a test marked ``own_cache`` gets an empty one of its own."""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from drumtutor.core.base import diskcache
from drumtutor.core.motion import cached
from drumtutor.core.motion.performance import Performance
from drumtutor.core.song.files import load_song
from tests.conftest import ROOT, _shared_cache, shared_cache_fingerprint


def _shared() -> Path:
    folder = _shared_cache()
    if folder is None:
        # A focused run (under conftest.SHARED_CACHE_MIN_TESTS tests) or
        # DRUMTUTOR_TEST_CACHE=off: there is no shared cache to check; make test has one.
        pytest.skip("no shared cache in this run (built for runs of the whole suite)")
    return Path(folder)


def test_a_demo_song_is_read_from_the_shared_cache_without_building(monkeypatch):
    folder = _shared()
    assert os.environ["DRUMTUTOR_CACHE"] == str(folder)
    if diskcache.fingerprint() != shared_cache_fingerprint():
        # Its entries are keyed by the program as it was when the session began.
        pytest.skip("drumtutor/core was edited during this run: the shared cache is of "
                    "the program as it was")
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")

    def fail(*a, **k):
        raise AssertionError("built although the shared cache holds it")

    monkeypatch.setattr(Performance, "build", classmethod(fail))
    assert isinstance(cached.performance(kit, song), Performance)


def test_the_shared_cache_cannot_be_written(tmp_path):
    folder = _shared()
    before = sorted((p.relative_to(folder), p.read_bytes()) for p in folder.rglob("*")
                    if p.is_file())
    for d in [folder, *(p for p in folder.rglob("*") if p.is_dir())]:
        with pytest.raises(OSError):
            os.open(d / "new.bin", os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    entry = next((folder / cached.PERFORMANCE).glob("*.bin"))
    with pytest.raises(OSError):
        os.open(entry, os.O_WRONLY)
    # What the program does with a value it derived: not kept, and nothing changed.
    assert diskcache.store(cached.PERFORMANCE, "0" * 64, {"x": 1}) is False
    after = sorted((p.relative_to(folder), p.read_bytes()) for p in folder.rglob("*")
                   if p.is_file())
    assert after == before


@pytest.mark.own_cache
def test_a_test_of_the_cache_gets_an_empty_one_of_its_own(tmp_path):
    own = Path(os.environ["DRUMTUTOR_CACHE"])
    assert own.parent == tmp_path and not own.exists()
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    cached.performance(kit, song)
    assert len(list((own / cached.PERFORMANCE).glob("*.bin"))) == 1
