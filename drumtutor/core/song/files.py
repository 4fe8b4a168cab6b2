"""Song files: ``NAME.toml`` naming its kit by a path relative to the song.

The top of the file is meant to be edited by hand::

    format_version = 2
    title = "Rock beat"
    kit = "../kits/default.toml"
    meter = "4/4"
    tempo = 100

Each block lists its notes one row per line: ``"snare/head" = ["8:110", "24:110"]``; a note
is ``STEP:VELOCITY`` with the 1/32 step counted from 0 and an optional ``+`` or ``-`` after
the step for a third-of-a-step offset (``"10+:80"``). Version 2 adds tags after the
velocity, each behind a colon: the hand the user set (``R``, ``L``), a grace note (``flam``,
``drag``) and a hi-hat state (``open``, ``half``, ``closed``): ``"8:110:L:flam"``. Version 1
files (no tags) still load.

Version 3 lets a block carry its own ``meter`` and ``tempo`` (a 6/8 section in a 4/4 song);
a block without them has the song's. A song is written as version 3 only when a block does
so, else as version 2, so a file that does not need the new keys stays readable by older
programs; an older program refuses a version 3 file (it names the version) rather than
losing the blocks' meters and tempos.
"""
from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from drumtutor.core.base import confine, limits
from drumtutor.core.base.atomic import SaveError, check_writable, write_text_atomic
from drumtutor.core.base.errors import DrumtutorError, FileProblems, Problems, SongError
from drumtutor.core.base.tomlio import Reader, key_path, load_toml, value
from drumtutor.core.kit.files import KitFileError, load_kit_report, save_kit
from drumtutor.core.kit.model import Kit
from drumtutor.core.song.model import (
    GRACES,
    HANDS,
    HIHAT_STATES,
    PLANNERS,
    SUPPORTED_METERS,
    TEMPO_RANGE,
    Block,
    Meter,
    Note,
    RowSettings,
    Song,
)
from drumtutor.core.song.rules import hihat_stick_hitpoints, song_violations

FORMAT_VERSION = 3  # the newest this program writes (only when a block needs it)
BLOCK_SETTINGS_VERSION = 3  # blocks with their own meter / tempo
PLAIN_VERSION = 2  # a song whose blocks all follow the song's meter and tempo
READABLE_VERSIONS = (1, 2, 3)
NOTE_RE = re.compile(r"^(?P<step>\d{1,4})(?P<off>[+-]?):(?P<vel>\d{1,3})"
                     r"(?P<tags>(:[A-Za-z]{1,8}){0,3})$")
TAG_FIELDS = {**{h: "hand" for h in HANDS}, **{g: "grace" for g in GRACES},
              **{t: "hihat" for t in HIHAT_STATES}}


class SongFileError(FileProblems, SongError):
    """A song file with problems; ``problems`` holds every one."""


class OutsideKit(SongFileError):
    """The song's kit lies outside the song's folder tree (docs/decisions/0011); the app
    asks the user, showing ``path``, before using it."""

    def __init__(self, problems: list[DrumtutorError], path: Path):
        super().__init__(problems)
        self.path = path


class MissingKit(SongFileError):
    """The song's kit file is not where the song says; ``looked_for`` is that path."""

    def __init__(self, problems: list[DrumtutorError], looked_for: Path):
        super().__init__(problems)
        self.looked_for = looked_for


@dataclass
class SongLoad:
    song: Song
    kit: Kit
    warnings: list[DrumtutorError] = field(default_factory=list)


# A song outside the program's own folder that plays one of its shipped kits names it
# ``drumtutor:kits/default.toml``: relative to wherever the program is installed, so the
# song keeps its kit when the checkout or the virtual environment moves (a path such as
# ``../../home/u/.venv/lib/python3.11/site-packages/drumtutor/_data/kits/default.toml`` breaks
# with the next Python). An older drumtutor finds no such file and asks for the kit.
SHIPPED = "drumtutor:"


def resolve_kit_path(song_path: Path, kit_ref: str) -> Path:
    if kit_ref.startswith(SHIPPED):
        from drumtutor.core.base import paths

        rest = kit_ref[len(SHIPPED):]
        parts = Path(rest).parts
        if not rest or Path(rest).is_absolute() or ".." in parts or parts[0] != "kits":
            raise SongError(f"{kit_ref!r}: a shipped kit is named "
                            f"{SHIPPED}kits/NAME.toml", song_path, "kit")
        return paths.DATA_DIR / rest
    p = Path(kit_ref)
    return p if p.is_absolute() else (Path(song_path).parent / p)


