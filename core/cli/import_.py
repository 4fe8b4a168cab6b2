"""``drumtutor import FILE [--kit KIT] -o SONG.toml``: a groove from another program as a
song on one of our kits (MIDI today), with a report of everything not placed."""
from __future__ import annotations

import argparse
from pathlib import Path

from core.errors import DrumtutorError

MIDI_SUFFIXES = (".mid", ".midi", ".smf")


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "import", help="import a MIDI drum file as a song",
        description="Import a drum groove as a song on a kit: a MIDI file (General MIDI "
                    "percussion on channel 10, or a Roland TD-11 recording as in the Groove "
                    "MIDI Dataset). Human timing is quantised to the 1/32 grid (with triplet "
                    "thirds where the meter has them); every note the kit cannot play or the "
                    "playability rules refuse is reported with its time.")
    p.add_argument("file", type=Path, metavar="FILE", help="file to import (.mid)")
    p.add_argument("-o", "--output", type=Path, required=True, metavar="SONG.toml",
                   help="song file to write (atomically)")
    p.add_argument("--kit", type=Path, default=None, metavar="KIT",
                   help="kit file (.toml) to play it on (default: the default kit)")
    p.add_argument("--map", choices=("auto", "gm", "td11"), default="auto",
                   help="MIDI pitch map (default: TD-11 when the file has its hi-hat edge "
                        "notes, else General MIDI)")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="list every note not placed (default: the first few of each reason)")
    p.set_defaults(func=run)


def load_target_kit(path: Path | None):
    from core.kit.files import load_kit
    from core.paths import DEFAULT_KIT

    return load_kit(path or DEFAULT_KIT)


def import_file(path: Path, kit, pitch_map: str = "auto"):
    """(song, report) of any file we can import, by its suffix."""
    suffix = path.suffix.lower()
    if suffix in MIDI_SUFFIXES:
        from core.formats import midi

        return midi.read(path, kit, pitch_map)
    raise DrumtutorError(f"cannot import {suffix or 'a file without a suffix'} files "
                         f"(MIDI: {', '.join(MIDI_SUFFIXES)})", path)


def run(args: argparse.Namespace) -> int:
    from core.song.files import save_song

    if not args.file.is_file():
        raise DrumtutorError("file not found", args.file)
    kit = load_target_kit(args.kit)
    song, report = import_file(args.file, kit, args.map)
    try:
        for w in save_song(song, args.output, kit):
            print(f"drumtutor: warning: {w}")
    except OSError as exc:
        raise DrumtutorError(f"cannot write: {exc.strerror}", args.output) from None
    for line in report.lines(verbose=args.verbose):
        print(line)
    print(f"{args.output}: {len(song.blocks)} blocks, {song.meter}, {song.tempo:g} BPM, "
          f"kit {song.kit_ref}")
    return 0
