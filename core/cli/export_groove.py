"""``drumtutor export-groove SONG [-o OUT.txt] [--stickings set|planned|none]``: the song as
a GrooveScribe URL, to open it there and read it as notation."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from core.errors import DrumtutorError


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export-groove", help="export a song as a GrooveScribe groove URL",
        description="Write a song as a GrooveScribe groove URL (printed, or written to a "
                    "file): meter, division, tempo, measures, the H/S/K/T1..T4 lines and the "
                    "stickings. What GrooveScribe cannot say is listed on stderr.")
    p.add_argument("song", type=Path, metavar="SONG", help="song file (.toml)")
    p.add_argument("-o", "--output", type=Path, default=None, metavar="OUT.txt",
                   help="file to write the URL to (atomically); default: print it")
    p.add_argument("--stickings", choices=("set", "planned", "none"), default="set",
                   help="the hands to write: those set in the song (default), the hand "
                        "planner's for every stroke, or none")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from core.atomic import write_text_atomic
    from core.formats import groovescribe
    from core.song.files import load_song

    song, kit = load_song(args.song)
    url, problems = groovescribe.write(song, kit, args.stickings)
    for p in problems:
        print(f"drumtutor: warning: {args.song}: {p}", file=sys.stderr)
    if args.output is None:
        print(url)
        return 0
    try:
        write_text_atomic(args.output, url + "\n")
    except OSError as exc:
        raise DrumtutorError(f"cannot write: {exc.strerror}", args.output) from None
    print(f"{args.output}: GrooveScribe URL, {len(song.blocks)} measures")
    return 0
