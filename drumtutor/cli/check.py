"""``drumtutor check FILE...``: validate kit, song and humanoid files."""
from __future__ import annotations

import sys
from pathlib import Path

from drumtutor.core.base.errors import DrumtutorError


def register(sub) -> None:
    p = sub.add_parser("check", help="validate kit, song and humanoid (.wrl) files",
                       description="Validate files; each problem is printed as FILE: where: message.")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.set_defaults(func=run)


# A gzipped humanoid, which the VRML reader reads as it reads .wrz; any other compressed
# file is no kit or song (they are plain TOML) and is said so, not read as TOML.
GZIPPED_HUMANOID = ".wrl.gz"
COMPRESSED = (".gz", ".bz2", ".xz", ".zst", ".lz", ".lzma", ".z", ".zip", ".7z", ".tgz")


def kind_of(path: str) -> str:
    from drumtutor.core.edit.loading import file_kind

    name = path.lower()
    if name.endswith(GZIPPED_HUMANOID):
        return "humanoid"
    if name.endswith(COMPRESSED):
        raise DrumtutorError(f"a compressed file ({Path(name).suffix}): kits and songs are "
                             "plain TOML and humanoids .wrl, .wrz or .wrl.gz; decompress it "
                             "first", path)
    return file_kind(path)


def describe(path: str) -> tuple[str, list[DrumtutorError]]:
    """A one-line summary of a valid file and its warnings; raises on problems."""
    kind = kind_of(path)
    if kind == "humanoid":
        from drumtutor.core.hanim.check import check as check_wrl

        summary, warnings = check_wrl(path)
        return summary, [w if isinstance(w, DrumtutorError) else DrumtutorError(str(w), path)
                         for w in warnings]
    if kind == "kit":
        from drumtutor.core.kit.files import load_kit_report

        kl = load_kit_report(path)
        k = kl.kit
        return (f"ok: kit {k.name!r}, {sum(1 for _ in k.parts())} parts, "
                f"{len(k.hitpoints())} hitpoints"), kl.warnings + _seating(k, path)
    from drumtutor.core.song.files import load_song_report

    sl = load_song_report(path)
    s = sl.song
    notes = sum(len(b.notes) for b in s.blocks)
    return (f"ok: song {s.title!r}, {s.meter} at {s.tempo:g} BPM, {len(s.blocks)} blocks, "
            f"{notes} notes, kit {sl.kit.name!r}{s.block_changes_text()}"), (
                sl.warnings + _seating(sl.kit, path))


def _seating(kit, path: str) -> list[DrumtutorError]:
    """A warning where the default drummer, seated as well as a drummer manages, still has
    a leg inside the kit: what collides and the smallest change that clears it."""
    from drumtutor.core.motion.figure import default_figure
    from drumtutor.core.motion.seat_advice import advise

    advice = advise(kit, default_figure())
    return [] if advice.clear else [DrumtutorError(advice.line(), path)]


def run(args) -> int:
    bad = False
    for path in args.files:
        try:
            summary, warnings = describe(path)
        except DrumtutorError as exc:
            bad = True
            for problem in getattr(exc, "problems", [exc]):
                line = str(problem)
                print(line if line.startswith(path) else f"{path}: {line}")
            continue
        print(f"{path}: {summary}")
        for w in warnings:
            print(f"warning: {w}", file=sys.stderr)
    return 1 if bad else 0
