"""Songs -> MusicXML drum-set notation (a percussion staff), for notation programs.

    from drumtutor.core.formats import musicxml
    problems = musicxml.write(song, kit, "groove.musicxml", stickings="planned")

One part on a five-line percussion clef; each hitpoint is an instrument of the part
(``score-instrument`` + its General MIDI note) drawn at the place drummers read it
(``POSITIONS``: kick F4, floor tom A4, snare C5, toms D5 / E5, hi-hat G5 with an x head,
its pedal D4 x, ride F5 x, bell F5 diamond, crash A5 x ...). Time: 24 divisions to a
quarter, our ticks. Two voices, as drum-set parts are written: the hands (stick hitpoints)
in voice 1 with stems up, the feet (kick, hi-hat foot) in voice 2 with stems down after a
``backup``; a voice with nothing in a bar has a whole-bar rest. Each beat of each voice is
written on its own: its notes and rests on the coarsest grid that holds them (a straight
one, or a triplet one as a 3:2 tuplet), beamed together (a beat with no note is one rest of
the beat's length); notes of one voice at one instant form a chord; flams and drags are slashed grace
notes before the main note; accents (velocity >= 110) and ghost notes (<= 50, in
parentheses) are marked; the sticking (R / L, set or planned) is text under the notes.
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from math import gcd
from pathlib import Path

from drumtutor.core.base.atomic import write_bytes_atomic
from drumtutor.core.formats.drummap import KitMap
from drumtutor.core.kit.catalog import FOOT_KINDS
from drumtutor.core.song.model import Meter, Song

DIVISIONS = 24  # per quarter: our ticks
# role, hitpoint name (or "*") -> display step, octave, notehead
POSITIONS = {("kick", "*"): ("F", 4, "normal"), ("snare", "rim"): ("C", 5, "x"),
             ("snare", "*"): ("C", 5, "normal"), ("hihat", "pedal"): ("D", 4, "x"),
             ("hihat", "*"): ("G", 5, "x"), ("ride", "bell"): ("F", 5, "diamond"),
             ("ride", "*"): ("F", 5, "x"), ("crash", "*"): ("A", 5, "x"),
             ("splash", "*"): ("B", 5, "x"), ("china", "*"): ("B", 5, "circle-x"),
             ("cowbell", "*"): ("E", 5, "triangle")}
RACK_TOM_PLACES = (("E", 5), ("D", 5), ("B", 4), ("A", 4))
FLOOR_TOM_PLACES = (("A", 4), ("G", 4), ("F", 4))
STRAIGHT = {3: "32nd", 6: "16th", 9: ("16th", 1), 12: "eighth", 18: ("eighth", 1),
            24: "quarter", 36: ("quarter", 1), 48: "half", 72: ("half", 1), 96: "whole"}
TUPLET_TYPES = {8: "eighth", 4: "16th", 2: "32nd", 1: "64th"}  # one triplet slot, in ticks


def _sub(parent, tag: str, text=None, **attrs):
    el = ET.SubElement(parent, tag, {k.replace("_", "-"): str(v) for k, v in attrs.items()})
    if text is not None:
        el.text = str(text)
    return el


class _Instruments:
    """Every hitpoint of the kit as an instrument of the part, with its staff place."""

    def __init__(self, kit) -> None:
        self.kmap = KitMap(kit)
        toms = self.kmap.parts.get("tom", [])
        racks = [p for p in toms if p.role == "rack-tom"]
        floors = [p for p in toms if p.role == "floor-tom"]
        self.by_hid: dict[str, tuple[str, str, int, str, int]] = {}
        for ref in kit.hitpoints():
            role, name = ref.part.role, ref.hitpoint.name
            if role == "rack-tom":
                step, octv = RACK_TOM_PLACES[min(racks.index(ref.part), 3)]
                head = "normal"
            elif role == "floor-tom":
                step, octv = FLOOR_TOM_PLACES[min(floors.index(ref.part), 2)]
                head = "normal"
            else:
                key = (role, name) if (role, name) in POSITIONS else (role, "*")
                if key not in POSITIONS:
                    continue
                step, octv, head = POSITIONS[key]
            if ref.hitpoint.kind == "shoulder" and role == "snare":
                step, octv, head = POSITIONS[("snare", "rim")]
            pitch = self.kmap.pitch(ref.id) or 38
            iid = f"P1-I{len(self.by_hid) + 1}"
            self.by_hid[ref.id] = (iid, step, octv, head, pitch)


def _beats(song: Song, meter: Meter | None = None) -> list[tuple[int, int]]:
    """(start tick, length in ticks) of each beat of one bar (of ``meter``, a block's own;
    default the song's)."""
    meter = meter or song.meter
    starts = [b * 3 for b in meter.beats]
    bar = meter.bar_steps * 3
    return [(s, (starts[i + 1] if i + 1 < len(starts) else bar) - s)
            for i, s in enumerate(starts)]


def _grid(positions: list[int], length: int) -> tuple[int, bool]:
    """(slot in ticks, is a triplet slot) for one beat's note positions (from its start)."""
    g = length
    for p in positions:
        g = gcd(g, p)
    for unit in (length, 24, 12, 6, 3):
        if unit <= length and length % unit == 0 and g % unit == 0 and unit in STRAIGHT:
            return unit, False
    for unit in (8, 4, 2, 1):  # a beat mixing 1/32 steps and thirds: 1/64 triplets
        if length == 24 and g % unit == 0:
            return unit, True
    return 3, False  # cannot happen: thirds exist only where the beat is a quarter


def write(song: Song, kit, path: str | Path, stickings: str = "planned") -> list[str]:
    """Write ``song`` as MusicXML (atomic). Returns what it could not say."""
    data, problems = to_bytes(song, kit, stickings)
    write_bytes_atomic(path, data)
    return problems


def to_bytes(song: Song, kit, stickings: str = "planned") -> tuple[bytes, list[str]]:
    ins = _Instruments(kit)
    problems: list[str] = []
    hands: dict[tuple[int, str], str] = {}
    if stickings == "planned":
        from drumtutor.core.formats.groovescribe import _planned_hands

        hands = _planned_hands(song, kit)
    root = ET.Element("score-partwise", version="4.0")
    work = _sub(root, "work")
    _sub(work, "work-title", song.title)
    ident = _sub(root, "identification")
    enc = _sub(ident, "encoding")
    _sub(enc, "software", "drumtutor")
    plist = _sub(root, "part-list")
    sp = _sub(plist, "score-part", id="P1")
    _sub(sp, "part-name", "Drum Set")
    refs = {r.id: r for r in kit.hitpoints()}
    for hid, (iid, *_rest) in ins.by_hid.items():
        si = _sub(sp, "score-instrument", id=iid)
        _sub(si, "instrument-name", hid)
    for hid, (iid, _s, _o, _h, pitch) in ins.by_hid.items():
        mi = _sub(sp, "midi-instrument", id=iid)
        _sub(mi, "midi-channel", 10)
        _sub(mi, "midi-unpitched", pitch + 1)
    part = _sub(root, "part", id="P1")
    song_tick = 0
    for bi, block in enumerate(song.blocks):
        m = _sub(part, "measure", number=bi + 1)
        # Each block a measure in its own meter, at its own tempo: a change is written
        # where it happens (a time signature, a metronome mark with its sound tempo).
        meter, tempo = song.meter_of(bi), song.tempo_of(bi)
        bar = meter.bar_steps * 3
        if bi and meter != song.meter_of(bi - 1):
            t = _sub(_sub(m, "attributes"), "time")
            _sub(t, "beats", meter.numerator)
            _sub(t, "beat-type", meter.denominator)
        if bi and tempo != song.tempo_of(bi - 1):
            d = _sub(m, "direction", placement="above")
            met = _sub(_sub(d, "direction-type"), "metronome")
            _sub(met, "beat-unit", "quarter")
            _sub(met, "per-minute", f"{tempo:g}")
            _sub(d, "sound", tempo=f"{tempo:g}")
        if bi == 0:
            at = _sub(m, "attributes")
            _sub(at, "divisions", DIVISIONS)
            key = _sub(at, "key")
            _sub(key, "fifths", 0)
            t = _sub(at, "time")
            _sub(t, "beats", meter.numerator)
            _sub(t, "beat-type", meter.denominator)
            clef = _sub(at, "clef")
            _sub(clef, "sign", "percussion")
            _sub(clef, "line", 2)
            d = _sub(m, "direction", placement="above")
            dt = _sub(d, "direction-type")
            met = _sub(dt, "metronome")
            _sub(met, "beat-unit", "quarter")
            _sub(met, "per-minute", f"{tempo:g}")
            _sub(d, "sound", tempo=f"{tempo:g}")
        if block.length != meter.bar_steps:
            problems.append(f"block {bi + 1} is {block.length} steps, not a bar: written as a "
                            "full bar, rests at its end")
        # Drum-set notation's two voices: the hands stems up, the feet stems down.
        voices: dict[int, dict[int, list[tuple[str, object]]]] = {1: {}, 2: {}}
        for (hid, step), n in block.notes.items():
            if hid not in ins.by_hid:
                problems.append(f"block {bi + 1}: {hid} has no place on the staff: left out")
                continue
            v = 2 if refs[hid].hitpoint.kind in FOOT_KINDS else 1
            voices[v].setdefault(step * 3 + n.offset, []).append((hid, n))
        if not voices[1] and not voices[2]:
            _measure_rest(m, bar, 1)
        else:
            for v in (1, 2):
                if v == 2:
                    _sub(_sub(m, "backup"), "duration", bar)
                if not voices[v]:
                    _measure_rest(m, bar, v)
                    continue
                for b0, blen in _beats(song, meter):
                    _write_beat(m, b0, blen, voices[v], ins, refs, hands, song_tick, problems,
                                v)
        song_tick += block.length * 3
    ET.indent(root)
    head = ('<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE score-partwise PUBLIC '
            '"-//Recordare//DTD MusicXML 4.0 Partwise//EN" '
            '"http://www.musicxml.org/dtds/partwise.dtd">\n')
    return (head + ET.tostring(root, encoding="unicode") + "\n").encode("utf-8"), problems


def _measure_rest(m, bar: int, voice: int) -> None:
    note = _sub(m, "note")
    _sub(note, "rest", measure="yes")
    _sub(note, "duration", bar)
    _sub(note, "voice", voice)


def _write_beat(m, b0: int, blen: int, by_tick, ins: _Instruments, refs, hands, song_tick,
                problems, voice: int = 1) -> None:
    """One beat of one voice: its notes and rests on the beat's grid, beamed together."""
    stem = "up" if voice == 1 else "down"
    pos = sorted(t - b0 for t in by_tick if b0 <= t < b0 + blen)
    unit, triplet = _grid(pos, blen)
    slots = blen // unit
    # Events: (slot, length in slots, chord or None for a rest)
    events = []
    occupied = {p // unit for p in pos}
    k = 0
    while k < slots:
        if k in occupied:
            length = 1
            if not triplet:  # a note lasts until the next one when the value exists
                while (k + length < slots and k + length not in occupied
                       and (length + 1) * unit in STRAIGHT):
                    length += 1
            events.append((k, length, by_tick[b0 + k * unit]))
            k += length
        else:
            length = 1
            if not triplet:
                while (k + length < slots and k + length not in occupied
                       and (length + 1) * unit in STRAIGHT):
                    length += 1
            events.append((k, length, None))
            k += length
    notes_in_beat = [e for e in events if e[2] is not None]
    beamable = [e for e in notes_in_beat if e[1] * unit < 24]
    for idx, (k, length, chord) in enumerate(events):
        dur = length * unit
        kind = STRAIGHT.get(dur, "32nd") if not triplet else TUPLET_TYPES[unit]
        typ, dots = kind if isinstance(kind, tuple) else (kind, 0)
        tdur = dur  # divisions are our ticks: the sounding length (3:2 already in it)
        tup = None
        if triplet:
            tup = "start" if idx == 0 else "stop" if idx == len(events) - 1 else None
        if chord is None:
            n = _sub(m, "note")
            _sub(n, "rest")
            _sub(n, "duration", tdur)
            _sub(n, "voice", voice)
            _sub(n, "type", typ)
            for _ in range(dots):
                _sub(n, "dot")
            _time_mod(n, triplet, unit, tup)
            continue
        chord = sorted(chord, key=lambda x: (ins.by_hid[x[0]][2], ins.by_hid[x[0]][1]))
        # grace notes first (a flam: one, a drag: two), then the chord
        for hid, note in chord:
            if note.grace:
                for _ in range(1 if note.grace == "flam" else 2):
                    g = _sub(m, "note")
                    _sub(g, "grace", slash="yes")
                    _unpitched(g, ins, hid)
                    _sub(g, "voice", voice)
                    _sub(g, "type", "eighth" if note.grace == "flam" else "16th")
                    _sub(g, "stem", stem)
                    _notehead(g, ins, hid, note, refs)
        beam = None
        beam_at = [e[0] for e in beamable]
        if len(beam_at) > 1 and k in beam_at:
            i = beam_at.index(k)
            beam = "begin" if i == 0 else "end" if i == len(beam_at) - 1 else "continue"
        tick = song_tick + b0 + k * unit
        hand = None
        for ci, (hid, note) in enumerate(chord):
            n = _sub(m, "note")
            if ci:
                _sub(n, "chord")
            _unpitched(n, ins, hid)
            _sub(n, "duration", tdur)
            _sub(n, "instrument", id=ins.by_hid[hid][0])
            _sub(n, "voice", voice)
            _sub(n, "type", typ)
            for _ in range(dots):
                _sub(n, "dot")
            _time_mod(n, triplet, unit, None)
            _sub(n, "stem", stem)
            _notehead(n, ins, hid, note, refs)
            if ci == 0 and beam:
                _sub(n, "beam", beam, number=1)
            nots = None
            if ci == 0 and tup:
                nots = _sub(n, "notations")
                _sub(nots, "tuplet", type=tup, bracket="yes")
            if note.velocity >= 110:
                nots = nots if nots is not None else _sub(n, "notations")
                _sub(_sub(nots, "articulations"), "accent")
            h = note.hand or hands.get((tick, hid))
            if h and refs[hid].hitpoint.kind not in FOOT_KINDS:
                hand = h if hand in (None, h) else "B"
        if hand:
            # the sticking under the chord: on its first note
            first = [e for e in m.findall("note") if e.find("chord") is None
                     and e.find("grace") is None][-1]
            lyr = _sub(first, "lyric", number=1, placement="below")
            _sub(lyr, "syllabic", "single")
            _sub(lyr, "text", {"R": "R", "L": "L", "B": "RL"}[hand])


def _time_mod(n, triplet: bool, unit: int, tup) -> None:
    if not triplet:
        return
    tm = _sub(n, "time-modification")
    _sub(tm, "actual-notes", 3)
    _sub(tm, "normal-notes", 2)
    if tup and n.find("rest") is not None:
        nots = _sub(n, "notations")
        _sub(nots, "tuplet", type=tup, bracket="yes")


def _unpitched(n, ins: _Instruments, hid: str) -> None:
    _iid, step, octv, _head, _pitch = ins.by_hid[hid]
    u = _sub(n, "unpitched")
    _sub(u, "display-step", step)
    _sub(u, "display-octave", octv)


def _notehead(n, ins: _Instruments, hid: str, note, refs) -> None:
    head = ins.by_hid[hid][3]
    ref = refs[hid]
    if ref.part.role == "hihat" and ref.hitpoint.kind not in FOOT_KINDS:
        own_open = ref.hitpoint.name in ("edge", "open")
        state = note.hihat or ("open" if own_open else "closed")
        head = "circle-x" if state in ("open", "half") else "x"
    attrs = {"parentheses": "yes"} if note.velocity <= 50 else {}
    _sub(n, "notehead", head, **attrs)
