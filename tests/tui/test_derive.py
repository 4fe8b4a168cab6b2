"""The derive thread makes a submitted job itself, once a burst of edits is over: the copy
of the song and kit is made once a burst, on the worker thread, not once a key."""
from __future__ import annotations

import threading
import time

from tests.tui.conftest import make_app, wait_until


def test_a_burst_of_job_makers_makes_one_job_on_the_worker(rock):
    from tui.derive import Deriver, Job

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
    from tui.derive import Deriver, Job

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
