"""``drumtutor export-musicxml SONG -o OUT.musicxml``: the song as drum-set notation."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from core.errors import DrumtutorError


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export-musicxml", help="export a song as MusicXML drum notation",
        description="Write a song as MusicXML for notation programs: a percussion staff, "
                    "the usual place and notehead of each drum and cymbal, beams by beat, "
                    "triplets as tuplets, flams and drags as grace notes, accents and ghost "
                    "notes, the sticking as text under the notes.")
    p.add_argument("song", type=Path, metavar="SONG", help="song file (.toml)")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="OUT.musicxml",
                   help="MusicXML file to write (atomically)")
    p.add_argument("--stickings", choices=("set", "planned", "none"), default="planned",
                   help="the hands written under the notes: the hand planner's (default), "
                        "only those set in the song, or none")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from core.formats import musicxml
    from core.song.files import load_song

    song, kit = load_song(args.song)
    try:
        problems = musicxml.write(song, kit, args.output, args.stickings)
    except OSError as exc:
        raise DrumtutorError(f"cannot write: {exc.strerror}", args.output) from None
    for p in problems:
        print(f"drumtutor: warning: {args.song}: {p}", file=sys.stderr)
    print(f"{args.output}: {len(song.blocks)} measures of drum notation")
    return 0
