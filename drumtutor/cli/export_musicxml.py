"""``drumtutor export-musicxml SONG -o OUT.musicxml``: the song as drum-set notation."""
from __future__ import annotations

import argparse

from drumtutor.cli import exporting, outputs


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export-musicxml", help="export a song as MusicXML drum notation",
        description="Write a song as MusicXML for notation programs: a percussion staff, "
                    "the usual place and notehead of each drum and cymbal, beams by beat, "
                    "triplets as tuplets, flams and drags as grace notes, accents and ghost "
                    "notes, the sticking as text under the notes.")
    exporting.song_and_output(p, "OUT.musicxml", "MusicXML file to write (atomically)")
    exporting.stickings(p, "planned",
                        "the hands written under the notes: the hand planner's (default), "
                        "only those set in the song, or none")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from drumtutor.core.formats import musicxml
    from drumtutor.core.song.files import load_song

    outputs.check(args)
    song, kit = load_song(args.song)
    problems = exporting.write(
        args.output, lambda: musicxml.write(song, kit, args.output, args.stickings))
    exporting.warn(args.song, problems)
    print(f"{args.output}: {len(song.blocks)} measures of drum notation")
    return 0
