"""The suite's shared set-up: private user folders for every test, and one read-only cache
of the demo songs' performances for the whole session.

The shared performance cache (drumtutor.core.base.diskcache, drumtutor.core.motion.cached):
deriving a performance seats the drummer and solves the IK (a second or more per song, and
every app a test starts derives one). Once per session, before any test runs, the demo
songs of songs/ are derived on their kits at their own tempos into a session temp folder,
which is then made read-only (owner read/execute only; for root, who ignores modes, also
the immutable attribute) and checked: a probe write must fail, else the cache is not
shared at all. Every test then reads that cache (a test, or a CLI it runs, that derives
anything else builds it and fails to store it: the folder is shared, so no test leaves
anything for the next). Tests that test the cache itself mark themselves ``own_cache``
and get an empty, writable cache of their own (tests/motion/test_cached.py).

Built only for a run of ``SHARED_CACHE_MIN_TESTS`` or more tests (a focused run of a few
tests would wait longer for the cache than for what it saves); ``DRUMTUTOR_TEST_CACHE``
``=on``/``=off`` forces it either way (off: every test derives, as before).
"""
from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
TESTDATA = SHARED / "testdata"

SHARED_CACHE_ENV = "DRUMTUTOR_TEST_SHARED_CACHE"  # the folder, for xdist workers
SHARED_CACHE_MIN_TESTS = 100
_PREFIX = "drumtutor-test-cache-"
_READY = "READY"  # written last before the folder is locked: the cache is whole and shared
_BUILD_JOBS = 2

# One process per group of songs: it derives each on its own kit at its own tempo, with
# the arguments the app, the motion worker and the CLI's check-motion/snapshot use (no
# planner, the whole song, the default drummer), so their keys are the ones they look up.
# Its last line is the program's fingerprint the entries are keyed by.
_BUILD = """
import sys
from drumtutor.core.base import diskcache
from drumtutor.core.motion import cached
from drumtutor.core.song.files import load_song
for path in sys.argv[1:]:
    song, kit = load_song(path)
    cached.performance(kit, song)
print(diskcache.fingerprint())
"""


def pytest_configure(config):
    config.addinivalue_line(
        "markers", "own_cache: the test gets an empty, writable performance cache of its "
        "own instead of the session's shared read-only one (tests of the cache)")
    if os.environ.get(SHARED_CACHE_ENV):
        return  # an xdist worker (or a nested run): the controller made it
    mode = os.environ.get("DRUMTUTOR_TEST_CACHE", "auto").lower()
    if mode not in ("auto", "on", "off"):
        raise pytest.UsageError(f"DRUMTUTOR_TEST_CACHE={mode!r}: expected auto, on or off")
    _sweep_stale()
    # Made now, empty and locked, so that xdist's workers (started after this hook)
    # inherit its name; filled in once the run's tests are known (below).
    folder = Path(tempfile.mkdtemp(prefix=f"{_PREFIX}{os.getpid()}-"))
    os.environ[SHARED_CACHE_ENV] = str(folder)
    config._drumtutor_cache = {"folder": folder, "mode": mode, "done": False}
    config.add_cleanup(lambda: _remove(folder))
    _lock(folder)  # until filled: nothing may write there meanwhile


def pytest_collection_finish(session):
    """Without xdist: the tests are known, none has run yet."""
    if not hasattr(session.config, "workerinput"):
        _fill_shared_cache(session.config, len(session.items))


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_node_collection_finished(node, ids):
    """With xdist, in the controller: called before any test is handed to a worker."""
    _fill_shared_cache(node.config, len(ids))


def _fill_shared_cache(config, n_tests: int) -> None:
    state = getattr(config, "_drumtutor_cache", None)
    if state is None or state["done"]:
        return
    state["done"] = True
    mode, folder = state["mode"], state["folder"]
    if config.option.collectonly:
        return  # nothing runs
    if mode == "off" or (mode == "auto" and n_tests < SHARED_CACHE_MIN_TESTS):
        state["note"] = f"not built ({mode}, {n_tests} tests): every test derives its own"
        return
    _unlock(folder)
    songs = sorted(str(p) for p in (ROOT / "songs").glob("*.toml"))
    env = {**os.environ, "DRUMTUTOR_CACHE": str(folder), "DRUMTUTOR_HOME": str(folder / "home"),
           "DRUMTUTOR_AUDIO": "null"}
    procs = [subprocess.Popen([sys.executable, "-c", _BUILD, *songs[i::_BUILD_JOBS]], cwd=ROOT,
                              env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT)
             for i in range(_BUILD_JOBS)]
    outs = [(p, p.communicate(timeout=600)[0]) for p in procs]
    failed = [out.decode(errors="replace")[-2000:] for p, out in outs if p.returncode != 0]
    shutil.rmtree(folder / "home", ignore_errors=True)
    if failed:
        _lock(folder)
        raise pytest.UsageError("could not build the shared performance cache:\n" + failed[0])
    fingerprint = outs[0][1].decode().split()[-1]
    state["fingerprint"] = fingerprint
    (folder / _READY).write_text(fingerprint + "\n")
    entries = sum(1 for _ in folder.rglob("*.bin"))
    if _lock(folder):
        state["note"] = f"{entries} entries in {folder}, read-only"
    else:
        _unlock(folder)
        (folder / _READY).unlink()
        _lock(folder)
        state["note"] = "not shared: the folder could not be made read-only here"


