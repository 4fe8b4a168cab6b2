"""drumtutor.core.motion.worker: the sticking and the performance built in a child process are the ones
built here, refer to the asker's own kit, and the child comes and goes as asked."""
from __future__ import annotations

import os
import signal
import threading
import time
from pathlib import Path

import pytest

from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.plan import planned_strokes
from drumtutor.core.motion.worker import MotionWorker, WorkerError, WorkerUnavailable
from tests.motion.test_cached import _assert_same as assert_same


@pytest.fixture
def default_kit(rock_song):
    return rock_song[1]


@pytest.fixture
def song(rock_song):
    return rock_song[0]


@pytest.fixture
def worker():
    w = MotionWorker(idle_s=30)
    yield w
    w.close()


def test_the_childs_sticking_and_performance_are_the_ones_built_here(worker, default_kit,
                                                                      song):
    strokes = worker.sticking(default_kit, song)
    assert strokes == planned_strokes(default_kit, song)
    perf = worker.performance(default_kit, song)
    assert isinstance(perf, Performance)
    assert perf.kit is default_kit  # bound to the asker's objects, not a copy of them
    here = Performance.build(default_kit, song)
    assert perf.strokes == here.strokes
    assert_same(perf, here)  # array for array
    assert worker.started == 1  # one child answered both


def _alive_or_zombie(pid: int) -> bool:
    # running, sleeping or a zombie: all still in the process table
    return os.path.exists(f"/proc/{pid}")


def _dead(pid: int) -> bool:
    """Gone from the process table, or a zombie (state Z in /proc/PID/stat)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return True
    return stat.rsplit(")", 1)[1].split()[0] in ("Z", "X")


def test_an_idle_child_exits_and_the_next_request_starts_another(default_kit, song):
    w = MotionWorker(idle_s=0.5)
    try:
        first = w.sticking(default_kit, song)
        pid = w.pid
        assert pid is not None
        deadline = time.monotonic() + 20
        # Watched from /proc, not through the worker (whose poll would reap it): the child
        # must vanish by itself, not linger as a zombie until the app's next request.
        while _alive_or_zombie(pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not _alive_or_zombie(pid)
        assert w.pid is None  # gone by itself: an idle app holds no IK process
        assert w.sticking(default_kit, song) == first
        assert w.started == 2
    finally:
        w.close()


def test_a_child_killed_between_requests_is_replaced(worker, default_kit, song):
    first = worker.sticking(default_kit, song)
    pid = worker.pid
    os.kill(pid, signal.SIGKILL)
    # Dead (a zombie until the worker reaps it) before the next request: waited for.
    deadline = time.monotonic() + 30
    while not _dead(pid):
        assert time.monotonic() < deadline, "SIGKILL did not end the child"
        time.sleep(0.01)
    assert worker.sticking(default_kit, song) == first
    assert worker.started == 2


def test_the_childs_error_comes_back_as_its_message(worker, default_kit, song):
    with pytest.raises(WorkerError, match="unknown request 'drum solo'"):
        worker._ask("drum solo", default_kit, song)
    assert worker.sticking(default_kit, song)  # and the child lives on
    assert worker.started == 1


def test_closing_ends_a_build_in_progress(default_kit, song):
    w = MotionWorker(idle_s=30)
    song.tempo = 83.0  # nothing cached for this one (the cache is off in tests anyway)
    got: list[BaseException | object] = []

    def ask():
        try:
            got.append(w.performance(default_kit, song))
        except BaseException as exc:  # noqa: BLE001 - what the asker sees is the test
            got.append(exc)

    t = threading.Thread(target=ask)
    t.start()
    deadline = time.monotonic() + 20
    while w.pid is None and time.monotonic() < deadline:
        time.sleep(0.01)
    pid = w.pid
    w.close()
    t.join(10)
    assert not t.is_alive()
    assert len(got) == 1 and isinstance(got[0], WorkerUnavailable)
    with pytest.raises(OSError):
        os.kill(pid, 0)  # the child is gone (reaped by close)
    with pytest.raises(WorkerUnavailable):
        w.sticking(default_kit, song)


def test_a_worker_that_cannot_start_says_so(default_kit, song, monkeypatch):
    monkeypatch.setattr("drumtutor.core.motion.worker.sys.executable", "/nonexistent/python3")
    w = MotionWorker()
    with pytest.raises(WorkerUnavailable, match="cannot start"):
        w.sticking(default_kit, song)