def kit_reference(song_path: Path, kit_path: Path) -> str:
    """How a song at ``song_path`` names its kit: relative to the song, except a shipped
    kit named from outside the program's folder (``SHIPPED``)."""
    from drumtutor.core.base import confine, paths

    if confine.inside(kit_path, paths.KITS_DIR) and not confine.inside(song_path.parent,
                                                                        paths.DATA_DIR):
        rel = Path(os.path.relpath(os.path.realpath(kit_path),
                                   os.path.realpath(paths.DATA_DIR)))
        return SHIPPED + rel.as_posix()
    return Path(os.path.relpath(kit_path, song_path.parent)).as_posix()


def load_song(path: str | Path, kit: Kit | None = None,
              accept_outside: bool = False) -> tuple[Song, Kit]:
    r = load_song_report(path, kit, accept_outside)
    return r.song, r.kit


def load_song_report(path: str | Path, kit: Kit | None = None,
                     accept_outside: bool = False) -> SongLoad:
    """Loads a song and its kit (or checks it against ``kit`` when given). Raises
    ``SongFileError`` with every problem; a missing kit names the path looked for; a kit
    outside the song's folder tree (or with sounds outside its sounds folder) is refused
    (``OutsideKit``) unless ``accept_outside``: the user accepted the paths shown."""
    path = Path(path)
    bad_name = confine.name_problem(str(path))
    if bad_name:
        raise SongFileError([SongError(bad_name, path)])
    try:
        data = load_toml(path, SongError)
    except SongError as exc:
        raise SongFileError([exc]) from None
    problems = Problems(str(path))
    r = Reader(problems, SongError)
    warnings: list[DrumtutorError] = []
    if kit is None:
        kit_ref = data.get("kit")
        if not isinstance(kit_ref, str) or not kit_ref:
            r.error("kit", "missing: the song must name its kit file")
            raise SongFileError(problems.items)
        if "\x00" in kit_ref:
            raise SongFileError([SongError("the kit path contains a NUL character", path, "kit")])
        bad_name = confine.name_problem(kit_ref)
        if bad_name:
            raise SongFileError([SongError(f"the kit path: {bad_name}", path, "kit")])
        try:
            kit_path = resolve_kit_path(path, kit_ref)
        except SongError as exc:
            raise SongFileError([exc]) from None
        try:
            found = kit_path.is_file()
        except OSError as exc:
            raise SongFileError([SongError(f"the kit path: {exc.strerror}", path, "kit")]) \
                from None
        if not found:
            raise MissingKit([SongError(
                f"kit not found: looked for {kit_path.resolve()}", path, "kit")],
                kit_path.resolve())
        if not accept_outside:
            try:
                confine.check_song_kit(path, kit_path)
            except confine.Outside as exc:
                raise OutsideKit([SongError(exc.message, path, "kit")], exc.path) from None
        try:
            kl = load_kit_report(kit_path, accept_outside)
        except KitFileError as exc:
            if exc.only_outside:
                first = exc.outside[0]
                raise OutsideKit([SongError(f"its kit has a sound outside its sounds folder: "
                                            f"{first.message}", path, "kit")],
                                 first.path or kit_path) from None
            raise SongFileError([SongError(f"its kit has problems: {exc}", path, "kit")]) from None
        kit, warnings = kl.kit, kl.warnings
    song = parse_song(data, kit, problems)
    if problems:
        raise SongFileError(problems.items)
    return SongLoad(song, kit, warnings)


def parse_song(data: dict, kit: Kit, problems: Problems) -> Song:
    r = Reader(problems, SongError)
    r.keys(data, "", {"format_version", "title", "kit", "meter", "tempo"},
           {"blocks", "rows", "planner"})
    fv = r.get(data, "format_version", "", int)
    if fv is not None and fv not in READABLE_VERSIONS:
        known = " and ".join(map(str, READABLE_VERSIONS))
        r.error("format_version", f"unsupported version {fv} (this program reads {known})")
    song = Song(title=r.get(data, "title", "", str, "untitled"),
                kit_ref=r.get(data, "kit", "", str, ""))
    meter = _parse_meter(r, data, "")
    if meter is not None:
        song.meter = meter
    tempo = r.number(data, "tempo", "", TEMPO_RANGE[0], TEMPO_RANGE[1])
    if tempo is not None:
        song.tempo = float(tempo)
    planner = r.get(data, "planner", "", str)
    if planner is not None:
        if planner not in PLANNERS:
            r.error("planner", f"unknown planner {planner!r} (choose from {', '.join(PLANNERS)})")
        else:
            song.planner = planner
    hids = set(kit.hitpoint_ids())
    rows = r.get(data, "rows", "", dict, {})
    for hid, row in rows.items():
        w = key_path("rows", hid)
        if hid not in hids:
            r.error(w, f"the kit has no hitpoint {hid}")
            continue
        if not isinstance(row, dict):
            r.error(w, "must be a table")
            continue
        r.keys(row, w, set(), {"volume", "mute", "solo"})
        song.rows[hid] = RowSettings(
            volume=float(r.number(row, "volume", w, 0.0, 1.0, 1.0)),
            mute=r.get(row, "mute", w, bool, False),
            solo=r.get(row, "solo", w, bool, False),
        )
    blocks = r.get(data, "blocks", "", list, [])
    song.blocks = []
    if len(blocks) > limits.MAX_BLOCKS:
        r.error("blocks", f"too many blocks: {len(blocks)} (at most {limits.MAX_BLOCKS})")
        blocks = []
    cells = _count_cells(blocks)
    if cells > limits.MAX_NOTES:
        r.error("blocks", f"too many notes: {cells} (at most {limits.MAX_NOTES})")
        blocks = []
    for i, b in enumerate(blocks):
        w = key_path("blocks", i)
        if not isinstance(b, dict):
            r.error(w, "must be a table")
            continue
        song.blocks.append(_parse_block(b, w, song, hids, r, kit, fv or 1))
    if not song.blocks:
        song.blocks = [Block(length=song.meter.bar_steps)]
    if not problems:
        for bi, step, off, reason in song_violations(kit, song):
            mark = {1: "+", -1: "-"}.get(off, "")
            r.error(key_path("blocks", bi) + f".notes (step {step}{mark})", f"unplayable: {reason}")
    return song


