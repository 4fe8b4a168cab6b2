"""The derive thread makes a submitted job itself, once a burst of edits is over: the copy
of the song and kit is made once a burst, on the worker thread, not once a key."""
from __future__ import annotations

import threading
import time

from tests.tui.conftest import make_app, wait_until


def test_a_burst_of_job_makers_makes_one_job_on_the_worker(rock):
    from drumtutor.tui.derive import Deriver, Job

    made: list[tuple[int, str]] = []
    got: list[int] = []
    done = threading.Event()

    def on_sticking(rev, strokes):
        got.append(rev)
        done.set()

    def maker(rev):
        def make() -> Job:
            made.append((rev, threading.current_thread().name))
            return Job(rev, *rock)
        return make

    d = Deriver(on_sticking, debounce_s=0.2)
    try:
        for rev in range(5):
            d.submit(maker(rev))
        assert done.wait(120)  # a cold numba cache compiles the planner first
        assert made == [(4, "derive")]
        assert got == [4]
    finally:
        d.stop()


def test_a_job_that_cannot_be_made_is_reported_and_the_thread_lives_on(rock):
    from drumtutor.tui.derive import Deriver, Job

    errors: list[BaseException] = []
    got: list[int] = []
    done = threading.Event()

    def broken() -> Job:
        raise ValueError("no copy")

    d = Deriver(lambda rev, s: (got.append(rev), done.set()),
                on_error=lambda rev, exc: errors.append(exc), debounce_s=0.05)
    try:
        d.submit(broken)
        deadline = time.monotonic() + 5
        while not errors and time.monotonic() < deadline:
            time.sleep(0.02)
        assert [str(e) for e in errors] == ["no copy"]
        d.submit(Job(7, *rock))  # the next one works
        assert done.wait(120)  # a cold numba cache compiles the planner first
        assert got == [7]
    finally:
        d.stop()


async def test_edits_in_a_burst_copy_the_document_once(rock, monkeypatch):
    """Keys held down: the app's document is copied for the derive thread once the keys
    stop (the sticking then matches the last edit), not once per key."""
    app = make_app(*rock)
    async with app.run_test() as pilot:
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        copies: list[str] = []
        real = app.doc.snapshot

        def snapshot():
            copies.append(threading.current_thread().name)
            return real()

        monkeypatch.setattr(app.doc, "snapshot", snapshot)
        app.deriver.debounce_s = 5.0  # the burst below is surely within one window
        await pilot.press(*["space", "right"] * 4)
        app.deriver.debounce_s = 0.05
        app._derive()  # as after one more edit: wakes it, the window is over
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        assert copies == ["derive"]


def test_without_a_child_process_the_deriver_builds_here(rock, monkeypatch):
    """A worker that cannot start (no interpreter to run): the sticking still comes."""
    from contextlib import contextmanager

    from drumtutor.core.compiled.lazyjit import NeedsNumba
    from drumtutor.core.motion.worker import MotionWorker
    from drumtutor.tui.derive import Deriver, Job

    @contextmanager
    def needs_numba():  # as a first start's IK would: here it is numba or the child
        raise NeedsNumba("the IK")
        yield

    monkeypatch.setattr("drumtutor.core.compiled.lazyjit.without_numba", needs_numba)
    monkeypatch.setattr("drumtutor.core.motion.worker.sys.executable", "/nonexistent/python3")
    got: list[int] = []
    errors: list[BaseException] = []
    done = threading.Event()
    w = MotionWorker()
    asked: list[int] = []
    real = w.sticking
    w.sticking = lambda kit, song: (asked.append(1), real(kit, song))[1]
    d = Deriver(lambda rev, s: (got.append(rev), done.set()),
                on_error=lambda rev, exc: errors.append(exc), debounce_s=0.01, worker=w)
    try:
        d.submit(Job(3, *rock))
        assert done.wait(120)
        assert got == [3] and not errors
        assert asked == [1] and w.started == 0  # asked, no child could start: built here
    finally:
        d.stop()


def test_the_app_builds_the_drummer_in_a_child_and_never_loads_numba(tmp_path):
    """The app with the view and sound, nothing cached: the first performance, a play and an
    edit's new performance are all built by the worker's child; the app's own process never
    imports numba (~100 MiB), and what it shows is what building here gives."""
    import os
    import subprocess
    import sys

    from tests.tui.conftest import ROOT

    code = f"""
import asyncio, sys, time
from drumtutor.core.edit.loading import open_song_or_kit
from drumtutor.core.edit.document import Document
from drumtutor.core.audio.transport import Transport
from drumtutor.tui.app import DrumtutorApp

kit, song, _ = open_song_or_kit({str(ROOT / 'songs' / 'rock-beat.toml')!r})
tr = Transport.for_song(kit, song)

async def until(cond, what):
    deadline = time.monotonic() + 240
    while not cond():
        assert time.monotonic() < deadline, what
        await asyncio.sleep(0.05)

async def main():
    app = DrumtutorApp(Document(kit, song, None), tr, "halfblock")
    async with app.run_test(size=(120, 40)) as pilot:
        await until(lambda: app.performance is not None, "no first performance")
        await pilot.press("f5")
        await asyncio.sleep(1.0)
        await pilot.press("f5")
        await until(lambda: not tr.playing, "still playing")
        await pilot.press("l", "l", "space")
        await until(lambda: app.doc.revision == 1, "the edit did not happen")
        await until(lambda: app.performance_revision == 1, "no performance for the edit")
        assert app.deriver.worker.started >= 1
        assert "numba" not in sys.modules, "the app loaded numba"
        edited, strokes = app.doc.song, app.strokes
    from drumtutor.core.motion.plan import planned_strokes
    assert strokes == planned_strokes(kit, edited), "the child's sticking differs"

asyncio.run(main())
tr.close()
"""
    env = {**os.environ, "DRUMTUTOR_CACHE": str(tmp_path / "cache"), "DRUMTUTOR_AUDIO": "null",
           "DRUMTUTOR_SHARE": "0", "DRUMTUTOR_HOME": str(tmp_path / "home")}
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, env=env, capture_output=True,
                       text=True, timeout=300, check=False)
    assert r.returncode == 0, r.stderr[-3000:]
