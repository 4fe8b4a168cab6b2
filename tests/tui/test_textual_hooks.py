"""Each private Textual hook of drumtutor/tui/textual_hooks.py, pinned: the thing hooked
still exists with the shape the hook expects, AND a tiny app run through ``run_test()``
still reaches it. If Textual renames one, changes its signature or stops calling it, a
test here fails (rather than the grid showing stale lines or keys going astray)."""
from __future__ import annotations

import asyncio
import inspect
from typing import ClassVar

import pytest
from textual import _compositor, events
from textual import screen as textual_screen
from textual.app import App
from textual.binding import Binding
from textual.screen import Screen
from textual.timer import Timer
from textual.widget import Widget
from textual.widgets import Input, Static

from drumtutor.tui import textual_hooks
from drumtutor.tui.textual_hooks import (
    PacedTimer,
    compatible,
    dispatch_key,
    install,
    installed,
    render_segments,
    signature_of,
    version_tuple,
)


async def until(pilot, cond, timeout: float = 20.0) -> None:
    """Let the app run until ``cond()`` holds; the bound is generous, never a wait."""
    import time

    deadline = time.monotonic() + timeout
    while not cond():
        assert time.monotonic() < deadline, "timed out waiting for the app"
        await pilot.pause(0.01)


# ---- the gate -------------------------------------------------------------------------


def test_the_installed_textual_is_in_the_pinned_range():
    import tomllib
    from pathlib import Path

    import textual

    assert compatible(textual.__version__), textual.__version__
    project = tomllib.loads((Path(__file__).resolve().parents[2] / "pyproject.toml")
                            .read_text())
    assert textual_hooks.PIN in project["project"]["dependencies"]


@pytest.mark.parametrize("version, ok", [
    ("8.2.8", True), ("8.2.0", True), ("8.9.1", True), ("8.10.0", True),
    ("8.1.3", False), ("9.0.0", False), ("0.86.1", False), ("10.0", False),
    ("8.3.0rc1", True), ("nonsense", False),
])
def test_versions_in_and_out_of_the_range(version, ok):
    assert compatible(version) is ok


def test_version_tuple():
    assert version_tuple("8.2.8") == (8, 2)
    assert version_tuple("8.3rc1") == (8, 3)
    assert version_tuple("x") == (0, 0)


def test_outside_the_range_nothing_is_installed_and_one_line_says_so(monkeypatch):
    monkeypatch.setattr(textual_hooks, "installed", textual_hooks._State())
    render = _compositor.ChopsUpdate.render_segments
    timer = textual_screen.Screen.__dict__["_update_timer"]
    note = install("9.1.0")
    assert note is not None and "\n" not in note
    assert "9.1.0" in note and textual_hooks.PIN in note
    assert not textual_hooks.installed.keys_in_order
    assert _compositor.ChopsUpdate.render_segments is render
    assert textual_screen.Screen.__dict__["_update_timer"] is timer


