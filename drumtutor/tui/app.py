"""The drumtutor app: the song editor (tracker grid) and the kit editor (part tree),
switched instantly, sharing one 3D view, with the transport.

Everything the user edits goes through ``Document.apply``; what is derived from the model
(the sticking, the drummer's performance, the transport's events) is recomputed on a
worker thread after each edit, and the 3D view renders on its own thread.
"""
from __future__ import annotations

import asyncio
import math
import signal
import time
from pathlib import Path
from typing import ClassVar

from rich.style import Style
from rich.text import Text
from textual import events
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.message import Message
from textual.widgets import ContentSwitcher, Footer, Static

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.edit.document import Command, Document
from drumtutor.core.kit.files import kit_to_toml
from drumtutor.core.kit.model import ROOT_ID
from drumtutor.core.motion.pose import ScenePose
from drumtutor.core.song.model import TICKS_PER_STEP
from drumtutor.core.timeline.tempomap import TempoMap
from drumtutor.tui import quiet_gc, textual_hooks
from drumtutor.tui.derive import Deriver, Job
from drumtutor.tui.files import Files, QuitScreen, is_template
from drumtutor.tui.keys import SONG_KEYS, KeysInOrder
from drumtutor.tui.kit_editor import KitEditor, KitTree
from drumtutor.tui.practice import Practice
from drumtutor.tui.song_grid import SongGrid
from drumtutor.tui.view_pane import ViewPane

PLAY_FPS = 24
NARROW_BELOW = 100  # columns: below this the view is toggled in, not beside the editor
SHORT_BELOW = 36  # rows: below this the key list lives only in the ? screen
CAMERAS = ("front", "drummer", "left", "right", "top")
# The view that shows both hands and the kit best (the README's picture).
DEFAULT_ORBIT = (math.radians(-35.0), math.radians(20.0))
DEFAULT_ZOOM = 0.85
ORBIT_STEP = math.radians(10.0)
ZOOM_STEP = 1.15


class Derived(Message):
    def __init__(self, what: str, revision: int, value) -> None:
        super().__init__()
        self.what = what  # "sticking" | "performance" | "seating" | "error"
        self.revision = revision
        self.value = value


