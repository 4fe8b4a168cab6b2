"""The app's side of recovery (drumtutor/core/edit/recovery.py): autosave after a few idle seconds of
unsaved edits, on SIGHUP / SIGTERM (a dropped SSH link, a shutdown) and when the app ends
by a crash; the offer to restore at the next start; the warning when another instance has
the same file open. The app calls ``start`` (on mount) and ``stop`` (on unmount), and sets its
``quitting_without_saving`` when the user chose to quit without saving (the recovery file
goes too)."""
from __future__ import annotations

import asyncio
import os
import signal
import threading
import time
from pathlib import Path
from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Label, Static

from drumtutor.core.edit import recovery

IDLE_S = 3.0        # autosave this long after the last edit
# A recovery file is offered when the process that wrote it has ended (the crash, the
# dropped link). Tests that play both runs in one process set this.
OFFER_OWN = False
TICK_S = 0.5
SIGNALS = (signal.SIGHUP, signal.SIGTERM)
EXIT_GRACE_S = 5.0  # after a signal, the process ends even if the terminal is gone


def document_key(doc) -> str:
    if doc.song_path is not None:
        return recovery.key_for(doc.song_path)
    if doc.kit.path is not None:
        return "kit-" + recovery.key_for(doc.kit.path)
    return "untitled"


class DiffScreen(ModalScreen[None]):
    """The recovered edits against the files on disk; Escape or q goes back."""

    DEFAULT_CSS = """
    DiffScreen { align: center middle; }
    DiffScreen > VerticalScroll { width: 90%; height: 80%; border: round $accent;
                                  background: $surface; padding: 0 1; }
    """
    BINDINGS: ClassVar[list] = [Binding("escape", "close", "back"), Binding("q", "close", "back")]

    def __init__(self, text: str) -> None:
        super().__init__()
        self.text = text

    def compose(self) -> ComposeResult:
        with VerticalScroll():
            yield Label("recovered edits (Escape: back)")
            yield Static(self.text, markup=False)

    def action_close(self) -> None:
        self.dismiss(None)


class RecoveryGuard:
    def __init__(self, app) -> None:
        self.app = app
        self.key = document_key(app.doc)
        self._seen_revision = app.doc.revision
        self._last_edit = time.monotonic()
        self._written_revision: int | None = None
        self._signals: list[int] = []
        self.signalled: int | None = None
        self.offered: recovery.Recovered | None = None

    # ---- start / stop -------------------------------------------------------------------
    def start(self) -> None:
        from drumtutor.core.base.atomic import clean_stale_temps

        # Temp files of saves killed midway (this or an earlier run) go at the next start.
        for p in {self.app.doc.song_path, self.app.doc.kit.path} - {None}:
            clean_stale_temps(Path(p).parent)
        other = recovery.lock(self.key)
        if other is not None:
            self.app.status(f"another drumtutor (pid {other}) has this file open: saves of "
                            "the two overwrite each other", error=True)
        else:
            rec = recovery.find(self.key)
            if rec is not None and (OFFER_OWN or rec.pid != os.getpid()):
                self.offer(rec)
        self.app.set_interval(TICK_S, self.tick)
        try:
            loop = asyncio.get_running_loop()
            for sig in SIGNALS:
                loop.add_signal_handler(sig, self.on_signal, sig)
                self._signals.append(sig)
        except (RuntimeError, NotImplementedError, ValueError):
            pass  # not the main thread: no signal handlers (autosave still runs)

    def stop(self) -> None:
        """On the way out: a crash or a signal keeps the unsaved edits in the recovery
        file; any other end (the user quit, with the question for unsaved edits, or there
        was nothing unsaved) removes it."""
        try:
            loop = asyncio.get_running_loop()
            for sig in self._signals:
                loop.remove_signal_handler(sig)
        except RuntimeError:
            pass
        self._signals = []
        on_purpose = getattr(self.app, "quitting_without_saving", False)
        if self.app.doc.dirty and not on_purpose:
            self.write()  # a crash, a signal, an end the user did not choose
        else:
            recovery.discard(self.key)
        recovery.unlock(self.key)

    # ---- autosave -----------------------------------------------------------------------
    def tick(self) -> None:
        doc = self.app.doc
        key = document_key(doc)
        if key != self.key:  # saved under a new name: the recovery follows the file
            recovery.discard(self.key)
            recovery.unlock(self.key)
            self.key = key
            recovery.lock(key)
            self._written_revision = None
        if doc.revision != self._seen_revision:
            self._seen_revision = doc.revision
            self._last_edit = time.monotonic()
        if not doc.dirty:
            if self._written_revision is not None:
                recovery.discard(self.key)
                self._written_revision = None
            return
        if (doc.revision != self._written_revision
                and time.monotonic() - self._last_edit >= IDLE_S):
            self.write()

    def write(self) -> Path | None:
        doc = self.app.doc
        try:
            kit, song = doc.snapshot()
            path = recovery.write(self.key, kit, song, doc.song_path)
        except Exception as exc:  # noqa: BLE001 - autosave must never end the app
            try:
                self.app.status(f"autosave failed: {exc}", error=True)
            except Exception:  # noqa: BLE001, S110 - the app may be shutting down
                pass
            return None
        self._written_revision = doc.revision
        return path

    def on_signal(self, sig: int) -> None:
        """SIGHUP: unsaved edits go to the recovery file, then the app ends (the terminal
        is gone). SIGTERM: the same file first, then the app's own handling (it asks, as
        ctrl+q does; the SIGKILL that may follow loses nothing)."""
        self.signalled = sig
        if self.app.doc.dirty:
            self.write()
        own = getattr(self.app, "_terminated", None)
        if sig == signal.SIGTERM and own is not None:
            own()
            return
        if not self.app.is_headless:
            # A dropped link leaves no terminal to restore: do not wait on it forever.
            t = threading.Timer(EXIT_GRACE_S, os._exit, (128 + sig,))
            t.daemon = True
            t.start()
        self.app.exit(return_code=128 + sig)

    # ---- restore ------------------------------------------------------------------------
    def offer(self, rec: recovery.Recovered) -> None:
        from drumtutor.tui.prompts import ChoiceScreen

        self.offered = rec
        when = time.strftime("%H:%M:%S", time.localtime(rec.saved_at))
        options = [("restore", f"restore the unsaved edits (autosaved {when})"),
                   ("diff", "show the differences first"),
                   ("discard", "discard them: open the file as it is on disk")]

        def chosen(choice: str | None) -> None:
            if choice == "diff":
                self.app.push_screen(DiffScreen(rec.diff()), lambda _=None: self.offer(rec))
            elif choice == "restore":
                self.restore(rec)
            elif choice == "discard":
                recovery.discard(self.key)
                self.app.status("discarded the recovered edits")
            else:  # Escape: decide later; the file stays for the next start
                self.app.status(f"recovered edits kept in {rec.file} (offered again next "
                                "start)")

        self.app.push_screen(ChoiceScreen("unsaved edits of this file were recovered:",
                                          options), chosen)

    def restore(self, rec: recovery.Recovered) -> None:
        try:
            kit, song = rec.restore()
        except Exception as exc:  # noqa: BLE001 - a damaged file must not end the app
            self.app.status(str(exc), error=True)
            return
        doc = self.app.doc
        with doc.lock:
            doc.kit, doc.song = kit, song
            doc.revision += 1  # dirty: the restored edits are not saved yet
        self.app.changed()
        self.app.status("restored the unsaved edits (ctrl+s saves them)")
