"""The app's import: ``I`` in the song editor asks for a file -- a MIDI groove (played on
the kit in use), a Hydrogen song (on its own Hydrogen kit) or a Hydrogen drumkit (its name,
e.g. GMRockKit, or its path: it becomes the song's kit). The imported song is a new song,
unsaved until ctrl+s gives it a name (so quitting asks); it replaces the open song only
after asking when that has unsaved edits. What was not placed is summed up on the status
line and listed in full by ``drumtutor import`` on the command line.
"""
from __future__ import annotations

import copy
from pathlib import Path

from drumtutor.core.base.errors import DrumtutorError


def ask(app) -> None:
    from drumtutor.tui.files import typed_path
    from drumtutor.tui.prompts import PathScreen

    def entered(text: str | None) -> None:
        if text is not None and text.strip():
            run(app, text.strip(), typed_path(text))

    app.push_screen(PathScreen("import a MIDI file, a Hydrogen song or a Hydrogen kit "
                               "(name or path):", ""), entered)


def run(app, text: str, path: Path) -> None:
    from drumtutor.core.edit.document import ReplaceKit
    from drumtutor.core.formats import h2kit

    try:
        if h2kit.is_hydrogen_kit(text) or h2kit.is_hydrogen_kit(path):
            imp = h2kit.read(path if path.exists() else text)
            _keep(app, imp)
            if app.apply(ReplaceKit(imp.kit)):
                left = sum(1 for line in imp.lines if line.startswith("not imported"))
                app.status(f"{app.message}: Hydrogen kit {imp.kit.name}, "
                           f"{left} instruments left out (drumtutor import lists them)")
            return
        if not path.is_file():
            raise DrumtutorError("file not found", path)
        song, kit, report = _song(app, path)
    except DrumtutorError as exc:
        app.status(str(exc), error=True)
        return
    except Exception as exc:  # noqa: BLE001 - any failure of a load keeps the app running
        from drumtutor.tui.guard import load_error

        app.status(load_error(exc, path), error=True)
        return
    # Repeated bars share one block in an import; in the editor each must be its own.
    song.blocks = [copy.deepcopy(b) for b in song.blocks]

    def replace() -> None:
        app.doc.reset(kit, song, None, saved=False)
        med, worst = report.quantisation()
        app.after_reset(f"imported {path.name}: {report.placed} of {report.notes_in} notes "
                        f"placed, {report.reported} not (drumtutor import lists them); "
                        f"quantisation median {med:.1f} ms, worst {worst:.1f} ms; "
                        "ctrl+s asks for its name")

    app.files._unsaved_then("import it in place of the open song", replace)


def _song(app, path: Path):
    suffix = path.suffix.lower()
    if suffix in (".mid", ".midi", ".smf"):
        from drumtutor.core.formats import midi

        kit = app.doc.kit
        song, report = midi.read(path, kit)
        return song, kit, report
    if suffix == ".h2song":
        from drumtutor.core.formats import h2song

        song, imp, report = h2song.read(path)
        _keep(app, imp)
        return song, imp.kit, report
    raise DrumtutorError("import reads MIDI (.mid), Hydrogen songs (.h2song) and Hydrogen "
                         "drumkits", path)


def _keep(app, imp) -> None:
    """Converted samples (AIFF) live in a temp folder until the app ends."""
    kept = getattr(app, "_imports", None)
    if kept is None:
        kept = app._imports = []
    kept.append(imp)
