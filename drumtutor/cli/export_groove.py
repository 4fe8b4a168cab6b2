"""``drumtutor export-groove SONG [-o OUT.txt] [--stickings set|planned|none]``: the song as
a GrooveScribe URL, to open it there and read it as notation."""
from __future__ import annotations

import argparse

from drumtutor.cli import exporting, outputs


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export-groove", help="export a song as a GrooveScribe groove URL",
        description="Write a song as a GrooveScribe groove URL (printed, or written to a "
                    "file): meter, division, tempo, measures, the H/S/K/T1..T4 lines and the "
                    "stickings. What GrooveScribe cannot say is listed on stderr.")
    exporting.song_and_output(p, "OUT.txt", "file to write the URL to (atomically); "
                              "default: print it", required=False)
    exporting.stickings(p, "set",
                        "the hands to write: those set in the song (default), the hand "
                        "planner's for every stroke, or none")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from drumtutor.core.base.atomic import write_text_atomic
    from drumtutor.core.formats import groovescribe
    from drumtutor.core.song.files import load_song

    outputs.check(args)
    song, kit = load_song(args.song)
    url, problems = groovescribe.write(song, kit, args.stickings)
    exporting.warn(args.song, problems)
    if args.output is None:
        print(url)
        return 0
    exporting.write(args.output, lambda: write_text_atomic(args.output, url + "\n"))
    print(f"{args.output}: GrooveScribe URL, {len(song.blocks)} measures")
    return 0
