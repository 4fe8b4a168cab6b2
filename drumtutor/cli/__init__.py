"""``drumtutor`` command line. Each subcommand lives in its own module here and
registers itself through ``register(subparsers)``; ``COMMANDS`` lists them in help order.

Exit codes: 0 ok, 1 bad input, 2 usage (one line: ``drumtutor: COMMAND: what is wrong
(drumtutor COMMAND --help)``, not argparse's usage block).

What a subcommand prints reaches the terminal through ``terminal_text.Shown``: control
characters in titles and file names are shown escaped, never obeyed.
"""
from __future__ import annotations

import argparse
import importlib
import os
import sys

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.base.terminal_text import Shown, shown

# Module names under drumtutor.cli, in the order --help lists them.
COMMANDS: list[str] = [
    "check",
    "mirror",
    "timeline",
    "check_motion",
    "render_audio",
    "snapshot",
    "render_video",
    "export_motion",
    "import_",
    "export_midi",
    "export_groove",
    "export_musicxml",
    "view",
    "score",
    "record",
    "midi_ports",
    "progress",
]


class OneLineParser(argparse.ArgumentParser):
    """argparse with a one-line error: a bad option value (``--tempo fast``) is said in
    one line naming the command and where its help is, instead of the usage block."""

    def error(self, message: str):
        cmd = self.prog.removeprefix("drumtutor").strip()
        where = f"{cmd}: " if cmd else ""
        self.exit(2, shown(f"drumtutor: {where}{message} (see {self.prog} --help)") + "\n")


def _app_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--graphics",
        choices=["kitty", "sixel", "halfblock", "none"],
        default=None,
        help="how the 3D view is drawn in the terminal (default: $DRUMTUTOR_GRAPHICS, else "
        "the best the terminal answers it offers)",
    )
    parser.add_argument(
        "--max-fps",
        type=float,
        metavar="N",
        default=None,
        help="at most N view frames a second (default: $DRUMTUTOR_MAX_FPS, else 15)",
    )
    parser.add_argument(
        "--low-bandwidth",
        action="store_true",
        default=None,
        help="a slow link (SSH): a quarter of the view's byte budget "
        "(also $DRUMTUTOR_LOW_BANDWIDTH=1)",
    )
    parser.add_argument(
        "--drummer",
        metavar="FILE.wrl",
        default=None,
        help="an H-Anim humanoid to play instead of the default drummer",
    )
    parser.add_argument(
        "--kit",
        metavar="KIT",
        default=None,
        help="the kit for a new song (SONG does not exist yet) or instead of the song's own",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="drumtutor",
        usage="drumtutor [SONG|KIT] [--kit KIT] [--graphics MODE] [--drummer FILE.wrl]\n       drumtutor SUBCOMMAND ...",
        description="Learn drum-kit playing: build your kit, type a rhythm, watch a drummer "
        "play it. Without a subcommand, opens the app on SONG or KIT (default: the default "
        "kit and a demo song); a SONG.toml that does not exist yet starts a new song there.",
    )
    _app_arguments(parser)
    sub = parser.add_subparsers(dest="command", metavar="SUBCOMMAND", prog="drumtutor")
    for name in COMMANDS:
        importlib.import_module(f"drumtutor.cli.{name}").register(sub)
    return parser


def _positional_words(argv: list[str]) -> list[str]:
    """The words that are not options nor the value of ``--graphics`` / ``--drummer``."""
    out, skip = [], False
    for a in argv:
        if skip:
            skip = False
        elif a in ("--graphics", "--drummer", "--kit", "--max-fps"):
            skip = True
        elif not a.startswith("-"):
            out.append(a)
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    # argparse cannot mix an optional positional PATH with subcommands: a first word that
    # is not a subcommand is the file to open.
    words = _positional_words(argv)
    subcommands = {c.replace("_", "-").strip("-") for c in COMMANDS}  # import_ -> import
    if words and words[0] not in subcommands:
        app_parser = OneLineParser(prog="drumtutor")
        app_parser.add_argument("path", metavar="SONG|KIT")
        _app_arguments(app_parser)
        args = app_parser.parse_args(argv)
        args.command = None
    else:
        args = parser.parse_args(argv)
        args.path = None
    if args.command is None:  # the app: Textual owns the terminal's streams
        return _run(args)
    out, err = sys.stdout, sys.stderr
    # Newlines and tabs as they are; on stderr a progress bar's carriage return too.
    sys.stdout, sys.stderr = Shown(out), Shown(err, keep="\n\t\r")
    try:
        return _run(args)
    finally:
        sys.stdout, sys.stderr = out, err


def _say(text: str) -> None:
    print(shown(text), file=sys.stderr)


def _run(args) -> int:
    try:
        from drumtutor.cli.options import check_options

        check_options(args)
        if args.command is None:
            from drumtutor.cli.app import run_app

            return run_app(args.path, args.graphics, args.drummer, getattr(args, "kit", None),
                           max_fps=args.max_fps, low_bandwidth=args.low_bandwidth)
        return int(args.func(args) or 0)
    except DrumtutorError as exc:
        _say(f"drumtutor: {exc}")
        return 1
    except MemoryError:
        _say(f"drumtutor: {_subject(args)}out of memory (a limit should have refused this: "
             "please report it)")
        return 1
    except BrokenPipeError:  # output piped into `head` and the like: stop quietly
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 1
    except OSError as exc:
        # A system error no reader turned into a sentence (disk full while writing ...).
        from drumtutor.core.base.errors import one_line

        where = exc.filename or _subject(args).rstrip(": ")
        _say(one_line(f"drumtutor: {where}: {exc.strerror or exc}"))
        return 1
    except KeyboardInterrupt:
        return 130
    except Exception as exc:
        from drumtutor.core.base.errors import one_line

        if os.environ.get("DRUMTUTOR_TRACEBACK"):
            raise
        _say(one_line(f"drumtutor: {_subject(args)}unexpected error (a bug: please report it"
                      f" with DRUMTUTOR_TRACEBACK=1): {type(exc).__name__}: {exc}"))
        return 1


def _subject(args) -> str:
    from drumtutor.cli.options import subject_file

    f = subject_file(args)
    return f"{f}: " if f else ""


if __name__ == "__main__":
    sys.exit(main())