def pytest_report_header(config):
    state = getattr(config, "_drumtutor_cache", None)
    if state is not None:
        return f"shared performance cache: {state['folder']} (filled after collection)"
    return None


def pytest_terminal_summary(terminalreporter, config):
    state = getattr(config, "_drumtutor_cache", None)
    if state is not None and "note" in state:
        terminalreporter.write_line(f"shared performance cache: {state['note']}")
    if state is not None and "fingerprint" in state:
        from drumtutor.core.base import diskcache

        diskcache._FINGERPRINT = None  # this process's, if any, is from before the run
        if diskcache.fingerprint() != state["fingerprint"]:
            terminalreporter.write_line(
                "shared performance cache: drumtutor/core changed during the run, so the "
                "processes started after the change derived their own performances")


def _sweep_stale() -> None:
    """The shared caches of sessions that were killed before their clean-up (named by
    their pid, and immutable for root: the temp folder's own clean-up cannot remove
    them). Another session's that still runs is left alone."""
    for folder in Path(tempfile.gettempdir()).glob(f"{_PREFIX}*"):
        pid = folder.name[len(_PREFIX):].split("-", 1)[0]
        if pid.isdigit() and not _alive(int(pid)):
            _remove(folder)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:
        return True  # someone else's
    return True


def _writable(folder: Path) -> bool:
    """Whether this process can still add to or change anything in ``folder``."""
    for d in [folder, *(p for p in folder.rglob("*") if p.is_dir())]:
        probe = d / ".probe"
        try:
            fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
        except OSError:
            continue
        os.close(fd)
        os.unlink(probe)
        return True
    for f in (p for p in folder.rglob("*") if p.is_file()):
        try:
            os.close(os.open(f, os.O_WRONLY))  # opened for writing (nothing written)
        except OSError:
            continue
        return True
    return False


def _lock(folder: Path) -> bool:
    """Owner read-only, every file and folder; True when a write there now fails."""
    for p in sorted(folder.rglob("*"), reverse=True):
        p.chmod(0o500 if p.is_dir() else 0o400)
    folder.chmod(0o500)
    if _writable(folder) and shutil.which("chattr"):
        # Root (or CAP_DAC_OVERRIDE) writes through modes; not through the immutable flag.
        subprocess.run(["chattr", "-R", "+i", str(folder)], check=False,
                       capture_output=True)
    return not _writable(folder)


def _unlock(folder: Path) -> None:
    if shutil.which("chattr"):
        subprocess.run(["chattr", "-R", "-i", str(folder)], check=False, capture_output=True)
    folder.chmod(0o700)
    for p in folder.rglob("*"):
        p.chmod(0o700 if p.is_dir() else 0o600)


def _remove(folder: Path) -> None:
    if folder.exists():
        _unlock(folder)
        shutil.rmtree(folder, ignore_errors=True)


_SHARED_READY: bool | None = None


def shared_cache_fingerprint() -> str | None:
    """The program's fingerprint (diskcache.fingerprint) the shared cache was built with."""
    folder = _shared_cache()
    return (Path(folder) / _READY).read_text().strip() if folder else None


def _shared_cache() -> str | None:
    """The session's shared cache folder when it was built and locked (decided before any
    test ran, so asked once per process)."""
    global _SHARED_READY
    folder = os.environ.get(SHARED_CACHE_ENV)
    if _SHARED_READY is None:
        _SHARED_READY = bool(folder) and (Path(folder) / _READY).is_file()
    return folder if _SHARED_READY else None


@pytest.fixture(autouse=True)
def _private_user_dirs(request, tmp_path, monkeypatch):
    """Settings, recovery files and imported kits of a test go to its own temp folder,
    never to the user's (and one test's autosave is never offered to the next)."""
    monkeypatch.setenv("DRUMTUTOR_HOME", str(tmp_path / "userhome"))
    # The performance cache (drumtutor.core.base.diskcache): the session's read-only one;
    # an empty one of the test's own for tests of the cache; none when it was not built.
    if request.node.get_closest_marker("own_cache"):
        monkeypatch.setenv("DRUMTUTOR_CACHE", str(tmp_path / "own-cache"))
    else:
        monkeypatch.setenv("DRUMTUTOR_CACHE", _shared_cache() or "off")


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