def _parse_meter(r: Reader, table: dict, where: str) -> Meter | None:
    """The ``meter`` key of ``table`` (the song's or a block's), or None when absent or
    wrong (the error recorded)."""
    meter_text = r.get(table, "meter", where, str)
    if meter_text is None:
        return None
    w = key_path(where, "meter") if where else "meter"
    try:
        meter = Meter.parse(meter_text)
    except ValueError:
        r.error(w, f"{meter_text!r} is not a meter like \"4/4\"")
        return None
    if (meter.numerator, meter.denominator) not in SUPPORTED_METERS:
        supported = ", ".join(f"{a}/{b}" for a, b in SUPPORTED_METERS)
        r.error(w, f"{meter} is not supported (use {supported})")
        return None
    return meter


def _count_cells(blocks: list) -> int:
    """The notes a song's blocks list, counted before any is parsed (a limit check)."""
    n = 0
    for b in blocks:
        notes = b.get("notes") if isinstance(b, dict) else None
        if isinstance(notes, dict):
            n += sum(len(c) for c in notes.values() if isinstance(c, (list, str)))
    return n


def _parse_tags(text: str, version: int, on_hihat_stick: bool) -> tuple[dict, str | None]:
    """The tags of a note (``":L:flam"``) as Note fields, or an error message."""
    tags = [t for t in text.split(":") if t]
    if tags and version < 2:
        return {}, "tags after the velocity need format_version = 2"
    fields: dict[str, str] = {}
    for t in tags:
        field_name = TAG_FIELDS.get(t)
        if field_name is None:
            return {}, (f"unknown tag {t!r} (a note may carry {'/'.join(HANDS)}, "
                        f"{'/'.join(GRACES)}, {'/'.join(HIHAT_STATES)})")
        if field_name in fields:
            return {}, f"two {field_name} tags ({fields[field_name]} and {t})"
        if field_name == "hihat" and not on_hihat_stick:
            return {}, f"{t!r} is a hi-hat state: only a stick note on a hi-hat takes it"
        fields[field_name] = t
    return fields, None


