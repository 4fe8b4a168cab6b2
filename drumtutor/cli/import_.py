"""``drumtutor import FILE [--kit KIT] -o OUT.toml``: a groove or a kit from another program.

* a MIDI file (``.mid``) -> a song on ``--kit`` (default: the default kit);
* a Hydrogen song (``.h2song``) -> a song, on ``--kit`` or else on the song's own Hydrogen
  kit, converted and saved beside the song as ``<OUT>-kit.toml`` with its sounds;
* a Hydrogen drumkit (its ``drumkit.xml``, its folder, or the name of an installed one,
  e.g. ``GMRockKit``) -> a kit file with its sounds folder;
* a GrooveScribe groove (its URL, quoted, or a ``.txt`` file holding it) -> a song.

``--kit`` takes one of our kit files or a Hydrogen drumkit (converted and saved as
``<OUT>-kit.toml``). Every note not placed is reported with its time.
"""
from __future__ import annotations

import argparse
from pathlib import Path

from drumtutor.cli import outputs
from drumtutor.core.base.atomic import check_output, write_error
from drumtutor.core.base.errors import DrumtutorError

MIDI_SUFFIXES = (".mid", ".midi", ".smf")
GROOVE_SUFFIXES = (".txt", ".url", ".groove")


def is_groove_url(text: str) -> bool:
    return "?" in text and ("timesig=" in text.lower() or "&h=" in text.lower())


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "import", help="import a MIDI file, a Hydrogen song or drumkit, a GrooveScribe groove",
        description="Import a drum groove as a song on a kit -- a MIDI file (General MIDI "
                    "percussion on channel 10, or a Roland TD-11 recording as in the Groove "
                    "MIDI Dataset) or a Hydrogen song (.h2song) -- or a Hydrogen drumkit "
                    "(drumkit.xml, its folder, or an installed kit's name) as a kit, or a "
                    "GrooveScribe groove (its URL in quotes, or a .txt file holding it). Human "
                    "timing is quantised to the 1/32 grid (with triplet thirds where the meter "
                    "has them); every note the kit cannot play or the playability rules "
                    "refuse is reported with its time.")
    p.add_argument("file", metavar="FILE",
                   help="file to import (.mid, .h2song, a Hydrogen kit, a groove URL or .txt)")
    outputs.add(p, "OUT.toml", "song (or kit) file to write (atomically); a Hydrogen "
                "kit comes with it as OUT-kit.toml",
                force_help="replace OUT, and OUT-kit.toml with its sounds, when they exist "
                           f"({outputs.RULE})")
    p.add_argument("--kit", default=None, metavar="KIT",
                   help="kit to play the song on: one of our kit files, or a Hydrogen drumkit "
                        "(saved as OUT-kit.toml); default: the default kit (MIDI) or the "
                        "song's own kit (Hydrogen)")
    p.add_argument("--map", choices=("auto", "gm", "td11"), default="auto",
                   help="MIDI pitch map (default: TD-11 when the file has its hi-hat edge "
                        "notes, else General MIDI)")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="list every note not placed (default: the first few of each reason)")
    p.set_defaults(func=run)


def kit_file_beside(out: Path, force: bool = False) -> Path:
    """Where a converted Hydrogen kit goes: ``OUT-kit.toml``, under the rule OUT itself
    follows (``outputs``): an existing one is kept unless --force says otherwise."""
    kit = out.with_name(out.stem + "-kit.toml")
    check_output(kit, force)
    outputs.check_sounds_folder(kit)
    return kit


def target_kit(spec: str | None, out: Path, force: bool = False):
    """(kit, lines): ours loaded, or a Hydrogen kit converted and saved beside ``out``."""
    from drumtutor.core.base.paths import DEFAULT_KIT
    from drumtutor.core.formats import h2kit
    from drumtutor.core.kit.files import load_kit

    if spec is None:
        return load_kit(DEFAULT_KIT), []
    if Path(spec).suffix.lower() == ".toml" or not h2kit.is_hydrogen_kit(spec):
        if not Path(spec).is_file():
            raise DrumtutorError("kit file not found", spec, "--kit")
        return load_kit(spec), []
    imp = h2kit.read(spec)
    try:
        lines = save_kit_import(imp, kit_file_beside(out, force))
    finally:
        imp.close()
    return imp.kit, lines


