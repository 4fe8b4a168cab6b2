"""Files in the app: a new song, open, save, save as, and the same for kits; quitting with
unsaved work.

The rules (a user's file is never replaced, moved or created without their say):
- a save that would replace a file other than the document's own asks first;
- a missing folder is created only when the user says so;
- the shipped demo songs and kits (the checkout's ``songs/`` and ``kits/``) open as
  templates: saving one asks for a new name, and nothing is ever written into those
  folders;
- every message names the files actually written;
- every way out (ctrl+q, the command palette's Quit, SIGTERM) asks when there are unsaved
  edits.

The questions are modal screens answered later, so each flow is a chain of callbacks.
"""
from __future__ import annotations

import copy
import os
import re
from collections.abc import Callable
from pathlib import Path

from drumtutor.core.base import paths
from drumtutor.core.base.atomic import ReadOnlyTarget
from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.edit.document import ReplaceKit, SetTitle
from drumtutor.core.edit.loading import empty_song, file_kind, open_song_or_kit
from drumtutor.core.kit.files import KitFileError, load_kit, load_kit_report, save_kit
from drumtutor.core.kit.model import Kit, Part, sounds_dir_for
from drumtutor.core.song.files import OutsideKit, save_song
from drumtutor.tui.guard import ask_outside, load_error
from drumtutor.tui.prompts import ChoiceScreen, ConfirmScreen, PathScreen

Then = Callable[[], None] | None
NEW_TITLE = "new song"  # drumtutor.core.edit.loading.empty_song's title


def shipped_folders() -> tuple[Path, ...]:
    return tuple(p.resolve() for p in (paths.SONGS_DIR, paths.KITS_DIR))


def is_template(path: str | Path | None) -> bool:
    """A shipped demo song or kit (or any file in their folders): opened as a template."""
    if path is None:
        return False
    return Path(path).resolve().parent in shipped_folders()