def _parse_block(b: dict, where: str, song: Song, hids: set[str], r: Reader, kit: Kit,
                 version: int) -> Block:
    r.keys(b, where, {"length"}, {"name", "notes", "meter", "tempo"})
    own_meter = own_tempo = None
    if ("meter" in b or "tempo" in b) and version < BLOCK_SETTINGS_VERSION:
        r.error(where, f"a block's own meter or tempo needs format_version = "
                       f"{BLOCK_SETTINGS_VERSION}")
    else:
        own_meter = _parse_meter(r, b, where)
        t = r.number(b, "tempo", where, TEMPO_RANGE[0], TEMPO_RANGE[1])
        own_tempo = None if t is None else float(t)
    meter = own_meter or song.meter
    bar = meter.bar_steps
    length = r.number(b, "length", where, 1, bar, bar, integer=True)
    block = Block(length=length, name=r.get(b, "name", where, str, ""), meter=own_meter,
                  tempo=own_tempo)
    hihat_sticks = hihat_stick_hitpoints(kit)
    notes = r.get(b, "notes", where, dict, {})
    for hid, cells in notes.items():
        nw = key_path(key_path(where, "notes"), hid)
        if hid not in hids:
            r.error(nw, f"the kit has no hitpoint {hid}")
            continue
        if not isinstance(cells, list):
            r.error(nw, "must be a list of \"STEP:VELOCITY[:TAG]\" strings")
            continue
        for j, cell in enumerate(cells):
            cw = key_path(nw, j)
            m = NOTE_RE.match(cell) if isinstance(cell, str) else None
            if m is None:
                r.error(cw, f"{cell!r} is not a note like \"8:100\", \"10+:80\" or \"8:110:L:flam\"")
                continue
            step, vel = int(m["step"]), int(m["vel"])
            off = {"+": 1, "-": -1}.get(m["off"], 0)
            tags, tag_error = _parse_tags(m["tags"], version, hid in hihat_sticks)
            if tag_error:
                r.error(cw, f"{cell!r}: {tag_error}")
            elif step >= length:
                r.error(cw, f"step {step} is outside the block (0..{length - 1})")
            elif not 1 <= vel <= 128:
                r.error(cw, f"velocity {vel} is out of range 1..128")
            elif off and not meter.allows_offsets:
                r.error(cw, f"triplet offsets exist where the beat divides in two "
                            f"(2/4, 4/4, 5/4, 7/4), not in {meter}")
            elif step == 0 and off < 0:
                r.error(cw, "a note cannot sound before its block starts")
            elif (hid, step) in block.notes:
                r.error(cw, f"a second note on step {step} of the same row")
            else:
                block.notes[(hid, step)] = Note(vel, off, **tags)
    return block


# ---- writing ----------------------------------------------------------------------------


def format_note(step: int, note: Note) -> str:
    mark = {1: "+", -1: "-"}.get(note.offset, "")
    return f"{step}{mark}:{note.velocity}" + "".join(":" + t for t in note.tags)


def _bpm(tempo: float) -> int | float:
    return int(tempo) if float(tempo).is_integer() else tempo


def song_to_toml(song: Song, kit: Kit | None = None) -> str:
    out = [
        f"format_version = {BLOCK_SETTINGS_VERSION if song.has_block_settings else PLAIN_VERSION}",
        f"title = {value(song.title)}",
        f"kit = {value(song.kit_ref)}",
        f"meter = {value(str(song.meter))}",
        f"tempo = {value(_bpm(song.tempo))}",
    ]
    if song.planner:
        out.append(f"planner = {value(song.planner)}")
    order = kit.hitpoint_ids() if kit is not None else sorted(
        {h for b in song.blocks for (h, _) in b.notes} | set(song.rows))
    for hid in order:
        row = song.rows.get(hid)
        if row is None or row.is_default():
            continue
        out += ["", f"[rows.{value(hid)}]", f"volume = {value(float(row.volume))}",
                f"mute = {value(row.mute)}", f"solo = {value(row.solo)}"]
    for block in song.blocks:
        out += ["", "[[blocks]]"]
        if block.name:
            out.append(f"name = {value(block.name)}")
        if block.meter is not None:
            out.append(f"meter = {value(str(block.meter))}")
        if block.tempo is not None:
            out.append(f"tempo = {value(_bpm(block.tempo))}")
        out += [f"length = {block.length}", "[blocks.notes]"]
        rows: dict[str, list[str]] = {}
        for (hid, step), note in sorted(block.notes.items(), key=lambda x: x[0][1]):
            rows.setdefault(hid, []).append(format_note(step, note))
        for hid in [h for h in order if h in rows] + sorted(set(rows) - set(order)):
            out.append(f"{value(hid)} = {value(rows[hid])}")
    return "\n".join(out) + "\n"


def save_song(song: Song, path: str | Path, kit: Kit, portable: bool = False,
              replace_readonly: bool = False) -> list[str]:
    """Writes the song atomically. Its ``kit`` reference becomes the kit's path relative to
    the song. ``portable``: a full copy of the kit (with its sounds) is saved beside the
    song as ``<stem>-kit.toml`` and referenced instead. A read-only song file is replaced
    only with ``replace_readonly`` (the user said so). Returns warnings."""
    bad = confine.name_problem(str(path))
    if bad:
        raise SaveError(bad, str(path))
    path = Path(path).resolve()
    check_writable(path, replace_readonly)
    warnings: list[str] = []
    if portable:
        import copy

        kit_copy = copy.deepcopy(kit)
        warnings += save_kit(kit_copy, path.with_name(path.stem + "-kit.toml"),
                             replace_readonly=replace_readonly)
        kit_path = kit_copy.path
    else:
        if kit.path is None:
            raise SongError("save the kit first: the song must refer to a kit file", path, "kit")
        kit_path = Path(kit.path)
    song.kit_ref = kit_reference(path, kit_path)
    write_text_atomic(path, song_to_toml(song, kit), replace_readonly)
    return warnings
