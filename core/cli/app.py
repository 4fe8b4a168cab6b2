"""The app entry point (``drumtutor [SONG|KIT]``, ``make run``).

On a terminal it opens the Textual app; when stdout is not a terminal (a pipe, a test)
it prints the kit tree and the song's grids instead and exits 0.
"""
from __future__ import annotations

import sys
from pathlib import Path

from core import paths


def run_app(path: str | None, graphics: str | None, drummer: str | None = None,
            kit_path: str | None = None) -> int:
    from core.kit.files import KitFileError
    from core.loading import file_kind, new_song_at, open_song_or_kit
    from core.song.files import MissingKit, OutsideKit

    figure = None
    if drummer:  # a bad figure is refused before anything else opens
        from core.motion.figure import figure_or_error

        figure = figure_or_error(drummer)
    source = Path(path) if path else paths.DEFAULT_SONG
    tty = sys.stdout.isatty() and sys.stdin.isatty()
    notices: list[str] = []
    if not source.exists() and path is not None:
        # A file that does not exist yet: a new song that ctrl+s writes there.
        kit, song, warnings = new_song_at(source, kit_path)
        notices.append(f"a new song: ctrl+s writes {source}")
        kind = "song"
    else:
        try:
            try:
                kit, song, warnings = open_song_or_kit(source, kit_path)
            except (OutsideKit, KitFileError) as exc:
                # A path outside where it may lie: used only when the user, shown it,
                # says so (docs/decisions/0011).
                if not tty or not (isinstance(exc, OutsideKit) or exc.only_outside) \
                        or not ask_outside(exc):
                    raise
                kit, song, warnings = open_song_or_kit(source, kit_path, accept_outside=True)
        except MissingKit as exc:
            if not tty:
                raise
            loaded = ask_for_kit(source, exc)
            if loaded is None:
                return 1
            kit, song, warnings = loaded
        kind = file_kind(source)
    if not tty:
        return _print_text(kit, song, warnings)
    from core.document import Document
    from core.errors import DrumtutorError
    from core.transport import Transport
    from tui.app import DrumtutorApp
    from tui.files import is_template

    notices = [str(w) for w in warnings] + notices
    if kind == "song" and is_template(source):
        notices.append(f"{source.name} is a shipped demo: a template (saving asks a new name)")
    if graphics in ("kitty", "sixel"):
        notices.append(f"{graphics} output is not built yet: the view uses half-blocks")
        graphics = "halfblock"
    song_path = source.resolve() if kind == "song" else None
    transport = None
    try:
        # The sound device opens before the app takes the terminal (ALSA writes to it).
        transport = Transport.for_song(kit, song, notify=notices.append)
        transport.prepare()
        notices += [str(e) for e in transport.bank.errors]
    except DrumtutorError as exc:
        notices.append(f"no sound: {exc}")
        transport = None
    app = DrumtutorApp(Document(kit, song, song_path), transport, graphics or "halfblock",
                       notices=notices, figure=figure)
    try:
        app.run()
    finally:
        if transport is not None:
            transport.close()
    return 0


def ask_outside(exc, ask=input, say=print) -> bool:
    """Shows the paths that lead outside their folder and asks whether to use them."""
    paths_shown = [exc.path] if getattr(exc, "path", None) else [
        p.path for p in getattr(exc, "outside", []) if p.path is not None]
    say(f"drumtutor: {exc}")
    for p in paths_shown:
        say(f"  outside path: {p}")
    try:
        answer = ask("Use it anyway? (y: use it this time, Enter: no) ").strip().lower()
    except EOFError:
        return False
    return answer in ("y", "yes")


def ask_for_kit(song_path: Path, missing, ask=input, say=print):
    """SPEC §3: when a song's kit is missing, ask the user where it is (before the app
    takes the terminal). Enter takes the default kit; q gives up. Returns
    (kit, song, warnings), or None."""
    from core.errors import DrumtutorError
    from core.kit.files import load_kit_report
    from core.song.files import load_song_report

    say(f"drumtutor: {missing}")
    while True:
        try:
            answer = ask("Where is the kit? (path, Enter for the default kit, q to quit) ").strip()
        except EOFError:
            return None
        if answer.lower() in ("q", "quit"):
            return None
        kit_path = Path(answer).expanduser() if answer else paths.DEFAULT_KIT
        try:
            kl = load_kit_report(kit_path)
            sl = load_song_report(song_path, kl.kit)
        except DrumtutorError as exc:
            say(f"drumtutor: {exc}")
            continue
        say(f"using the kit {kit_path} (saving the song will refer to it)")
        return sl.kit, sl.song, [*kl.warnings, *sl.warnings]


def _print_text(kit, song, warnings) -> int:
    from core.textview import block_grid_lines, kit_tree_lines

    for w in warnings:
        print(f"warning: {w}", file=sys.stderr)
    print("\n".join(kit_tree_lines(kit)))
    print()
    print(f"song: {song.title} — {song.meter}, {song.tempo:g} BPM, {len(song.blocks)} blocks")
    for i in range(len(song.blocks)):
        print()
        print("\n".join(block_grid_lines(kit, song, i)))
    return 0