class DrumtutorApp(App):
    TITLE = "drumtutor"
    CSS = """
    #header { height: 1; background: $primary-background; color: $text; padding: 0 1; }
    #main { height: 1fr; }
    #editors { width: 72; min-width: 56; }
    #editors.wide { width: 1fr; }
    #song-editor { height: 1fr; overflow: auto auto; }
    .keys { color: $text-muted; padding: 1 1 0 1; width: auto; }
    /* Small terminals: the editor takes the width, the view is toggled in (V) instead of
       squeezed beside it; the key list moves to the ? screen. */
    .narrow #editors { width: 1fr; min-width: 0; }
    .narrow ViewPane { display: none; }
    .narrow.show-view #editors { display: none; }
    .narrow.show-view ViewPane { display: block; width: 1fr; border-left: none; }
    .no-view ViewPane, .narrow.show-view.no-view ViewPane { display: none; }
    .short .keys { display: none; }
    #status { height: 1; padding: 0 1; background: $panel; }
    #status.error { color: $error; text-style: bold; }
    ViewPane { border-left: solid $panel; }
    """
    BINDINGS: ClassVar[list] = [
        Binding("f1", "mode('song')", "song", priority=True),
        Binding("f2", "mode('kit')", "kit", priority=True),
        Binding("tab", "toggle_mode", "switch", show=False, priority=True),
        Binding("u,ctrl+z", "undo", "undo"),
        Binding("ctrl+r,ctrl+y", "redo", "redo"),
        Binding("ctrl+s", "save", "save", priority=True),
        Binding("f12", "save_as", "save as", priority=True),
        Binding("ctrl+n", "new_song", "new song", show=False, priority=True),
        Binding("ctrl+o", "open", "open", show=False, priority=True),
        Binding("f5", "play", "play/stop", priority=True),
        Binding("f6", "loop", "loop block", priority=True),
        Binding("f9", "loop_range", "loop blocks", priority=True),
        Binding("f3", "metronome", "click", priority=True),
        Binding("f4", "count_in", "count-in", priority=True),
        Binding("question_mark", "help", "keys"),
        Binding("V", "toggle_view", "view", show=False),
        Binding("G", "graphics", "graphics", show=False),
        Binding("ctrl+q", "quit_app", "quit", priority=True),
        Binding("v", "camera", "camera", show=False),
        Binding("ctrl+left", f"orbit({-ORBIT_STEP}, 0)", "orbit", show=False),
        Binding("ctrl+right", f"orbit({ORBIT_STEP}, 0)", "orbit", show=False),
        Binding("ctrl+up", f"orbit(0, {ORBIT_STEP})", "orbit", show=False),
        Binding("ctrl+down", f"orbit(0, {-ORBIT_STEP})", "orbit", show=False),
        Binding("f7", f"zoom({1 / ZOOM_STEP})", "zoom out", show=False),
        Binding("f8", f"zoom({ZOOM_STEP})", "zoom in", show=False),
    ]

    def __init__(self, doc: Document, transport=None, graphics="halfblock",
                 notices: list[str] | None = None, figure=None) -> None:
        super().__init__()
        self.doc = doc
        self.figure = figure  # drumtutor.core.motion.figure.Figure (--drummer), None: the default
        self.transport = transport
        # The view's protocol: a name, or what detection chose (with the cell's pixels);
        # view_options: max_fps, low_bandwidth (the command line's --max-fps, --low-bandwidth).
        self.graphics_setup = graphics if not isinstance(graphics, str) else None
        self.graphics = graphics if isinstance(graphics, str) else graphics.mode
        self.view_options: dict = {}
        self.files = Files(self)
        self.practice = Practice(self)
        self.recovery = None  # drumtutor/tui/recovery.py
        self.quitting_without_saving = False
        self.mode = "song"
        self.message = ""
        self.strokes: list = []
        self.sticking_revision = -1
        self.performance = None
        self.performance_revision = -1
        self.seating = None  # drumtutor.core.motion.seat_advice.SeatAdvice of the kit, once known
        self._notices = list(notices or [])
        # Textual's private hooks (drumtutor/tui/textual_hooks.py): keys in order, paced
        # and cropped screen updates; a Textual outside the tested range is used as it is.
        outside = textual_hooks.install()
        if outside:
            self._notices.append(outside)
        self.key_order = KeysInOrder(self)
        self._kit_key = kit_to_toml(doc.kit)

        self._selected_part = ROOT_ID
        self._play_step: tuple[int, int] | None = None
        self.deriver: Deriver | None = None
        self._preparing: tuple[float, str] | None = None  # (since, status before) while loading
        self._preparing_line = ""
        self.camera = CAMERAS[0]
        self._orbit = list(DEFAULT_ORBIT)
        self._zoom = DEFAULT_ZOOM

    # ---- layout -------------------------------------------------------------------------
    def compose(self) -> ComposeResult:
        yield Static(id="header")
        with Horizontal(id="main"):
            with (Vertical(id="editors", classes="" if self.graphics != "none" else "wide"),
                  ContentSwitcher(initial="song-editor")):
                with Vertical(id="song-editor"):
                    yield SongGrid(id="grid")
                    yield Static(SONG_KEYS, classes="keys")
                yield KitEditor(id="kit-editor")
            if self.graphics != "none":
                yield ViewPane(self._pose_at, id="view", figure=self.figure,
                               graphics=self.graphics_setup or self.graphics,
                               **self.view_options)
        yield Static(id="status")
        yield Footer()

    @property
    def main_screen(self):
        """The screen of the editors (prompts and the help open above it)."""
        return self.screen_stack[0] if self.screen_stack else self.screen

    @property
    def alive(self) -> bool:
        """Still showing the editors (a message may arrive while the app shuts down)."""
        return self.is_running and bool(self.screen_stack) and bool(
            self.main_screen.query(SongGrid))

    @property
    def grid(self) -> SongGrid:
        return self.main_screen.query_one(SongGrid)

    @property
    def kit_editor(self) -> KitEditor:
        return self.main_screen.query_one(KitEditor)

    @property
    def view(self) -> ViewPane | None:
        if not self.screen_stack:  # shutting down: the pane found while it was shown
            return getattr(self, "_view_ref", None)
        found = self.main_screen.query(ViewPane)
        self._view_ref = found.first() if found else None
        return self._view_ref

    def on_mount(self) -> None:
        self.kit_editor.rebuild()
        self.grid.focus()
        want_view = self.view is not None
        from drumtutor.core.motion.worker import MotionWorker

        self.deriver = Deriver(self._post("sticking"),
                               self._post("performance") if want_view else None,
                               self._post("error"), after=self._update_transport,
                               figure=self.figure, worker=MotionWorker(self.figure),
                               on_seating=self._post("seating"))
        self._derive()
        if want_view:
            self.call_after_refresh(self._start_view)
        self.set_interval(1 / PLAY_FPS, self._tick)
        try:
            asyncio.get_running_loop().add_signal_handler(signal.SIGTERM, self._terminated)
        except (NotImplementedError, RuntimeError, ValueError):
            pass  # not the main thread (some test runners): SIGTERM keeps its default
        self.refresh_header()
        self._fit(self.size.width, self.size.height)
        self.status("; ".join(self._notices) if self._notices else
                    "? lists every key · F1 song · F2 kit · Space strikes a cell · F5 plays")
        # Autosave, restore offer, SIGHUP, and a recovery written before SIGTERM's question.
        from drumtutor.tui.recovery import RecoveryGuard

        self.recovery = RecoveryGuard(self)
        self.recovery.start()
        if not want_view:  # no performance to wait for (on_derived freezes after it)
            self.set_timer(2.0, quiet_gc.freeze_startup_objects)
        if want_view:
            self._preparing = (time.monotonic(), self.message)
            self._preparing_timer = self.set_interval(0.5, self._show_preparing)
            self._show_preparing()

    def _show_preparing(self) -> None:
        """A progress line until the drummer's first performance is ready (on a first
        start numba compiles the motion kernels, ~10 s); the grid works meanwhile."""
        if self._preparing is None or len(self.screen_stack) > 1:
            return  # done, or a prompt is open (the status line is under it)
        started, before = self._preparing
        if self.performance is not None or self.message not in (before, self._preparing_line):
            self._preparing = None  # ready, or another message took the line
            self._preparing_timer.stop()
            if self.performance is not None and self.message == self._preparing_line:
                self.status(before)
            return
        # First on the line, which is cut to the terminal's width.
        self._preparing_line = (f"preparing the drummer {time.monotonic() - started:.0f} s… · "
                                f"{before}")
        self.status(self._preparing_line)

    def _start_view(self) -> None:
        view = self.view
        if view is not None:
            view.start(self.doc.kit)
            view.worker.use_camera(self.camera)
            self._apply_camera()
            self._request_frame()

    def _apply_camera(self) -> None:
        """The user's orbit and zoom, again after a new kit (which resets the camera)."""
        view = self.view
        if view is not None and view.worker is not None:
            yaw, pitch = self._orbit
            zoom = self._zoom
            view.worker.do(lambda vp: (vp.orbit(yaw, pitch), vp.zoom(zoom)))

    def action_camera(self) -> None:
        self.camera = CAMERAS[(CAMERAS.index(self.camera) + 1) % len(CAMERAS)]
        self._orbit, self._zoom = [0.0, 0.0], 1.0
        view = self.view
        if view is not None and view.worker is not None:
            view.worker.use_camera(self.camera)
        self.status(f"camera: {self.camera}")

    def action_orbit(self, d_yaw: float, d_pitch: float) -> None:
        self._orbit[0] += d_yaw
        self._orbit[1] += d_pitch
        view = self.view
        if view is not None and view.worker is not None:
            view.worker.orbit(d_yaw, d_pitch)

    def action_zoom(self, factor: float) -> None:
        self._zoom *= factor
        view = self.view
        if view is not None and view.worker is not None:
            view.worker.zoom(factor)

    def on_unmount(self) -> None:
        if self.recovery is not None:
            self.recovery.stop()
        try:
            asyncio.get_running_loop().remove_signal_handler(signal.SIGTERM)
        except (NotImplementedError, RuntimeError, ValueError):
            pass
        if self.deriver is not None:
            self.deriver.stop()
        if self.view is not None:
            self.view.stop()
        if self.transport is not None:
            self.transport.stop()

    # ---- keys --------------------------------------------------------------------------
    async def on_event(self, event: events.Event) -> None:
        """Keys and pastes from the terminal are handled one at a time, in the order they
        were typed (drumtutor/tui/keys.py); everything else as Textual does."""
        if (textual_hooks.installed.keys_in_order and not event.is_forwarded
                and isinstance(event, (events.Key, events.Paste))):
            await self.key_order.arrived(event)
            return
        await super().on_event(event)

    # ---- messages and status ------------------------------------------------------------
    def status(self, message: str, error: bool = False) -> None:
        self.message = message
        line = self.main_screen.query_one("#status", Static)
        line.set_class(error, "error")
        # One line, cut to the width: no layout pass for it (one would cost every key).
        line.update(Text(message.splitlines()[0] if message else "", no_wrap=True,
                         overflow="ellipsis"), layout=False)
        if error:
            self.bell()

    def _block_tempo_meter(self) -> str:
        """The cursor's block's tempo and meter (a block may have its own: then "block N"
        says whose they are)."""
        song = self.doc.song
        i = min(max(self.grid.block, 0), len(song.blocks) - 1)
        self._header_block = self.grid.block  # a cursor move to another block redraws it
        text = f"{song.tempo_of(i):g} BPM {song.meter_of(i)}"
        b = song.blocks[i]
        return text + (f" (block {i + 1})" if b.meter is not None or b.tempo is not None else "")

    def refresh_header(self) -> None:
        """One line, most important first; a long title is elided so the rest stays."""
        song, kit = self.doc.song, self.doc.kit
        if self.doc.song_path is not None:
            name = Path(self.doc.song_path).name
            if is_template(self.doc.song_path):
                name += " (template)"
            elif not Path(self.doc.song_path).exists():
                name += " (new)"
        else:
            name = "(not saved yet)"
        parts = [
            ("● modified" if self.doc.dirty else "", Style(color="#ff8787", bold=True)),
            (self._block_tempo_meter(), Style()),
            (self.practice.header_text(), Style(color="#5fff5f", bold=True)),
            ("song editor" if self.mode == "song" else "kit editor", Style(color="#87d7ff")),
            (f"kit: {kit.name}", Style()),
            (name, Style(color="#8a8a8a")),
        ]
        parts = [(p, st) for p, st in parts if p]
        width = max(20, (self.size.width or 120) - 2)
        # The least important parts go first (file, kit, editor), never the unsaved mark,
        # the tempo or what plays; the title gets what is left, at least 8 characters.
        droppable = [name, f"kit: {kit.name}",
                     "song editor" if self.mode == "song" else "kit editor"]
        while sum(len(p) + 3 for p, _ in parts) + 14 > width and droppable:
            gone = droppable.pop(0)
            parts = [(p, st) for p, st in parts if p != gone]
        room = width - sum(len(p) + 3 for p, _ in parts) - 2
        title = song.title if len(song.title) <= max(room, 8) else (
            song.title[: max(room, 8) - 1] + "…")
        t = Text(no_wrap=True, overflow="ellipsis")
        t.append(f"♪ {title}", Style(bold=True, color="#ffd75f"))
        for p, st in parts:
            t.append(" │ ", Style(color="#585858"))
            t.append(p, st)
        self.main_screen.query_one("#header", Static).update(t, layout=False)  # one line

    def on_resize(self, event) -> None:
        self._fit(event.size.width, event.size.height)
        self.refresh_header()

    def _fit(self, width: int, height: int) -> None:
        self.set_class(width < NARROW_BELOW, "narrow")
        self.set_class(height < SHORT_BELOW, "short")

    def action_toggle_view(self) -> None:
        """In a narrow terminal: the 3D view instead of the editor, and back."""
        if self.view is None or self.graphics == "none":
            self.status("no 3D view (--graphics none)", error=True)
            return
        if not self.has_class("narrow"):
            self.status("the view is beside the editor (V swaps them in a narrow terminal)")
            return
        self.toggle_class("show-view")
        showing = self.has_class("show-view")
        self.status("the 3D view (V: back to the editor)" if showing else "the editor")
        if not showing:  # hidden, the editor lost the focus: its keys go to it again
            self.call_after_refresh(self._focus_editor)
        self._request_frame()

    def action_graphics(self) -> None:
        """G: the view's next protocol of those the terminal offers (drumtutor/tui/graphics_modes)."""
        from drumtutor.tui.graphics_modes import NAMES, cycle, next_mode

        mode = next_mode(self.graphics_setup, self.graphics)
        self.set_graphics(mode)
        others = " → ".join(NAMES[m] for m in cycle(self.graphics_setup, mode))
        self.status(f"view: {NAMES[mode]} (G cycles: {others})")

    def set_graphics(self, mode: str) -> None:
        """Switch the view's protocol while running; ``none`` hides the view (a kitty
        image deleted first) and gives the editors the width; from ``none`` it comes
        back (made now if the app started without one)."""
        if mode == self.graphics:
            return
        view = self.view
        editors = self.main_screen.query_one("#editors")
        self.graphics = mode
        if mode == "none":
            if view is not None:
                view.hide()
            self.remove_class("show-view")
            self.add_class("no-view")
            editors.add_class("wide")
            return
        self.remove_class("no-view")
        editors.remove_class("wide")
        if view is not None:
            view.show(mode)
            self.call_after_refresh(self._request_frame)
            return
        from dataclasses import replace

        from drumtutor.core.render.encode.detect import Graphics

        setup = replace(self.graphics_setup or Graphics(mode), mode=mode)
        self.main_screen.query_one("#main").mount(ViewPane(
            self._pose_at, id="view", figure=self.figure, graphics=setup,
            **self.view_options))
        if self.deriver is not None and self.deriver.on_performance is None:
            self.deriver.on_performance = self._post("performance")  # the drummer's motion
            self._derive()
        self.call_after_refresh(self._start_view)

    # ---- editing ------------------------------------------------------------------------
    def apply(self, cmd: Command) -> bool:
        """Runs an edit; a refusal shows its reason (with the bell) and changes nothing."""
        try:
            result = self.doc.apply(cmd)
        except DrumtutorError as exc:
            self.status(str(exc), error=True)
            return False
        self.status(str(result) or cmd.label)
        self.changed()
        return True

    def changed(self) -> None:
        """After any change of the model (an edit, undo, redo)."""
        key = kit_to_toml(self.doc.kit)
        kit_changed = key != self._kit_key
        self._kit_key = key
        if kit_changed:
            self.kit_editor.rebuild()
            self.performance = None  # it belongs to the old kit
            view = self.view
            if view is not None and view.worker is not None:
                view.worker.set_kit(view.drawn_kit(self.doc.kit))
                self._apply_camera()
        self.grid.follow_rows()
        self.grid.redraw()
        self.refresh_header()
        self._derive()
        self._request_frame()

    def _derive(self) -> None:
        if self.deriver is None:
            return
        doc = self.doc

        def job() -> Job:
            # On the derive thread, once a burst of edits is over: one copy a burst, not
            # one a key on the UI thread; the lock keeps the revision and the copy one.
            with doc.lock:
                kit, song = doc.snapshot()
                return Job(doc.revision, kit, song)

        self.deriver.submit(job)

    def _post(self, what: str):
        def send(revision: int, value) -> None:
            self.post_message(Derived(what, revision, value))

        return send

    def _update_transport(self, job: Job) -> None:
        """On the derive thread: new events for the transport, at the song's tempo."""
        tr = self.transport
        if tr is None:
            return
        tr.set_song(job.kit, job.song)
        tempo = self.practice.tempo_for(job.song.tempo)
        if tr.tempo != tempo:
            tr.set_tempo(tempo)

    def on_derived(self, message: Derived) -> None:
        if not self.alive:
            return
        if message.what == "error":
            self.status(f"could not derive the sticking: {message.value}", error=True)
            return
        if message.what == "seating":
            # Where the drummer's legs cannot clear this kit: what collides, what to change
            # (once for each kit geometry; a kit that seats clear says nothing).
            self.seating = message.value
            if not message.value.clear:
                self.status(message.value.status(), error=True)
            return
        if message.revision < max(self.sticking_revision, self.performance_revision):
            return  # an older result arriving late
        if message.what == "sticking":
            self.strokes = message.value
            self.sticking_revision = message.revision
            self.grid.set_sticking(message.value, message.revision)
        else:
            self.performance = message.value
            self.performance_revision = message.revision
            # The drummer's own limbs (planned knowing what each arm reaches) are the
            # sticking to show, so the row under the grid and the 3D view agree.
            self.strokes = message.value.strokes
            self.sticking_revision = message.revision
            self.grid.set_sticking(self.strokes, message.revision)
            self._request_frame()
            self._show_preparing()
            # Set up: what lives from now on leaves the full collections (drumtutor/tui/quiet_gc.py),
            # after the first frame had its turn (once: later performances need no timer).
            if not quiet_gc.frozen():
                self.set_timer(0.5, quiet_gc.freeze_startup_objects)

    def action_undo(self) -> None:
        label = self.doc.undo()
        if label is None:
            self.status("nothing to undo", error=True)
            return
        self.status(f"undid: {label}")
        self.changed()

    def action_redo(self) -> None:
        label = self.doc.redo()
        if label is None:
            self.status("nothing to redo", error=True)
            return
        self.status(f"redid: {label}")
        self.changed()

    # ---- files (drumtutor/tui/files.py) -----------------------------------------------------------
    def action_save(self) -> None:
        self.files.save()

    def action_save_as(self) -> None:
        self.files.save_as()

    def action_new_song(self) -> None:
        self.files.new_song()

    def action_open(self) -> None:
        self.files.open()

    def after_reset(self, message: str) -> None:
        """Another song (new or opened) in the document: everything follows it."""
        grid = self.grid
        grid.block = grid.step = 0
        if self.transport is not None and self.transport.playing:
            self.transport.stop()
        self.changed()
        self.status(message)

    def kit_saved(self) -> None:
        """The kit was written to a file: same parts, a new path (no edit to redo)."""
        self._kit_key = kit_to_toml(self.doc.kit)
        self.kit_editor.rebuild()

    async def action_quit(self) -> None:
        """The command palette's Quit (and Textual's own ctrl+q) ask like ours."""
        self.action_quit_app()

    def action_quit_app(self) -> None:
        """Quit; with unsaved edits, ask first (ctrl+q again: quit without saving)."""
        if isinstance(self.screen, QuitScreen):
            self.quitting_without_saving = True  # asked twice: the recovery goes too
            self.exit()
            return
        if len(self.screen_stack) > 1:
            self.pop_screen()  # an open prompt is dropped: its edit was not made yet
        self.files.quit()

    def _terminated(self) -> None:
        """SIGTERM: quit at once when everything is saved, else ask as ctrl+q does."""
        if isinstance(self.screen, QuitScreen):
            return
        if len(self.screen_stack) > 1 and self.doc.dirty:
            self.pop_screen()
        self.files.quit("asked to stop (SIGTERM): " if self.doc.dirty else "")

    def get_system_commands(self, screen):
        from textual.app import SystemCommand

        mine = {
            "Quit": ("Quit drumtutor (asks when there are unsaved edits)", self.action_quit_app),
            "Keys": ("Every key of the app (also ?)", self.action_help),
        }
        for cmd in super().get_system_commands(screen):
            if cmd.title in mine:
                help_text, callback = mine.pop(cmd.title)
                yield SystemCommand(cmd.title, help_text, callback)
            else:
                yield cmd
        for title, help_text, callback in (
            ("New song", "A new song on this kit (ctrl+n)", self.action_new_song),
            ("Open", "Open a song or a kit file (ctrl+o)", self.action_open),
            ("Save", "Save the song (ctrl+s)", self.action_save),
            ("Save as", "Save the song under a new name (F12)", self.action_save_as),
            ("New kit", "An empty kit for this song", self.files.new_kit),
            ("Open kit", "Load another kit for this song", self.files.open_kit),
            ("Save kit as", "Save the kit as a file of its own", self.files.save_kit_as),
        ):
            yield SystemCommand(title, help_text, callback)

    def action_help(self) -> None:
        from drumtutor.tui.help import HelpScreen

        if not isinstance(self.screen, HelpScreen):
            self.push_screen(HelpScreen())

    # ---- modes --------------------------------------------------------------------------
    def _focus_editor(self) -> None:
        """The keys to the mode's editor: the grid, or the kit's tree."""
        if self.mode == "song":
            self.grid.focus()
        else:
            self.main_screen.query_one(KitTree).focus()

    def action_mode(self, mode: str) -> None:
        if len(self.screen_stack) > 1:
            return  # a prompt is open: answer it first
        self.mode = mode
        self.main_screen.query_one(ContentSwitcher).current = "song-editor" if mode == "song" else "kit-editor"
        self._focus_editor()
        view = self.view
        if view is not None and view.worker is not None:
            view.worker.show_markers(mode == "kit")
            view.worker.select(self._selected_part if mode == "kit" and
                               self._selected_part != ROOT_ID else None)
        self.refresh_header()
        self._request_frame()

    def action_toggle_mode(self) -> None:
        from drumtutor.tui.prompts import PathScreen

        if isinstance(self.screen, PathScreen):
            self.screen.complete()  # Tab in a file prompt completes the path
            return
        self.action_mode("kit" if self.mode == "song" else "song")

    def part_selected(self, part_id: str) -> None:
        self._selected_part = part_id
        view = self.view
        if view is not None and view.worker is not None and self.mode == "kit":
            view.worker.select(part_id if part_id != ROOT_ID else None)

    def cursor_moved(self) -> None:
        self._request_frame()
        if self.grid.block != getattr(self, "_header_block", None):
            self.refresh_header()  # the header shows the block's meter and tempo

    # ---- transport ----------------------------------------------------------------------
    def action_play(self) -> None:
        self.practice.play_stop()

    def action_loop(self) -> None:
        self.practice.loop_block()

    def action_loop_range(self) -> None:
        self.practice.loop_prompt()

    def action_metronome(self) -> None:
        self.practice.toggle_metronome()

    def action_count_in(self) -> None:
        self.practice.toggle_count_in()

    def action_speed(self) -> None:
        self.practice.cycle_speed()

    def action_trainer(self) -> None:
        self.practice.trainer_prompt()

    def cursor_practice_seconds(self) -> float:
        """The cursor's place in the transport's time (at the practice tempo)."""
        song = self.doc.song
        grid = self.grid
        tempo = self.transport.tempo if self.transport is not None else song.tempo
        return TempoMap.of_song(song, tempo).seconds(
            (song.block_start_step(grid.block) + grid.step) * TICKS_PER_STEP)

    def play_position(self) -> tuple[int, int] | None:
        """(block, step) heard now, or None when stopped."""
        tr = self.transport
        if tr is None or not tr.playing:
            return None
        song = self.doc.song
        step = int(tr.position_ticks() / TICKS_PER_STEP + 1e-9)
        span = tr.loop_span
        if step < 0 or (span is not None and step < song.block_start_step(span[0])):
            return None  # counting in (before the song's or the loop's first step)
        for i, b in enumerate(song.blocks):
            if step < b.length:
                return i, step
            step -= b.length
        return None

    def _tick(self) -> None:
        if not self.alive:
            return  # shutting down: the widgets are gone
        at = self.play_position()
        if at != self._play_step:
            was_playing = self._play_step is not None
            self._play_step = at
            self.grid.set_play_at(at)  # repaints the playhead's columns only
            if was_playing != (at is not None):
                self.refresh_header()
        if at is not None:
            self._request_frame()
        self.practice.tick()

    # ---- the view -----------------------------------------------------------------------
    def view_time(self) -> float:
        tr = self.transport
        if tr is not None and tr.playing:
            # The drummer's performance is built at the song's tempo; the transport may
            # play slower (practice speed, trainer): the place in ticks is the same.
            return max(0.0, TempoMap.of_song(self.doc.song).seconds(tr.position_ticks()))
        return self.grid.cursor_seconds()

    def _request_frame(self) -> None:
        view = self.view
        if view is not None:
            view.request(self.view_time())

    def _pose_at(self, t: float) -> ScenePose:
        """On the render thread: the drummer in the song editor, the kit alone in the kit
        editor (and until the performance for this kit is ready)."""
        perf = self.performance
        if self.mode == "kit" or perf is None:
            return ScenePose(t, show_drummer=False)
        return perf.scene_pose(t)

