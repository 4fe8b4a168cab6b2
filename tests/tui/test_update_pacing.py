"""The paced screen-update timer (drumtutor/tui/textual_hooks.py): a tick as soon as the screen is
resumed once a period has passed since the last tick began, else at the end of that
period; never two ticks within a period; none while paused. Driven by a fake clock, so
no assertion here depends on how fast this machine is."""
from __future__ import annotations

import asyncio
from typing import ClassVar

from textual.app import App
from textual.screen import Screen
from textual.widgets import Static

from drumtutor.tui import textual_hooks
from drumtutor.tui.textual_hooks import PacedTimer, delay_before_tick

PERIOD = 1 / 60


def test_delay_before_tick():
    assert delay_before_tick(-float("inf"), 5.0, PERIOD) == 0.0
    assert delay_before_tick(1.0, 1.0 + 2 * PERIOD, PERIOD) == 0.0
    assert abs(delay_before_tick(1.0, 1.005, PERIOD) - (PERIOD - 0.005)) < 1e-12


class _Target:  # a timer holds a weak reference to its target
    pass


class _Recorder(PacedTimer):
    """Records each tick's (fake) time and pauses, as the screen's update does."""

    def __init__(self, clock):
        self.target_ = _Target()  # never sent anything: _tick is replaced
        super().__init__(self.target_, PERIOD, pause=True)
        self.clock = clock
        self.ticks: list[float] = []

    async def _tick(self, *, next_timer: float, count: int) -> None:
        self.ticks.append(self.clock[0])
        self.pause()


def test_ticks_at_once_or_a_period_after_the_last(monkeypatch):
    clock = [100.0]

    async def fake_sleep(seconds: float) -> None:
        clock[0] += seconds
        await asyncio.sleep(0)

    monkeypatch.setattr(textual_hooks, "clock", lambda: clock[0])
    monkeypatch.setattr(textual_hooks, "sleep", fake_sleep)

    async def settle() -> None:
        for _ in range(20):
            await asyncio.sleep(0)

    async def scenario() -> list[float]:
        timer = _Recorder(clock)
        task = asyncio.get_running_loop().create_task(timer._run())
        await settle()
        assert timer.ticks == []          # paused from the start: nothing
        timer.resume()
        await settle()                    # long after any tick: at once
        clock[0] = 100.005
        timer.resume()
        await settle()                    # 5 ms after the last: at its period's end
        clock[0] = 100.5
        timer.resume()
        await settle()                    # idle a while: at once again
        clock[0] = 100.505
        timer.resume()
        await asyncio.sleep(0)            # it is waiting out the period...
        timer.pause()                     # ...and is paused meanwhile
        await settle()
        ticks_while_paused = list(timer.ticks)
        clock[0] = 101.0
        timer.resume()
        await settle()
        task.cancel()
        return ticks_while_paused + [None] + timer.ticks[len(ticks_while_paused):]

    got = asyncio.run(scenario())
    assert got[:3] == [100.0, 100.0 + PERIOD, 100.5]
    assert got[3] is None                 # no tick while paused
    assert got[4:] == [101.0]


class _CountingScreen(Screen):
    updates = 0

    def compose(self):
        yield Static("0", id="n")

    def _on_timer_update(self) -> None:
        type(self).updates += 1
        super()._on_timer_update()


class _Counter(App):
    BINDINGS: ClassVar[list] = [("x", "bump", "bump")]

    def on_mount(self) -> None:
        self.push_screen(_CountingScreen())

    def action_bump(self) -> None:
        n = self.screen.query_one("#n", Static)
        n.update(str(int(str(n.render())) + 1))


def test_installed_screens_paint_through_the_paced_timer():
    assert textual_hooks.install() is None  # the Textual here is in the range
    assert textual_hooks.installed.paced_updates  # and has what the timer replaces

    async def go():
        app = _Counter()
        async with app.run_test() as pilot:
            await pilot.pause()
            assert isinstance(app.screen._update_timer, PacedTimer)
            before = _CountingScreen.updates
            await pilot.press("x", "x")
            await pilot.pause(0.1)
            assert _CountingScreen.updates > before  # the key's change was painted
            assert str(app.screen.query_one("#n", Static).render()) == "2"
            assert not app.screen._dirty_widgets

    asyncio.run(go())
