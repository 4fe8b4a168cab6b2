"""The on-disk cache of performances and reach tables (drumtutor.core.motion.cached, drumtutor.core.base.diskcache):
a performance read back equals the one built, array for array; check-motion prints the
same with and without it and, read back, never loads numba; an entry that is corrupt,
tampered with, foreign or not the user's is ignored (rebuilt), never trusted."""
from __future__ import annotations

import os
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.base import diskcache
from drumtutor.core.motion import cached
from drumtutor.core.motion import plan as P
from drumtutor.core.motion.performance import Performance
from drumtutor.core.song.files import load_song

ROOT = Path(__file__).resolve().parents[2]
SONG = ROOT / "songs" / "tom-fill.toml"

# The cache under test is each test's own, empty at its start: never the session's shared,
# read-only one (tests/conftest.py).
pytestmark = pytest.mark.own_cache


@pytest.fixture
def cache(tmp_path, monkeypatch):
    d = tmp_path / "cache"
    monkeypatch.setenv("DRUMTUTOR_CACHE", str(d))
    return d


def _entries(cache: Path, kind: str = cached.PERFORMANCE) -> list[Path]:
    return sorted((cache / kind).glob("*.bin"))


def _no_build(monkeypatch):
    def fail(*a, **k):
        raise AssertionError("built although cached")
    monkeypatch.setattr(Performance, "build", classmethod(fail))


def _assert_same(a: Performance, b: Performance) -> None:
    assert a.strokes == b.strokes and a.length == b.length and a.tempo == b.tempo
    for name in ("arms", "feet"):
        ta, tb = getattr(a, name), getattr(b, name)
        assert ta.keys() == tb.keys()
        for k in ta:
            for field in ("joints", "times", "angles", "ease"):
                assert np.array_equal(getattr(ta[k], field), getattr(tb[k], field))
            assert ta[k].impacts == tb[k].impacts
    assert np.array_equal(a.head_yaw_pitch, b.head_yaw_pitch)
    assert np.array_equal(a.rig.seated, b.rig.seated)
    t = np.linspace(0.0, a.length, 301)
    assert np.array_equal(a.angles_many(t), b.angles_many(t))
    pa, pb = a.scene_pose(1.0), b.scene_pose(1.0)
    assert pa.part_transforms.keys() == pb.part_transforms.keys()
    for k in pa.part_transforms:
        assert np.array_equal(pa.part_transforms[k], pb.part_transforms[k])


def test_cached_and_uncached_performances_are_identical(cache, monkeypatch):
    song, kit = load_song(SONG)
    built = Performance.build(kit, song, 90)
    first = cached.performance(kit, song, 90)  # builds and stores
    assert len(_entries(cache)) == 1
    _no_build(monkeypatch)
    song2, kit2 = load_song(SONG)  # another process would load the files again
    again = cached.performance(kit2, song2, 90)
    assert again.kit is kit2 and again.song is song2  # the caller's objects, not copies
    assert again.rig.figure is built.rig.figure
    _assert_same(built, first)
    _assert_same(built, again)


def test_another_tempo_or_an_edit_is_another_entry(cache):
    song, kit = load_song(SONG)
    cached.performance(kit, song, 90)
    cached.performance(kit, song, 100)
    assert len(_entries(cache)) == 2
    note = next(iter(song.blocks[0].notes.values()))
    note.velocity = max(1, note.velocity - 20)
    perf = cached.performance(kit, song, 100)
    assert len(_entries(cache)) == 3
    _assert_same(perf, Performance.build(kit, song, 100))


@pytest.mark.parametrize("damage", ["flip", "truncate", "foreign_key", "group_readable",
                                    "symlink", "evil_pickle"])