def save_kit_import(imp, path: Path) -> list[str]:
    from drumtutor.core.kit.files import save_kit

    warnings = save_kit(imp.kit, path)
    parts = len({r.part.id for r in imp.kit.hitpoints()})
    n = sum(1 for _ in imp.kit.hitpoints())
    sounds = path.with_name(path.stem + "-sounds")
    head = f"{path}: kit {imp.kit.name}: {parts} parts, {n} hitpoints, sounds in {sounds}"
    return [head, *imp.lines] + [f"warning: {w}" for w in warnings]


def import_song(path: Path, kit_spec: str | None, out: Path, pitch_map: str = "auto",
                force: bool = False):
    """(song, kit, report, lines) of a MIDI file or a Hydrogen song."""
    suffix = path.suffix.lower()
    if suffix in MIDI_SUFFIXES:
        from drumtutor.core.formats import midi

        kit, lines = target_kit(kit_spec, out, force)
        song, report = midi.read(path, kit, pitch_map)
        return song, kit, report, lines
    if suffix in GROOVE_SUFFIXES:
        from drumtutor.core.formats import groovescribe

        kit, lines = target_kit(kit_spec, out, force)
        try:
            # at most a megabyte read (a groove is a URL of a few KB): a sparse 1 GiB file
            # was read whole before it was cut
            with open(path, "rb") as fh:
                text = fh.read(1_000_000).decode("utf-8", errors="replace")
        except OSError as exc:
            raise DrumtutorError(f"cannot read: {exc.strerror}", path) from None
        try:
            song, report = groovescribe.read(text, kit, path.name)
        except groovescribe.GrooveError as exc:
            raise DrumtutorError(exc.message, path) from None
        return song, kit, report, lines
    if suffix == ".h2song":
        from drumtutor.core.formats import h2song

        if kit_spec is not None:
            kit, lines = target_kit(kit_spec, out, force)
            song, _, report = h2song.read(path, kit)
            return song, kit, report, lines
        song, imp, report = h2song.read(path)
        try:
            lines = save_kit_import(imp, kit_file_beside(out, force))
        finally:
            imp.close()
        report.remarks = [r for r in report.remarks if not r.startswith("kit ")]
        return song, imp.kit, report, lines
    raise DrumtutorError(f"cannot import {suffix or 'a file without a suffix'} files (MIDI "
                         f"{', '.join(MIDI_SUFFIXES)}, Hydrogen .h2song or a drumkit)", path)


def run(args: argparse.Namespace) -> int:
    from drumtutor.core.formats import h2kit

    outputs.check(args, kit=h2kit.is_hydrogen_kit(args.file))
    if is_groove_url(args.file):
        from drumtutor.core.formats import groovescribe

        kit, lines = target_kit(args.kit, args.output, args.force)
        song, report = groovescribe.read(args.file, kit, "groove URL")
        return _save(song, kit, report, lines, args)
    path = Path(args.file)
    if h2kit.is_hydrogen_kit(args.file):
        if args.kit is not None:
            raise DrumtutorError("a drumkit imports as a kit: --kit does not apply", None,
                                 "--kit")
        imp = h2kit.read(args.file)
        try:
            for line in save_kit_import(imp, args.output):
                print(line)
        except OSError as exc:
            raise write_error(exc, args.output) from None
        finally:
            imp.close()
        return 0
    if not path.is_file():
        raise DrumtutorError("file not found", path)
    song, kit, report, lines = import_song(path, args.kit, args.output, args.map, args.force)
    return _save(song, kit, report, lines, args)


def _save(song, kit, report, lines, args) -> int:
    from drumtutor.core.song.files import save_song

    try:
        warnings = save_song(song, args.output, kit)
    except OSError as exc:
        raise write_error(exc, args.output) from None
    for line in [*lines, *(f"warning: {w}" for w in warnings), *report.lines(args.verbose)]:
        print(line)
    print(f"{args.output}: {len(song.blocks)} blocks, {song.meter}, {song.tempo:g} BPM, "
          f"kit {song.kit_ref}{song.block_changes_text()}")
    return 0
