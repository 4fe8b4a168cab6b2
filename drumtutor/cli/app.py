"""The app entry point (``drumtutor [SONG|KIT]``, ``make run``).

On a terminal it opens the Textual app; when stdout is not a terminal (a pipe, a test)
it prints the kit tree and the song's grids instead and exits 0.
"""
from __future__ import annotations

import sys
from pathlib import Path

from drumtutor.core.base import paths
from drumtutor.core.base.terminal_text import shown


def run_app(path: str | None, graphics: str | None, drummer: str | None = None,
            kit_path: str | None = None, max_fps: float | None = None,
            low_bandwidth: bool | None = None) -> int:
    from drumtutor.core.edit.loading import file_kind, new_song_at, open_song_or_kit
    from drumtutor.core.kit.files import KitFileError
    from drumtutor.core.song.files import MissingKit, OutsideKit

    figure = None
    if drummer:  # a bad figure is refused before anything else opens
        from drumtutor.core.motion.figure import figure_or_error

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
    from drumtutor.core.audio.transport import Transport
    from drumtutor.core.base.errors import DrumtutorError
    from drumtutor.core.edit.document import Document
    from drumtutor.tui.app import DrumtutorApp
    from drumtutor.tui.files import is_template

    notices = [str(w) for w in warnings] + notices
    if kind == "song" and is_template(source):
        notices.append(f"{source.name} is a shipped demo: a template (saving asks a new name)")
    setup, view_options = view_settings(graphics, max_fps, low_bandwidth, notices)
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
    app = DrumtutorApp(Document(kit, song, song_path), transport, setup,
                       notices=notices, figure=figure)
    app.view_options = view_options
    try:
        app.run()
    finally:
        if transport is not None:
            transport.close()
    # The app's own code: 128 + the signal after SIGHUP / SIGTERM (tui/recovery.py).
    return app.return_code or 0


def ask_outside(exc, ask=input, say=print) -> bool:
    """Shows the paths that lead outside their folder and asks whether to use them."""
    paths_shown = [exc.path] if getattr(exc, "path", None) else [
        p.path for p in getattr(exc, "outside", []) if p.path is not None]
    say(shown(f"drumtutor: {exc}"))
    for p in paths_shown:
        say(shown(f"  outside path: {p}"))
    try:
        answer = ask("Use it anyway? (y: use it this time, Enter: no) ").strip().lower()
    except EOFError:
        return False
    return answer in ("y", "yes")


def view_settings(graphics: str | None, max_fps: float | None, low_bandwidth: bool | None,
                  notices: list[str], env=None, detect=None):
    """The view's protocol and budget: the command line, else the settings in the
    environment (``DRUMTUTOR_GRAPHICS``, ``DRUMTUTOR_MAX_FPS``, ``DRUMTUTOR_LOW_BANDWIDTH``),
    else what the terminal answers (asked before the app takes it)."""
    import os

    from drumtutor.core.base.errors import DrumtutorError
    from drumtutor.core.render.encode.detect import MODES, Graphics

    env = os.environ if env is None else env
    wanted = graphics or env.get("DRUMTUTOR_GRAPHICS") or None
    if wanted is not None and wanted not in MODES:
        raise DrumtutorError(f"DRUMTUTOR_GRAPHICS={wanted}: one of {', '.join(MODES)}")
    if max_fps is None and env.get("DRUMTUTOR_MAX_FPS"):
        try:
            max_fps = float(env["DRUMTUTOR_MAX_FPS"])
        except ValueError:
            raise DrumtutorError(f"DRUMTUTOR_MAX_FPS={env['DRUMTUTOR_MAX_FPS']}: "
                                 "a number of frames a second") from None
    if max_fps is not None and not 0.5 <= max_fps <= 60:
        raise DrumtutorError(f"--max-fps {max_fps:g}: from 0.5 to 60")
    if low_bandwidth is None:
        low_bandwidth = env.get("DRUMTUTOR_LOW_BANDWIDTH", "") not in ("", "0")
    setup = Graphics(wanted or "halfblock", why="chosen")
    if wanted != "none" and wanted != "halfblock":
        if detect is None:
            from drumtutor.core.render.encode.detect import detect as detect_terminal

            def detect():
                try:
                    fds = sys.stdin.fileno(), sys.stdout.fileno()
                except (OSError, ValueError):
                    return Graphics("halfblock", why="no terminal to ask")
                return detect_terminal(*fds, dict(env))
        found = detect()
        if wanted is None:
            setup = found
        else:  # the user's protocol, at the cell size (and through tmux) detected
            # In tmux, kitty commands only ever reach the terminal through passthrough.
            # Kitty images by placeholders where the terminal draws them (always in tmux).
            setup = Graphics(wanted, found.cell, bool(env.get("TMUX")), "chosen",
                             found.placeholders if found.mode == "kitty"
                             else bool(env.get("TMUX")), offered=found.offered)
    if setup.mode in ("kitty", "sixel") or wanted is None:
        notices.append(f"view: {setup.mode} ({setup.why})")
    return setup, {"max_fps": max_fps, "low_bandwidth": low_bandwidth}


def ask_for_kit(song_path: Path, missing, ask=input, say=print):
    """SPEC §3: when a song's kit is missing, ask the user where it is (before the app
    takes the terminal). Enter takes the default kit; q gives up. Returns
    (kit, song, warnings), or None."""
    from drumtutor.core.base.errors import DrumtutorError
    from drumtutor.core.kit.files import load_kit_report
    from drumtutor.core.song.files import load_song_report

    say(shown(f"drumtutor: {missing}"))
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
            say(shown(f"drumtutor: {exc}"))
            continue
        say(shown(f"using the kit {kit_path} (saving the song will refer to it)"))
        return sl.kit, sl.song, [*kl.warnings, *sl.warnings]


def _print_text(kit, song, warnings) -> int:
    from drumtutor.core.song.textview import block_grid_lines, kit_tree_lines

    # Titles, names and file names are the files' data: shown escaped, never obeyed.
    for w in warnings:
        print(shown(f"warning: {w}"), file=sys.stderr)
    print(shown("\n".join(kit_tree_lines(kit)), keep="\n"))
    print()
    print(shown(f"song: {song.title} — {song.meter}, {song.tempo:g} BPM, "
                f"{len(song.blocks)} blocks{song.block_changes_text()}"))
    for i in range(len(song.blocks)):
        print()
        print(shown("\n".join(block_grid_lines(kit, song, i)), keep="\n"))
    return 0
