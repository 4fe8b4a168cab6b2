"""drumtutor.tui.quiet_gc: once set up, the app's long-lived objects leave Python's full collections,
which otherwise stop the UI thread ~70-80 ms every few seconds while playing."""
from __future__ import annotations

import gc

import pytest

from drumtutor.tui import quiet_gc
from tests.tui.conftest import SIZE, make_app, wait_until


@pytest.fixture
def fresh(monkeypatch):
    monkeypatch.setattr(quiet_gc, "_frozen", False)
    yield
    gc.unfreeze()


def test_objects_alive_at_the_freeze_are_out_of_every_generation(fresh):
    kept = [[n] for n in range(1000)]  # containers: the collector tracks them
    before = gc.get_freeze_count()
    assert quiet_gc.freeze_startup_objects()
    assert gc.get_freeze_count() >= before + len(kept)
    watched = {id(x) for x in kept}
    for generation in range(3):
        assert not watched & {id(o) for o in gc.get_objects(generation)}
    made_later = [[1]]
    assert any(o is made_later for o in gc.get_objects(0))  # new objects are collected as ever
    assert not quiet_gc.freeze_startup_objects()  # once only: later garbage stays collectable


@pytest.mark.parametrize("graphics", ["halfblock", "none"])
async def test_the_app_freezes_once_it_is_set_up(rock, monkeypatch, graphics):
    kit, song = rock
    calls = []
    monkeypatch.setattr(quiet_gc, "_frozen", False)
    monkeypatch.setattr(quiet_gc.gc, "freeze", lambda: calls.append("freeze"))
    app = make_app(kit, song, graphics=graphics)
    async with app.run_test(size=SIZE) as pilot:
        assert calls == []  # not while starting
        if graphics != "none":
            await wait_until(pilot, lambda: app.performance is not None, 60)
        await wait_until(pilot, lambda: calls, 10)
        await pilot.press("space", "plus")  # an edit, a new performance: no second freeze
        if graphics != "none":
            await wait_until(pilot, lambda: app.performance_revision >= 1, 60)
        await pilot.pause(0.8)
    assert calls == ["freeze"]
