"""Screen updates as soon as something changed, at most ``MAX_FPS`` a second.

Textual (8.x) paints a screen from a repeating timer that is paused while nothing is
dirty and resumed when something is. Its timer keeps a fixed grid of tick times, and
after a pause it skips one grid point too many: the tick after a paint comes between one
and two periods after the paint *ended* (17-33 ms at 60 updates a second, on top of the
paint itself). While a song plays the playhead repaints the grid every step, so a key's
effect waited for that second grid point: traced in the app, a velocity key's action ran
~2 ms after the key arrived and its paint began 24-33 ms later, with the loop idle.

This module gives each screen a timer that ticks as soon as it is resumed, unless the
last tick *began* less than one period ago, in which case it ticks when that period is
over. Same limit on the update rate, none of the extra wait. Installed once by the app
(``install``); a Textual without the private names it replaces is left as it is.
"""
from __future__ import annotations

import math

from textual import _time
from textual import screen as _screen
from textual.timer import EventTargetGone, Timer

_clock = _time.get_time   # both replaceable by tests (a clock they drive)
_sleep = _time.sleep


def delay_before_tick(last_start: float, now: float, period: float) -> float:
    """Seconds to wait before the next tick: none once a period has passed since the
    last tick began."""
    return max(0.0, last_start + period - now)


class PacedTimer(Timer):
    """A repeating timer whose ticks are at least ``interval`` apart (start to start)
    and otherwise come as soon as the timer is active; no fixed grid of tick times."""

    async def _run(self) -> None:
        last_start = -math.inf
        while True:
            await self._active.wait()
            wait = delay_before_tick(last_start, _clock(), self._interval)
            if wait > 0:
                await _sleep(wait)
                await self._active.wait()  # paused meanwhile: wait to be resumed
            last_start = _clock()
            try:
                await self._tick(next_timer=last_start, count=0)
            except EventTargetGone:
                break


_MANGLED = "_Screen__update_timer"


def _paced_update_timer(self: _screen.Screen) -> Timer:
    timer = getattr(self, _MANGLED)
    if timer is None:
        timer = PacedTimer(self, _screen.UPDATE_PERIOD, name="screen_update",
                           callback=self._on_timer_update, pause=True)
        timer._start()
        self._timers.add(timer)
        setattr(self, _MANGLED, timer)
    return timer


def install() -> bool:
    """Give every screen the paced update timer; False (nothing changed) where this
    Textual does not have the update timer this replaces."""
    screen_cls = _screen.Screen
    if not (isinstance(screen_cls.__dict__.get("_update_timer"), property)
            and hasattr(screen_cls, "_on_timer_update")
            and hasattr(_screen, "UPDATE_PERIOD")):
        return False
    screen_cls._update_timer = property(_paced_update_timer,
                                        doc="Timer used to perform updates (paced).")
    return True
