"""Every use of Textual's private internals in drumtutor, in one place, behind one gate.

Textual's public API does not give these three things, each measured worth its keep:

``keys in order``
    Textual handles a key on one of three paths: an app's priority binding at once, in
    the app's queue; a widget's own key handler (an ``Input``'s typing) in the focused
    widget's queue; every other binding once the key has bubbled through the queue of
    each ancestor up to the app. Keys that arrive in one read therefore overtake each
    other (``Home F5`` played from the old place; a digit typed into a prompt landed
    before the backspace typed ahead of it). ``dispatch_key`` runs one key through the
    same steps in the same order, at once, in the app's task; it needs the app's private
    ``App._check_bindings`` for the priority bindings (the public ``active_bindings``
    merges priority and other bindings into one table, and checks every action on every
    key). ``drumtutor/tui/keys.py`` feeds it the keys one after another.

``paced update timer``
    Textual paints a screen from a repeating timer with a fixed grid of tick times that
    skips one tick too many after a pause: a key's effect waited 17-33 ms after the
    playhead's paint (tmux, 120x40, worst key while playing: 47-66 -> 34 ms). The paced
    timer ticks as soon as it is resumed, at most ``MAX_FPS`` a second. It replaces the
    private ``Screen._update_timer`` property (the name-mangled
    ``Screen.__update_timer``, ``Screen._timers``, ``Screen._on_timer_update``,
    ``textual.screen.UPDATE_PERIOD``) and runs on ``Timer``'s private ``_run``,
    ``_active``, ``_interval``, ``_tick`` and ``_start``.

``partial updates``
    Textual writes a partial update of a line from the left edge of each widget it
    touches, so a one-cell change at column 40 re-sends the 39 cells before it (over SSH,
    each key's bytes). ``ChopsUpdate.render_segments`` (private ``textual._compositor``)
    is replaced by one that crops each piece to the dirty span on both sides and merges
    runs of equal style (one colour code a run, not a cell). The screen is the same; the
    bytes of a key's update are 11 % fewer on average, 30-60 % for a cursor or velocity
    key (rock demo, 120x40: 1888 -> 1678 B a key; a cursor move 395 -> 152 B).

(The song grid's repaint of the cells a key changed used private hooks too: a swapped
``_styles_cache``, ``_dirty_regions`` cleared, ``_set_dirty`` and
``_exchange_repaint_regions`` overridden. It now uses the public ``refresh(*regions)``, as
Textual's DataTable does: the UI thread's time for a key and its paint measured the same,
4.0 ms median headless, so no hook is kept for it.)

Only a Textual in ``COMPATIBLE`` (the range ``pyproject.toml`` pins, ``textual~=8.2``)
gets them; any other version keeps Textual's public behaviour and the app says so in one
line. ``install()`` is called by the app when it starts (never on import); it is
idempotent. ``tests/tui/test_textual_hooks.py`` fails if Textual renames, re-signs or
stops calling anything hooked here.
"""
from __future__ import annotations

import inspect
import math
import re
from dataclasses import dataclass

import textual
from rich.control import Control
from textual import _compositor, _time, events
from textual import screen as _screen
from textual.app import App
from textual.timer import EventTargetGone, Timer

COMPATIBLE = ((8, 2), (9, 0))  # textual~=8.2: at least 8.2, below 9
PIN = "textual~=8.2"


def version_tuple(version: str) -> tuple[int, int]:
    """``"8.2.8"`` -> (8, 2); a version that does not start with two numbers -> (0, 0)."""
    m = re.match(r"(\d+)\.(\d+)", version)
    return (int(m[1]), int(m[2])) if m else (0, 0)


def compatible(version: str | None = None) -> bool:
    low, high = COMPATIBLE
    return low <= version_tuple(version or textual.__version__) < high


@dataclass
class _State:
    keys_in_order: bool = False
    paced_updates: bool = False
    partial_updates: bool = False


installed = _State()


def install(version: str | None = None) -> str | None:
    """Install every hook where this Textual is in the compatible range; None, else the
    one line that says Textual's public behaviour is used instead."""
    version = version or textual.__version__
    if not compatible(version):
        return (f"Textual {version} is outside {PIN} (drumtutor's tested range): its own "
                "key order and screen updates are used")
    installed.keys_in_order = True
    _install_partial_updates()
    installed.paced_updates = _install_paced_updates()
    return None


# ---- keys in order ------------------------------------------------------------------

class _InOrder:
    """Mixed into a copy of a key or a paste handed to each widget in turn: it does not
    bubble (this module walks the ancestors), says whether a handler stopped it, and
    counts as forwarded (the app's ``on_event`` then runs its bindings, not a forward)."""

    is_forwarded = True
    stopped = False

    def stop(self, stop: bool = True):
        self.stopped = stop
        return super().stop(stop)