def test_the_app_installs_them_when_it_starts_not_on_import():
    import subprocess
    import sys

    code = ("import drumtutor.tui.app, textual._compositor as c, textual.screen as s\n"
            "from drumtutor.tui import textual_hooks as h\n"
            "print(c.ChopsUpdate.render_segments is h.render_segments,"
            " s.Screen.__dict__['_update_timer'].fget is h._paced_update_timer,"
            " h.installed.keys_in_order)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.split()
    assert out == ["False", "False", "False"]


# ---- keys in order: App._check_bindings, and Textual's dispatch of a key ------------

def test_check_bindings_is_there_as_the_hook_calls_it():
    method = App._check_bindings
    assert inspect.iscoroutinefunction(method)
    assert signature_of(method) == ["self", "key", "priority"]
    assert inspect.signature(method).parameters["priority"].default is False


def test_a_key_copy_reaches_key_handlers_by_name_and_does_not_bubble():
    key = textual_hooks.in_order_copy(events.Key("a", "a"))
    assert key.handler_name == events.Key.handler_name == "on_key"
    assert not type(key).bubble and key.is_forwarded and key.is_printable
    paste = textual_hooks.in_order_copy(events.Paste("hi"))
    assert paste.handler_name == "on_paste" and paste.text == "hi"
    assert key.stop() is key and key.stopped


class _Field(Input):
    pass


class _Keys(App):
    """A priority binding on the app, a binding on the focused widget, typing."""

    BINDINGS: ClassVar[list] = [Binding("f5", "note('f5')", priority=True),
                                Binding("u", "note('u')")]

    def __init__(self) -> None:
        super().__init__()
        self.log_: list[str] = []

    def compose(self):
        yield _Field("12")

    def action_note(self, what: str) -> None:
        self.log_.append(f"{what}:{self.query_one(_Field).value}")


def test_dispatch_runs_priority_bindings_typing_and_bindings_in_order(monkeypatch):
    calls: list[tuple[str, bool]] = []
    real = App._check_bindings

    async def spy(self, key: str, priority: bool = False) -> bool:
        calls.append((key, priority))
        return await real(self, key, priority)

    monkeypatch.setattr(App, "_check_bindings", spy)

    async def go():
        app = _Keys()
        async with app.run_test() as pilot:
            await pilot.pause()
            field = app.query_one(_Field)
            field.focus()
            await pilot.pause()
            field.cursor_position = len(field.value)
            # All handled before dispatch_key returns: no queue between them.
            for key, char in (("3", "3"), ("f5", None), ("backspace", None),
                              ("backspace", None), ("9", "9"), ("u", "u")):
                await dispatch_key(app, events.Key(key, char))
            assert field.value == "19u"  # an Input types a printable u, the app's
            # non-priority u is not reached: the Input stopped the key
            assert app.log_ == ["f5:123"]
            field.blur()
            await pilot.pause()
            await dispatch_key(app, events.Key("u", "u"))
            assert app.log_ == ["f5:123", "u:19u"]

    asyncio.run(go())
    assert ("f5", True) in calls  # the priority check, by the hook
    assert ("u", False) in calls  # the other bindings, by Textual's App._on_key


def test_an_app_with_the_hook_gets_every_key_through_it(monkeypatch):
    """DrumtutorApp.on_event hands every terminal key to KeysInOrder: Textual must
    still deliver keys to App.on_event unforwarded (Pilot does as the driver does)."""
    from drumtutor.tui import keys as keys_module

    seen: list[str] = []
    real = textual_hooks.dispatch_key

    async def spy(app, event):
        seen.append(event.key)
        await real(app, event)

    monkeypatch.setattr(keys_module.textual_hooks, "dispatch_key", spy)

    class _Ordered(_Keys):
        async def on_event(self, event):
            if isinstance(event, events.Key) and not event.is_forwarded:
                await self.order.arrived(event)
                return
            await super().on_event(event)

    async def go():
        install()
        app = _Ordered()
        app.order = keys_module.KeysInOrder(app)
        async with app.run_test() as pilot:
            await pilot.press("f5", "u")
            await pilot.pause()
            return app.log_

    log = asyncio.run(go())
    assert seen == ["f5", "u"]
    assert log[0] == "f5:12"


# ---- the paced update timer -----------------------------------------------------------

def test_the_update_timer_hooked_is_there_as_the_hook_expects():
    prop = textual_screen.Screen.__dict__.get("_update_timer")
    assert isinstance(prop, property)
    assert hasattr(textual_screen, "UPDATE_PERIOD") and textual_screen.UPDATE_PERIOD > 0
    assert signature_of(textual_screen.Screen._on_timer_update) == ["self"]
    for name in ("_run", "_tick", "_start"):
        assert callable(getattr(Timer, name)), name
    assert signature_of(Timer._tick) == ["self", "next_timer", "count"]
    assert inspect.iscoroutinefunction(Timer._run)
    timer = Timer(Widget(), 0.5, pause=True)
    assert isinstance(timer._active, asyncio.Event) and timer._interval == 0.5
    # Textual's own property: the lazily made timer under the mangled name the hook
    # fills in, and the callback the hook's timer calls.
    original = inspect.getsource(textual_hooks._TEXTUAL_UPDATE_TIMER.fget)
    assert "self.__update_timer" in original and "_on_timer_update" in original


class _Count(Screen):
    ticks = 0

    def compose(self):
        yield Static("0", id="n")

    def _on_timer_update(self) -> None:
        type(self).ticks += 1
        super()._on_timer_update()


class _Bump(App):
    BINDINGS: ClassVar[list] = [("x", "bump", "bump")]

    def on_mount(self) -> None:
        self.push_screen(_Count())

    def action_bump(self) -> None:
        n = self.screen.query_one("#n", Static)
        n.update(str(int(str(n.render())) + 1))


def test_screens_paint_through_the_paced_timer_and_textual_still_resumes_it():
    assert install() is None

    async def go():
        app = _Bump()
        async with app.run_test() as pilot:
            await pilot.pause()
            screen = app.screen
            timer = screen._update_timer
            assert isinstance(timer, PacedTimer)
            assert getattr(screen, textual_hooks.MANGLED_UPDATE_TIMER) is timer
            assert timer in screen._timers
            before = _Count.ticks
            await pilot.press("x", "x")
            await until(pilot, lambda: _Count.ticks > before and not screen._dirty_widgets)
            # Textual resumed the paced timer, and it called the update that painted.
            assert str(screen.query_one("#n", Static).render()) == "2"

    asyncio.run(go())


# ---- partial updates ------------------------------------------------------------------

def test_chops_update_is_there_as_the_hook_expects():
    cls = _compositor.ChopsUpdate
    assert signature_of(cls.render_segments) == ["self", "console"]
    assert signature_of(cls.__init__) == ["self", "chops", "spans", "chop_ends"]
    # Textual's display writes an update through render_segments (headless or not, the
    # hook is only worth anything if this is what reaches the terminal).
    assert ".render_segments(console)" in inspect.getsource(App._display)


def test_a_small_change_reaches_the_terminal_as_a_chops_update_rendered_by_the_hook(
        monkeypatch):
    from rich.console import Console

    assert install() is None
    shown: list = []
    real = App._display

    def spy(self, screen, renderable):
        shown.append(renderable)
        return real(self, screen, renderable)

    monkeypatch.setattr(App, "_display", spy)

    async def go():
        app = _Bump()
        async with app.run_test() as pilot:
            await pilot.pause()
            shown.clear()
            await pilot.press("x")
            await until(pilot, lambda: any(isinstance(r, _compositor.ChopsUpdate)
                                           for r in shown))

    asyncio.run(go())
    chops = [r for r in shown if isinstance(r, _compositor.ChopsUpdate)]
    assert chops, shown
    assert type(chops[-1]).render_segments is render_segments
    out = chops[-1].render_segments(Console(force_terminal=True, color_system="truecolor",
                                            width=80))
    assert "1" in out and installed.partial_updates


def test_an_app_on_a_textual_outside_the_range_says_so_and_keys_still_work(
        monkeypatch, rock):
    """The fallback: nothing hooked (a fresh state, as in a new process), one line in
    the status at start, keys through Textual's own path."""
    import textual

    from tests.tui.conftest import make_app

    monkeypatch.setattr(textual_hooks, "installed", textual_hooks._State())
    monkeypatch.setattr(textual, "__version__", "9.0.0")
    app = make_app(*rock)

    async def go():
        async with app.run_test(size=(120, 40)) as pilot:
            await pilot.pause()
            status = app.message
            await pilot.press("l", "l")
            await pilot.pause()
            return status, app.grid.step

    status, step = asyncio.run(go())
    assert "Textual 9.0.0 is outside textual~=8.2" in status
    assert step == 2
    assert not textual_hooks.installed.keys_in_order
