"""What the song exporters (``export-midi``, ``export-musicxml``, ``export-groove``) share:
the SONG, -o and --force arguments (``outputs``: the rule every writer keeps), the --stickings choice, warnings on stderr, and a failed write
as the project's one-line error."""
from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import TypeVar

from drumtutor.cli import outputs
from drumtutor.core.base.atomic import write_error

T = TypeVar("T")


def song_and_output(p: argparse.ArgumentParser, metavar: str, help: str,
                    required: bool = True) -> None:
    p.add_argument("song", type=Path, metavar="SONG", help="song file (.toml)")
    outputs.add(p, metavar, help, required)


def stickings(p: argparse.ArgumentParser, default: str, help: str) -> None:
    p.add_argument("--stickings", choices=("set", "planned", "none"), default=default,
                   help=help)


def write(output: Path, writer: Callable[[], T]) -> T:
    """Runs ``writer``; an OSError becomes ``OUTPUT: cannot write: why``."""
    try:
        return writer()
    except OSError as exc:
        raise write_error(exc, output) from None


def warn(song: Path, messages: Iterable[str]) -> None:
    for m in messages:
        print(f"drumtutor: warning: {song}: {m}", file=sys.stderr)