def shown(path: Path) -> str:
    """A path as the user reads it: relative to the working folder when inside it."""
    path = Path(path).resolve()
    try:
        return str(path.relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def slug(title: str) -> str:
    s = re.sub(r"[^A-Za-z0-9]+", "-", title).strip("-").lower()
    return s[:40] or "song"


def typed_path(text: str) -> Path:
    """A typed file name: ``~`` expanded, ``.toml`` added when it has no extension."""
    p = Path(os.path.expanduser(text.strip()))
    return p.with_name(p.name + ".toml") if p.suffix == "" else p


def path_problem(text: str, must_exist: bool = False) -> str | None:
    """What is wrong with a typed file name, or None (said in the prompt, text kept)."""
    if not text.strip():
        return "type a file name, or Escape to cancel"
    p = typed_path(text)
    if p.suffix.lower() != ".toml":
        return f"{p.name}: songs and kits are .toml files"
    if p.is_dir():
        return f"{text.strip()} is a folder: add a file name (Tab completes)"
    if must_exist and not p.is_file():
        return f"{text.strip()}: file not found"
    if not must_exist and is_template(p):
        return (f"{p.parent.name}/ holds the shipped demos and kits (templates): "
                "choose another folder")
    return None


def kit_same_as_its_file(kit: Kit) -> bool:
    """Is the kit exactly what its file holds (so a song may simply refer to that file)?
    True for the kit as opened and for one loaded with ``o``; False once edited."""
    if kit.path is None:
        return False
    try:
        on_disk = load_kit(kit.path)
    except (DrumtutorError, OSError):
        return False
    mine = copy.copy(kit)
    mine.path = on_disk.path
    return mine == on_disk


class Files:
    def __init__(self, app) -> None:
        self.app = app

    @property
    def doc(self):
        return self.app.doc

    # ---- asking -------------------------------------------------------------------------
    def _ask(self, question: str, yes: Callable[[], None], yes_label: str = "yes") -> None:
        def answered(oid: str | None) -> None:
            if oid == "yes":
                yes()
            else:
                self.app.status("nothing written")

        self.app.push_screen(ConfirmScreen(question, [("no", "no"), ("yes", yes_label)]),
                             answered)

    def _unsaved_then(self, what: str, go: Callable[[], None]) -> None:
        """Runs ``go`` now, or after asking when there are unsaved edits."""
        if not self.doc.dirty:
            go()
            return

        def answered(oid: str | None) -> None:
            if oid == "save":
                self.save(then=go)
            elif oid == "discard":
                go()
            else:
                self.app.status("kept working")

        self.app.push_screen(ConfirmScreen(
            f"unsaved edits: {what} anyway?",
            [("keep", "keep working"), ("save", "save first"),
             ("discard", "discard the edits")]), answered)

    def _checked_target(self, path: Path, others: list[Path], write: Callable[[], None],
                        own: set[Path]) -> None:
        """Asks before creating a missing folder and before replacing files that are not
        the document's own (``own``), then writes."""
        path = path.resolve()
        folder = path.parent
        if not folder.is_dir():
            self._ask(f"the folder {shown(folder)} does not exist: create it?",
                      lambda: self._make_folder(folder, path, others, write, own),
                      "create it and save")
            return
        replaced = [p for p in [path, *others] if p.exists() and p.resolve() not in own]
        if replaced:
            names = " and ".join(shown(p) for p in replaced)
            self._ask(f"{names} exist{'s' if len(replaced) == 1 else ''}: replace?", write,
                      "replace")
            return
        write()

    def _make_folder(self, folder: Path, path: Path, others, write, own) -> None:
        try:
            folder.mkdir(parents=True)
        except OSError as exc:
            self.app.status(f"{folder}: cannot create the folder: {exc.strerror or exc}",
                            error=True)
            return
        self._checked_target(path, others, write, own)

    def _ask_path(self, title: str, suggest: str, go: Callable[[Path], None],
                  must_exist: bool = False) -> None:
        def entered(text: str | None) -> None:
            if text is not None:
                go(typed_path(text))

        self.app.push_screen(PathScreen(title, suggest,
                                        check=lambda t: path_problem(t, must_exist)), entered)

    # ---- songs --------------------------------------------------------------------------
    def new_song(self) -> None:
        self._unsaved_then("start a new song", self._new_song)

    def _new_song(self) -> None:
        kit = copy.deepcopy(self.doc.kit)
        self.doc.reset(kit, empty_song(kit), None)
        self.app.after_reset(f"a new song on the kit {kit.name}: ctrl+s asks for its name")

    def open(self) -> None:
        self._unsaved_then("open another file", lambda: self._ask_path(
            "open a song or a kit (.toml):", _folder_of(self.doc.song_path), self._open,
            must_exist=True))

    def _open(self, path: Path, accept_outside: bool = False) -> None:
        try:
            kind = file_kind(path)
            kit, song, warnings = open_song_or_kit(path, accept_outside=accept_outside)
        except (OutsideKit, KitFileError) as exc:
            if not accept_outside and (isinstance(exc, OutsideKit) or exc.only_outside):
                ask_outside(self.app, exc, lambda: self._open(path, True))
            else:
                self.app.status(str(exc), error=True)
            return
        except Exception as exc:  # noqa: BLE001 - any failure of a load keeps the app
            self.app.status(load_error(exc, path), error=True)
            return
        self.doc.reset(kit, song, path.resolve() if kind == "song" else None)
        note = " (a template: saving asks for a new name)" if is_template(path) else ""
        what = f"opened {shown(path)}{note}" if kind == "song" else \
            f"a new song on the kit {shown(path)}: ctrl+s asks for its name"
        self.app.after_reset(what + "".join(f"; {w}" for w in warnings[:1]))

    def save(self, then: Then = None) -> None:
        path = self.doc.song_path
        if path is None:
            self.save_as(then)
        elif is_template(path):
            self.save_as(then, f"{shown(path)} is a shipped demo: save your song as")
        else:
            self._save_song_to(Path(path), then)

    def save_as(self, then: Then = None, title: str = "save the song as:") -> None:
        current = self.doc.song_path
        if current is not None and not is_template(current):
            suggest = str(Path(shown(current)))
        else:
            suggest = slug(self.doc.song.title) + ".toml"
        self._ask_path(title, suggest, lambda p: self._save_song_to(p, then))

    def _kit_target(self, path: Path) -> Path | None:
        """Where the kit is written with the song: None when the song simply refers to the
        kit's own file (unchanged from it); else beside the song as ``<song>-kit.toml``."""
        kit = self.doc.kit
        if kit.path is not None and kit_same_as_its_file(kit):
            return None
        return path.resolve().with_name(path.stem + "-kit.toml")

    def _save_song_to(self, path: Path, then: Then) -> None:
        path = path.resolve()
        kit_path = self._kit_target(path)
        own = {Path(p).resolve() for p in (self.doc.song_path, self.doc.kit.path) if p}
        others = [kit_path] if kit_path is not None else []
        self._checked_target(path, others, lambda: self._write_song(path, kit_path, then), own)

    def _write_song(self, path: Path, kit_path: Path | None, then: Then,
                    replace_readonly: bool = False) -> None:
        if self.doc.song.title == NEW_TITLE:
            # A new song takes its file's name as its title (an edit: undo gives it back).
            self.app.apply(SetTitle(path.stem.replace("-", " ").replace("_", " ").strip()
                                    or NEW_TITLE))
        kit, song = self.doc.snapshot()
        warnings: list[str] = []
        try:
            if kit_path is not None:
                # An edited (or new) kit is saved beside the song, so the song never
                # refers to a kit file that lacks the edits (the shipped kit stays as is).
                warnings += save_kit(kit, kit_path, replace_readonly=replace_readonly)
            warnings += save_song(song, path, kit, replace_readonly=replace_readonly)
        except (OSError, DrumtutorError) as exc:
            self._save_failed(exc, path, lambda: self._write_song(path, kit_path, then, True))
            return
        doc = self.doc
        with doc.lock:
            doc.song.kit_ref = song.kit_ref
            doc.song_path = path
            doc.saved_revision = doc.revision
            if kit_path is not None:
                # The saved copy knows its new file and sounds folder; same parts.
                doc.kit = kit
                self.app.kit_saved()
        written = f"saved {shown(path)}"
        if kit_path is not None:
            written += (f" and its kit {shown(kit_path)} "
                        f"(sounds in {shown(sounds_dir_for(kit_path))}/)")
        self.app.status(written + (f" ({'; '.join(warnings)})" if warnings else ""))
        self.app.refresh_header()
        if then is not None:
            then()

    # ---- kits ---------------------------------------------------------------------------
    def new_kit(self) -> None:
        """An empty kit (the throne only) for this song; undoable like any kit edit."""
        kit = copy.deepcopy(self.doc.kit)
        kit.root = Part(id=kit.root.id, type=kit.root.type)
        kit.name = "new kit"
        # The catalog's parts name their sounds in the shipped kit's sounds folder: the new
        # kit reads them there until it is saved (with copies of them) as a file of its own.
        kit.path = paths.DEFAULT_KIT
        if self.app.apply(ReplaceKit(kit)):
            self.app.status(f"{self.app.message}: add parts with i; ctrl+s saves it beside "
                            "the song, O as a file of its own")

    def open_kit(self) -> None:
        """Another kit for this song: its rows follow (notes on hitpoints it lacks are
        dropped and reported); a bad file says why and changes nothing."""
        current = self.doc.kit.path
        self._ask_path("load another kit for the song (.toml):",
                       shown(current) if current else "", self._open_kit, must_exist=True)

    def _open_kit(self, path: Path, accept_outside: bool = False) -> None:
        try:
            load = load_kit_report(path, accept_outside)
        except KitFileError as exc:
            if exc.only_outside and not accept_outside:
                ask_outside(self.app, exc, lambda: self._open_kit(path, True))
            else:
                self.app.status(str(exc), error=True)
            return
        except Exception as exc:  # noqa: BLE001 - any failure of a load keeps the app
            self.app.status(load_error(exc, path), error=True)
            return
        if self.app.apply(ReplaceKit(load.kit)) and load.warnings:
            self.app.status(f"{self.app.message}; {len(load.warnings)} warning(s): "
                            f"{load.warnings[0]}")

    def save_kit_as(self) -> None:
        """The kit in a file of its own, its sounds copied into NAME-sounds/ beside it; the
        song then refers to that file."""
        current = self.doc.kit.path
        if current is not None and not is_template(current):
            suggest = shown(current)
        else:
            suggest = slug(self.doc.kit.name) + ".toml"
            if suggest == "default.toml":
                suggest = "my-kit.toml"
        self._ask_path("save the kit as (.toml):", suggest, self._save_kit_to)

    def _save_kit_to(self, path: Path) -> None:
        path = path.resolve()
        own = {Path(self.doc.kit.path).resolve()} if self.doc.kit.path else set()
        self._checked_target(path, [], lambda: self._write_kit(path), own)

    def _save_failed(self, exc: Exception, path: Path, replace: Callable[[], None]) -> None:
        """Says why a save failed; a read-only target is asked about, never replaced
        silently: ``replace`` saves again over it when the user agrees."""
        if isinstance(exc, ReadOnlyTarget):
            self._ask(f"{shown(exc.path)} is read-only: replace it anyway?", replace,
                      "replace it")
        elif isinstance(exc, DrumtutorError):  # a SaveError says file and reason itself
            self.app.status(str(exc), error=True)
        else:
            self.app.status(f"{exc.filename or path}: cannot write: {exc.strerror or exc}",
                            error=True)

    def _write_kit(self, path: Path, replace_readonly: bool = False) -> None:
        kit = self.doc.snapshot()[0]
        try:
            warnings = save_kit(kit, path, replace_readonly=replace_readonly)
        except (OSError, DrumtutorError) as exc:
            self._save_failed(exc, path, lambda: self._write_kit(path, True))
            return
        with self.doc.lock:
            # Same parts, now with its own file and sounds: the song refers to it.
            self.doc.kit = kit
        self.app.kit_saved()
        self.app.status(f"saved the kit as {shown(path)} "
                        f"(sounds in {shown(sounds_dir_for(path))}/)"
                        + (f" ({'; '.join(warnings)})" if warnings else ""))
        self.app.refresh_header()

    # ---- quitting -----------------------------------------------------------------------
    def quit(self, why: str = "") -> None:
        if not self.doc.dirty:
            self.app.exit()
            return

        def answered(oid: str | None) -> None:
            if oid == "save":
                self.save(then=self.app.exit)
            elif oid == "discard":
                self.app.quitting_without_saving = True
                self.app.exit()
            else:
                self.app.status("kept working")

        self.app.status("unsaved changes: save them, or ctrl+q again quits without saving",
                        error=True)
        self.app.push_screen(QuitScreen(
            f"{why}unsaved changes: quit anyway?",
            [("keep", "keep working"), ("save", "save, then quit"),
             ("discard", "quit without saving")]), answered)


class QuitScreen(ChoiceScreen):
    """The question asked before quitting with unsaved edits (ctrl+q again: quit)."""


def _folder_of(path: Path | None) -> str:
    if path is None:
        return ""
    folder = shown(Path(path).parent)
    return "" if folder == "." else folder + "/"
