"""``drumtutor export-midi SONG -o OUT.mid``: the song as a General MIDI drum file."""
from __future__ import annotations

import argparse

from drumtutor.cli import exporting, outputs


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "export-midi", help="export a song as a General MIDI drum file",
        description="Write a song as a type-0 MIDI file: General MIDI percussion notes "
                    "chosen by each hitpoint's role, velocities, tempo, meter, triplet "
                    "thirds exactly, flams and drags as grace notes, the hi-hat's state "
                    "on the pedal controller (CC 4). `drumtutor import` reads it back.")
    exporting.song_and_output(p, "OUT.mid", "MIDI file to write (atomically)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from drumtutor.core.formats import midi
    from drumtutor.core.song.files import load_song

    outputs.check(args)
    song, kit = load_song(args.song)
    skipped = exporting.write(args.output, lambda: midi.write(song, kit, args.output))
    exporting.warn(args.song, skipped)
    n = sum(len(b.notes) for b in song.blocks) - len(skipped)
    print(f"{args.output}: {n} notes, {song.meter}, {song.tempo:g} BPM"
          f"{song.block_changes_text()}")
    return 0