class InOrderKey(_InOrder, events.Key, bubble=False):
    pass


class InOrderPaste(_InOrder, events.Paste, bubble=False):
    pass


# Handlers are found by name: the copies reach the same ``_on_key``/``on_key`` methods.
InOrderKey.handler_name = events.Key.handler_name
InOrderPaste.handler_name = events.Paste.handler_name


def in_order_copy(event: events.Key | events.Paste):
    if isinstance(event, events.Key):
        return InOrderKey(event.key, event.character)
    return InOrderPaste(event.text)


async def dispatch_key(app: App, event: events.Key | events.Paste) -> None:
    """One key (or paste) from the terminal, through Textual's steps in Textual's order,
    all of it before this returns: the priority bindings (app down); each widget's own
    handlers from the focused one up to the screen (an ``Input`` types a character and
    stops the key there); then the other bindings, from the focused widget up, and the
    app's ``key_`` methods. Textual does the second and third step in each widget's
    queue in turn, later, while the next key is already being handled."""
    # As Textual's App.on_event, but for its clearing of a shown tooltip (private, and
    # drumtutor shows none).
    app.app_focus = True
    screen = app.screen
    if isinstance(event, events.Key):
        if (screen.maximized is not None and event.key == "escape"
                and app.escape_to_minimize):
            screen.minimize()
            return
        if await app._check_bindings(event.key, priority=True):
            return
    ordered = in_order_copy(event)
    for node in (app.focused or screen).ancestors_with_self:
        if node is app or not node.is_attached:
            break
        await node.on_event(ordered)
        if ordered.stopped:
            return
        ordered.prevent_default(False)  # as Textual does before the next widget up
    if isinstance(ordered, events.Key):
        await App.on_event(app, ordered)  # App._on_key: the bindings, then key_ methods


# ---- partial updates ----------------------------------------------------------------

def render_segments(self, console) -> str:
    """``ChopsUpdate.render_segments``, each piece cropped to the dirty span and its runs
    of equal style merged."""
    sequences: list[str] = []
    append = sequences.append
    move_to = Control.move_to
    last_y = self.spans[-1][0]
    for y, x1, x2 in self.spans:
        line = self.chops[y]
        for end, (x, strip) in zip(self.chop_ends[y], line.items()):
            if strip is None or x > x2 or end <= x1:
                continue
            start = max(x, x1)
            stop = min(end, x2)  # spans are [x1, x2)
            piece = strip.crop(start - x, stop - x).simplify()
            if piece.cell_length:
                append(move_to(start, y).segment.text)
                append(piece.render(console))
        if y != last_y:
            append("\n")
    return "".join(sequences)


_TEXTUAL_RENDER_SEGMENTS = _compositor.ChopsUpdate.render_segments


def _install_partial_updates() -> None:
    _compositor.ChopsUpdate.render_segments = render_segments
    installed.partial_updates = True


def uninstall_partial_updates() -> None:
    """Textual's own again (tests compare the two)."""
    _compositor.ChopsUpdate.render_segments = _TEXTUAL_RENDER_SEGMENTS
    installed.partial_updates = False


# ---- the paced update timer ---------------------------------------------------------

clock = _time.get_time  # both replaceable by tests (a clock they drive)
sleep = _time.sleep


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
            wait = delay_before_tick(last_start, clock(), self._interval)
            if wait > 0:
                await sleep(wait)
                await self._active.wait()  # paused meanwhile: wait to be resumed
            last_start = clock()
            try:
                await self._tick(next_timer=last_start, count=0)
            except EventTargetGone:
                break


MANGLED_UPDATE_TIMER = "_Screen__update_timer"
_TEXTUAL_UPDATE_TIMER = _screen.Screen.__dict__.get("_update_timer")


def _paced_update_timer(self: _screen.Screen) -> Timer:
    timer = getattr(self, MANGLED_UPDATE_TIMER)
    if timer is None:
        timer = PacedTimer(self, _screen.UPDATE_PERIOD, name="screen_update",
                           callback=self._on_timer_update, pause=True)
        timer._start()
        self._timers.add(timer)
        setattr(self, MANGLED_UPDATE_TIMER, timer)
    return timer


def _install_paced_updates() -> bool:
    """False (nothing changed) where this Textual lacks the update timer it replaces."""
    screen_cls = _screen.Screen
    if not (isinstance(_TEXTUAL_UPDATE_TIMER, property)
            and hasattr(screen_cls, "_on_timer_update")
            and hasattr(_screen, "UPDATE_PERIOD")):
        return False
    screen_cls._update_timer = property(_paced_update_timer,
                                        doc="Timer used to perform updates (paced).")
    return True


def signature_of(obj) -> list[str]:
    """The parameter names of a callable (the tests pin what is hooked)."""
    return list(inspect.signature(obj).parameters)
