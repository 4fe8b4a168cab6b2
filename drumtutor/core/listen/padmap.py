"""A pad's note to the kit's hitpoint.

The same pitch maps as the MIDI importer (``drumtutor.core.formats.drummap``: General MIDI
and the Roland TD-11 as the Groove MIDI Dataset recorded it), landing on the kit by role the
same way, so a take played on a module and a file exported from it map alike. Pads the map
does not know, or that a module sends elsewhere, are taught in learn mode: the student is
asked for a hitpoint ("hit the snare"), hits the pad, and ``learn`` ties that pad's note to
it (``learn_session`` asks for each hitpoint in turn). Learned pads are kept per kit name
in the user's config folder (``pads.toml``) and win over the map.

``translation`` maps the hitpoints of a song's kit to those of the kit a take was played
on, by role (the GM sound each exports as, landed on the other kit by the importer's
rules): a take on another kit is scored by what was meant, not by the part's id.
"""
from __future__ import annotations

import time
import tomllib
from collections.abc import Callable
from pathlib import Path

import tomli_w

from drumtutor.core.base.atomic import write_text_atomic
from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.base.limits import MAX_TOML_BYTES, read_capped
from drumtutor.core.base.paths import user_config_dir
from drumtutor.core.formats.drummap import GM, MAPS, KitMap
from drumtutor.core.kit.model import Kit
from drumtutor.core.listen.rawmidi import Gone, Note

PADS_FILE = "pads.toml"
MAP_NAMES = tuple(MAPS)  # "gm", "td11"


class PadMapError(DrumtutorError):
    pass


def pads_path() -> Path:
    return user_config_dir() / PADS_FILE


class PadMap:
    """Note -> hitpoint id for one kit: learned pads first, then the pitch map by role."""

    def __init__(self, kit: Kit, map_name: str = "gm", learned: dict[int, str] | None = None):
        if map_name not in MAPS:
            raise PadMapError(f"unknown pitch map {map_name!r} ({', '.join(MAP_NAMES)})",
                              None, "--map")
        self.kit = kit
        self.map_name = map_name
        self.learned = dict(learned or {})
        kmap = KitMap(kit)
        self.by_pitch: dict[int, str] = {}
        for pitch, snd in MAPS[map_name].items():
            target = kmap.target(snd)
            if target is not None:
                self.by_pitch[pitch] = target.hitpoint

    def hitpoint(self, pitch: int) -> str | None:
        return self.learned.get(pitch) or self.by_pitch.get(pitch)

    def map_note(self, note: Note) -> str | None:
        """The hitpoint a note-on plays (None: a note-off, or a pad the map lacks)."""
        return self.hitpoint(note.pitch) if note.on else None


def learn(expected_hitpoint: str, event: Note, mapping: dict[int, str] | None = None
          ) -> dict[int, str]:
    """``mapping`` with the pad that sent ``event`` tied to ``expected_hitpoint`` (a new
    dict; a pad taught twice keeps the latest; another pad on the same hitpoint stays: a
    hitpoint may have two pads, such as a snare's head and its mesh zone)."""
    if not event.on:
        raise PadMapError("learn mode needs a pad's note-on, not a note-off")
    out = dict(mapping or {})
    out[event.pitch] = expected_hitpoint
    return out


def learn_session(inp, hitpoints: list[str], ask: Callable[[str], None],
                  mapping: dict[int, str] | None = None, timeout_s: float = 30.0,
                  clock=time.monotonic) -> tuple[dict[int, str], list[str]]:
    """Learn mode: for each hitpoint, ``ask(hitpoint)`` ("hit the snare") and tie the next
    pad played to it. Returns the mapping and the hitpoints skipped (no pad within
    ``timeout_s``). A pad's retrigger in the same read is not taken for the next prompt:
    whatever else came with the answer is dropped. ``inp``: anything with ``poll``."""
    out = dict(mapping or {})
    skipped = []
    for hid in hitpoints:
        ask(hid)
        deadline = clock() + timeout_s
        answer = None
        while answer is None and clock() < deadline:
            for ev in inp.poll(0.1):
                if isinstance(ev, Gone):
                    raise PadMapError(f"the input went away during learn mode ({ev.reason})")
                if isinstance(ev, Note) and ev.on and answer is None:
                    answer = ev
        if answer is None:
            skipped.append(hid)
        else:
            out = learn(hid, answer, out)
    return out, skipped


def load_learned(kit: Kit, path: Path | None = None) -> tuple[dict[int, str], list[str]]:
    """The pads learned for ``kit`` (by its name), and warnings for entries naming
    hitpoints the kit no longer has (kept in the file, not used). A missing file: none."""
    path = path or pads_path()
    try:
        raw = read_capped(path, MAX_TOML_BYTES, PadMapError)
    except FileNotFoundError:
        return {}, []
    except OSError as exc:
        raise PadMapError(f"cannot read: {exc.strerror or exc}", path) from None
    try:
        doc = tomllib.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise PadMapError(f"not a valid pads file: {exc}", path) from None
    kits = doc.get("kits", {})
    if not isinstance(kits, dict):
        raise PadMapError("'kits' must be a table", path, "kits")
    table = kits.get(kit.name, {})
    where = f"kits.{kit.name}"
    if not isinstance(table, dict):
        raise PadMapError("must be a table of note = hitpoint", path, where)
    ids = set(kit.hitpoint_ids())
    out, warnings = {}, []
    for key, hid in table.items():
        if not key.isdigit() or not 0 <= int(key) <= 127:
            raise PadMapError(f"{key!r} is not a MIDI note 0..127", path, f"{where}.{key}")
        if not isinstance(hid, str):
            raise PadMapError("must be a hitpoint id such as \"snare/head\"", path,
                              f"{where}.{key}")
        if hid not in ids:
            warnings.append(f"{path}: {where}.{key}: the kit has no hitpoint {hid!r}; "
                            "pad not used")
            continue
        out[int(key)] = hid
    return out, warnings


def save_learned(kit: Kit, mapping: dict[int, str], path: Path | None = None) -> Path:
    """Writes ``kit``'s learned pads into the pads file (atomically), keeping other kits'."""
    path = path or pads_path()
    try:
        raw = read_capped(path, MAX_TOML_BYTES, PadMapError)
        doc = tomllib.loads(raw.decode("utf-8"))
    except FileNotFoundError:
        doc = {}
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        # Never overwrite a file we cannot read back: the user may have edited it.
        raise PadMapError(f"not a valid pads file, not replaced: {exc}", path) from None
    kits = doc.setdefault("kits", {})
    kits[kit.name] = {str(p): h for p, h in sorted(mapping.items())}
    # The program's own folder: created on first save, as for every setting.
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(path, tomli_w.dumps(doc))
    return path


def translation(song_kit: Kit, play_kit: Kit) -> dict[str, str]:
    """Song-kit hitpoint -> play-kit hitpoint of the same role (absent: nothing there)."""
    if song_kit is play_kit:
        return {h: h for h in song_kit.hitpoint_ids()}
    src, dst = KitMap(song_kit), KitMap(play_kit)
    out = {}
    for hid in song_kit.hitpoint_ids():
        pitch = src.pitch(hid)
        snd = GM.get(pitch) if pitch is not None else None
        target = dst.target(snd) if snd is not None else None
        if target is not None:
            out[hid] = target.hitpoint
    return out