def test_a_bad_entry_is_ignored_and_rebuilt(cache, monkeypatch, damage, tmp_path):
    song, kit = load_song(SONG)
    ref = cached.performance(kit, song, 90)
    (entry,) = _entries(cache)
    data = entry.read_bytes()
    if damage == "flip":
        entry.write_bytes(data[:-100] + bytes([data[-100] ^ 1]) + data[-99:])
    elif damage == "truncate":
        entry.write_bytes(data[: len(data) // 2])
    elif damage == "foreign_key":  # signed by someone else's key
        (cache / "key").unlink()
    elif damage == "group_readable":
        entry.chmod(0o640)
    elif damage == "symlink":
        other = tmp_path / "elsewhere.bin"
        other.write_bytes(data)
        other.chmod(0o600)
        entry.unlink()
        entry.symlink_to(other)
    elif damage == "evil_pickle":
        # Even correctly signed, a pickle may build only arrays and drumtutor's classes.
        payload = pickle.dumps(os.system)
        import hashlib
        import hmac
        key = (cache / "key").read_bytes()
        tag = hmac.new(key, entry.stem.encode() + b"\0" + payload, hashlib.sha256).digest()
        entry.write_bytes(diskcache.MAGIC + tag + payload)
    loads = []
    real = diskcache._Unpickler.load
    monkeypatch.setattr(diskcache._Unpickler, "load", lambda self: loads.append(1) or real(self))
    again = cached.performance(kit, song, 90)
    _assert_same(ref, again)
    if damage in ("flip", "truncate", "foreign_key", "group_readable", "symlink"):
        assert not loads  # refused before unpickling anything
    # Rebuilt and stored again, a regular owner-only file.
    (entry,) = _entries(cache)
    st = os.lstat(entry)
    assert entry.is_file() and not entry.is_symlink() and st.st_mode & 0o077 == 0


def test_a_folder_open_to_others_is_not_used(cache):
    cache.mkdir(mode=0o700)
    cache.chmod(0o777)
    song, kit = load_song(SONG)
    cached.performance(kit, song, 90)
    assert not (cache / cached.PERFORMANCE).exists()
    assert not (cache / "key").exists()


def test_cache_off(monkeypatch, tmp_path):
    monkeypatch.setenv("DRUMTUTOR_CACHE", "off")
    monkeypatch.setenv("DRUMTUTOR_HOME", str(tmp_path / "home"))
    assert diskcache.cache_dir() is None
    song, kit = load_song(SONG)
    cached.performance(kit, song, 90)
    assert not any((tmp_path / "home").rglob("*.bin"))


def test_cache_folder_is_the_users(monkeypatch, tmp_path):
    monkeypatch.delenv("DRUMTUTOR_CACHE", raising=False)
    monkeypatch.delenv("DRUMTUTOR_HOME", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert diskcache.cache_dir() == tmp_path / "xdg" / "drumtutor"


def test_reach_table_cached_on_disk(cache, monkeypatch):
    _song, kit = load_song(SONG)
    P._REACH_CACHE.clear()
    table = P.reach_table(kit)
    assert len(_entries(cache, cached.REACH)) == 1
    P._REACH_CACHE.clear()
    from drumtutor.core.motion import arms

    monkeypatch.setattr(arms.ArmPlanner, "reach", lambda self, *a: pytest.fail("recomputed"))
    assert P.reach_table(kit) == table
    P._REACH_CACHE.clear()


def test_check_motion_same_output_cached_and_numba_free(tmp_path):
    env = dict(os.environ, DRUMTUTOR_CACHE=str(tmp_path / "cache"))
    cmd = [sys.executable, "-m", "drumtutor.cli", "check-motion", str(SONG), "--json"]
    off = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True,
                         env=dict(env, DRUMTUTOR_CACHE="off")).stdout
    first = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, check=True,
                           env=env).stdout
    code = ("import sys, io, contextlib; from drumtutor.cli import main; b = io.StringIO()\n"
            "with contextlib.redirect_stdout(b): rc = main(sys.argv[1:])\n"
            "assert 'numba' not in sys.modules, 'numba loaded'\n"
            "sys.stdout.write(b.getvalue()); sys.exit(rc)")
    second = subprocess.run([sys.executable, "-c", code, "check-motion", str(SONG), "--json"],
                            cwd=ROOT, capture_output=True, text=True, env=env, check=False)
    assert second.returncode == 0, second.stderr
    assert off == first == second.stdout
    timeline = [sys.executable, "-m", "drumtutor.cli", "timeline", str(SONG), "--json"]
    tl_off = subprocess.run(timeline, cwd=ROOT, capture_output=True, text=True, check=True,
                            env=dict(env, DRUMTUTOR_CACHE="off")).stdout
    subprocess.run(timeline, cwd=ROOT, capture_output=True, check=True, env=env)
    r = subprocess.run([sys.executable, "-c", code, "timeline", str(SONG), "--json"], cwd=ROOT,
                       capture_output=True, text=True, env=env, check=False)
    assert r.returncode == 0, r.stderr  # the reach table from the cache: no IK, no numba
    assert r.stdout == tl_off


def test_a_figure_from_a_file_is_cached_by_its_content(cache, monkeypatch):
    from drumtutor.core.motion.figure import load_figure

    nancy = ROOT.parent / "shared" / "testdata" / "hanim" / "nancy_h-anim.wrl"
    if not nancy.is_file():
        pytest.skip("shared test data not here")
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    figure = load_figure(nancy)
    built = Performance.build(kit, song, figure=figure)
    cached.performance(kit, song, figure=figure)
    _no_build(monkeypatch)
    again = cached.performance(kit, song, figure=figure)
    assert again.rig.figure is figure
    _assert_same(built, again)


def test_the_default_drummer_read_back_equals_the_parsed_one(cache):
    from drumtutor.core.motion import figure as F

    built = F._build_default_figure()
    first = cached.default_figure(F._build_default_figure)  # parses and stores
    assert len(_entries(cache, cached.FIGURE)) == 1
    again = cached.default_figure(lambda: pytest.fail("parsed although cached"))
    for f in (first, again):
        # The whole object graph (joints, segments, meshes, sites, the skeleton).
        assert pickle.dumps(f) == pickle.dumps(built)
        for name in ("parent", "offset", "llimit", "ulimit", "stiffness"):
            assert np.array_equal(getattr(f.skel, name), getattr(built.skel, name))
