"""MIDI drum files <-> songs.

    from core.formats import midi
    song, report = midi.read("groove.mid", kit)      # import; report.lines() says what
    midi.write(song, kit, "out.mid")                 # export (atomic)

Import: the drum hits (channel 10) are mapped to the kit's hitpoints by role
(``core.formats.drummap``), flams and drags found among the played strokes, every hit
quantised to the grid, and the song built bar by bar (``core.formats.builder``).

Quantisation: a file whose notes all sit exactly on our ticks (24 per quarter; any file
this program wrote) keeps them as they are. Human timing is snapped to the nearest place
of the musical grid: a 1/32 step, or, where the meter has triplet thirds, a 1/16-note
triplet (every 4 ticks; 1/8 triplets are among them). The median and worst distance
from a note's played time to its place are reported, in milliseconds.

Grace notes: a softer stroke on the same drum 4..45 ms (and less than 3/4 of a 1/32 step)
before another is a flam; two such within 90 ms are a drag. Our export writes them at
``GRACE_LEADS`` before the main note, which this finds again.

Hi-hat: the pedal controller (CC 4) says how far the hats are closed; an open hi-hat note
played with them at least ``HALF_CC`` closed is half-open. Export sends CC 4 = 0 before an
open note, ``HALF_OUT_CC`` before a half-open one, 127 before a closed one. GM's note is
the sound (42 closed, 46 open), not where the stick met the hats: export also sends the
place on CC 16 (``midifile.HIHAT_PLACE_CC``) and marks the file, and import reads it back
from marked files, so a closed edge stroke stays on the edge.

Velocity: ours run 1..128, MIDI's 1..127; a 128 goes out as 127 with the High Resolution
Velocity Prefix (CC 88) and comes back as 128 (``midifile.VELOCITY_LSB_CC``).
"""
from __future__ import annotations

from pathlib import Path

from core.atomic import write_bytes_atomic
from core.formats.builder import TICKS_PER_QUARTER, Placing, Report, TooLong, build_song
from core.formats.drummap import MAPS, KitMap, Sound, guess_map
from core.formats.midifile import MidiError, OutNote
from core.formats.midifile import read as read_file
from core.formats.midifile import write as write_file
from core.song.model import GRACE_LEADS, SUPPORTED_METERS, TEMPO_RANGE, Meter, Song

FLAM_MIN_S = 0.004
FLAM_MAX_S = 0.045
DRAG_MAX_S = 0.090
HALF_CC = 40
HALF_OUT_CC = 64
EXACT = 1e-6  # ticks: a note this close to one of our ticks was written on it

__all__ = ["MidiError", "read", "write"]


def read(path: str | Path, kit, pitch_map: str = "auto") -> tuple[Song, Report]:
    """Import a MIDI file onto ``kit``; ``pitch_map``: "gm", "td11" or "auto" (TD-11 when
    the file holds its hi-hat edge notes 22/26, else General MIDI)."""
    path = Path(path)
    perf = read_file(path)
    report = Report(path.name, notes_in=len(perf.hits) + perf.other_channels)
    if perf.other_channels:
        report.issues.append(_issue_other(perf.other_channels))
    name = guess_map(h.pitch for h in perf.hits) if pitch_map == "auto" else pitch_map
    if name not in MAPS:
        raise MidiError(f"unknown pitch map {pitch_map!r} (gm, td11 or auto)", path)
    pmap = MAPS[name]
    label = "Roland TD-11 (Groove MIDI Dataset)" if name == "td11" else "General MIDI"
    report.remarks.append(f"pitch map: {label}")
    _, meters = _meters(perf, path, report)
    tempo = _tempo(perf, report)
    kmap = KitMap(kit)
    # Map every hit to a hitpoint (or report it).
    mapped = []
    for h in perf.hits:
        snd = pmap.get(h.pitch)
        if snd is None:
            report.issues.append(_issue(h, f"note {h.pitch}", "not a drum of the pitch map"))
            continue
        if snd.role == "hihat" and snd.hihat == "open" and h.cc4 is not None \
                and h.cc4 >= HALF_CC:
            snd = Sound(snd.role, snd.which, snd.art, "half", snd.name + " half-open")
        if perf.ours and snd.role == "hihat" and snd.art != "pedal" and h.place is not None:
            snd = Sound(snd.role, snd.which, "edge" if h.place >= 64 else "bow", snd.hihat,
                        snd.name, exact=True)
        target = kmap.target(snd)
        if target is None:
            report.issues.append(_issue(h, snd.name or f"note {h.pitch}",
                                        "the kit has nothing to play it on"))
            continue
        if target.substitute:
            report.substitutions[target.substitute] += 1
        mapped.append((h, snd, target))
    mapped.sort(key=lambda m: (m[0].seconds, m[0].pitch))
    graces = _find_graces(mapped, kit, perf)
    exact = all(abs(h.beats * TICKS_PER_QUARTER - round(h.beats * TICKS_PER_QUARTER)) < EXACT
                for i, (h, _, _) in enumerate(mapped) if i not in graces.consumed)
    placings = []
    for i, (h, snd, target) in enumerate(mapped):
        if i in graces.consumed:
            continue
        t = h.beats * TICKS_PER_QUARTER
        q = round(t) if exact else _snap(t, meters_at(meters, t).allows_offsets)
        if q % 3 == 2 and _bar_line_after(q, meters):
            q += 1  # a third before a bar line is the bar line (a block cannot start early)
        report.errors_ms.append(abs(q - t) * 60.0 / (perf.bpm_at(h.beats) * TICKS_PER_QUARTER)
                                * 1000.0)
        grace = graces.kind.get(i)
        placings.append(Placing(q, target.hitpoint, min(128, max(1, h.velocity)), target.hihat,
                                grace, h.seconds, snd.name or f"note {h.pitch}",
                                1 + {"flam": 1, "drag": 2}.get(grace or "", 0)))
    title = perf.title if perf.title and perf.title != "Midi Drums" else path.stem
    try:
        song = build_song(kit, placings, meters, tempo, title, report)
    except TooLong as exc:
        raise MidiError(f"too long to import: {exc}", path) from None
    assert report.placed + report.reported == report.notes_in, "a note was lost"
    return song, report


def _issue(h, what: str, reason: str):
    from core.formats.builder import Issue

    return Issue(h.seconds, f"beat {h.beats + 1:.2f}", what, reason)


def _issue_other(n: int):
    from core.formats.builder import Issue

    return Issue(0.0, "whole file", "notes on other channels",
                 "not percussion (channel 10 only)", n)


def meters_at(meters: list[tuple[int, Meter]], tick: float) -> Meter:
    m = meters[0][1]
    for t, mm in meters:
        if t <= tick + 0.5:
            m = mm
    return m


def _bar_line_after(q: int, meters) -> bool:
    from core.formats.builder import bar_starts

    starts, _ = bar_starts(meters, q + 1)
    return (q + 1) in starts


def _snap(t: float, offsets: bool) -> int:
    """The nearest place of the musical grid (ties: the straight 1/32 step)."""
    straight = round(t / 3) * 3
    if not offsets:
        return straight
    trip = round(t / 4) * 4
    return trip if abs(trip - t) < abs(straight - t) - 1e-9 else straight


def _meters(perf, path, report) -> tuple[Meter, list[tuple[int, Meter]]]:
    out: list[tuple[int, Meter]] = []
    for beats, num, den in perf.meters:
        tick = round(beats * TICKS_PER_QUARTER)
        if (num, den) not in SUPPORTED_METERS:
            supported = " ".join(f"{a}/{b}" for a, b in SUPPORTED_METERS)
            if not out:
                raise MidiError(f"time signature {num}/{den} is not supported "
                                f"(supported: {supported})", path, f"beat {beats + 1:g}")
            report.remarks.append(f"time signature {num}/{den} at beat {beats + 1:g} is not "
                                  f"supported: kept {out[-1][1]}")
            continue
        m = Meter(num, den)
        if out and out[-1][0] == tick:
            out[-1] = (tick, m)
        elif not out or out[-1][1] != m:
            out.append((tick, m))
    if out[0][0] != 0:
        out.insert(0, (0, out[0][1]))
    if len(out) > 1:
        report.remarks.append("meter changes: " + ", ".join(
            f"{m} at beat {t / TICKS_PER_QUARTER + 1:g}" for t, m in out[1:])
            + f" (the song is in {out[0][1]}; other bars become blocks of their own length)")
    return out[0][1], out


def _tempo(perf, report) -> float:
    """The tempo held longest (a song has one tempo; changes are reported)."""
    end = max((h.beats for h in perf.hits), default=0.0) + 1
    spans: dict[float, float] = {}
    for i, (b, bpm) in enumerate(perf.tempos):
        nb = perf.tempos[i + 1][0] if i + 1 < len(perf.tempos) else max(end, b)
        spans[round(bpm, 2)] = spans.get(round(bpm, 2), 0.0) + max(0.0, min(nb, end) - b)
    used = [round(bpm, 2) for b, bpm in perf.tempos if b < end]
    if not perf.hits:
        used = [round(perf.tempos[-1][1], 2)]
    bpm = max(spans, key=lambda k: (spans[k], k in used)) if spans else 120.0
    distinct = sorted(set(used))
    if len(distinct) > 1:
        report.remarks.append(
            f"{len(used) - 1} tempo changes ({distinct[0]:g}..{distinct[-1]:g} BPM): the song "
            f"plays at {bpm:g} BPM throughout (one tempo per song); the grid follows the beats")
    lo, hi = TEMPO_RANGE
    if not lo <= bpm <= hi:
        report.remarks.append(f"tempo {bpm:g} BPM is outside {lo:g}..{hi:g}: set to the limit")
        bpm = min(hi, max(lo, bpm))
    return float(bpm)


class _Graces:
    def __init__(self) -> None:
        self.kind: dict[int, str] = {}  # index of a main note -> "flam" / "drag"
        self.consumed: set[int] = set()  # indices that became grace notes


def _find_graces(mapped, kit, perf) -> _Graces:
    """Softer strokes just before another on the same drum (stick hitpoints only)."""
    from core.kit.catalog import STICK_KINDS

    kinds = {r.id: r.hitpoint.kind for r in kit.hitpoints()}
    by_part: dict[str, list[int]] = {}
    for i, (_, _, target) in enumerate(mapped):
        if kinds.get(target.hitpoint) in STICK_KINDS:
            by_part.setdefault(target.hitpoint.split("/")[0], []).append(i)
    g = _Graces()
    for idx in by_part.values():
        for k in range(len(idx) - 1, 0, -1):  # latest first: a drag's main note claims both
            i = idx[k]
            if i in g.consumed or i in g.kind:
                continue
            h = mapped[i][0]
            step_s = 60.0 / perf.bpm_at(h.beats) / 8
            limit = min(FLAM_MAX_S, 0.75 * step_s)
            chain = []
            for j in (idx[k - 1], idx[k - 2] if k >= 2 else None):
                if j is None or j in g.consumed or j in g.kind:
                    break
                p = mapped[j][0]
                nxt = mapped[chain[-1]][0] if chain else h
                gap = nxt.seconds - p.seconds
                if not (FLAM_MIN_S <= gap <= limit) or p.velocity > h.velocity \
                        or h.seconds - p.seconds > DRAG_MAX_S:
                    break
                chain.append(j)
            if chain:
                g.kind[i] = "flam" if len(chain) == 1 else "drag"
                g.consumed.update(chain)
    return g


# ---- export -----------------------------------------------------------------------------

def notes_of(song: Song, kit) -> tuple[list[OutNote], list[str]]:
    """Every note of the song as MIDI notes (grace notes at their lead before the main
    note), and what could not be written."""
    kmap = KitMap(kit)
    refs = {r.id: r for r in kit.hitpoints()}
    out: list[OutNote] = []
    skipped: list[str] = []
    start = 0
    beats_per_s = song.tempo / 60.0
    for bi, block in enumerate(song.blocks):
        for (hid, step), note in sorted(block.notes.items(), key=lambda x: (x[0][1], x[0][0])):
            ref = refs.get(hid)
            pitch = kmap.pitch(hid, note.hihat) if ref is not None else None
            if pitch is None:
                skipped.append(f"block {bi + 1} step {step}: {hid} has no General MIDI note")
                continue
            cc4 = place = None
            if ref.part.role == "hihat":
                if pitch == 46:
                    cc4 = HALF_OUT_CC if note.hihat == "half" else 0
                else:
                    cc4 = 127
                where = kmap.hihat_place(hid)
                place = None if where is None else 127 if where == "edge" else 0
            beats = ((start + step) * 3 + note.offset) / TICKS_PER_QUARTER
            out.append(OutNote(beats, pitch, note.velocity, cc4, place))
            if note.grace:
                from core.song.model import GRACE_VELOCITY

                vel = max(1, round(note.velocity * GRACE_VELOCITY))
                for lead in GRACE_LEADS[note.grace]:
                    out.append(OutNote(max(0.0, beats - lead * beats_per_s), pitch, vel, cc4,
                                       place))
        start += block.length
    return out, skipped


def write(song: Song, kit, path: str | Path) -> list[str]:
    """Export ``song`` as a type-0 General MIDI drum file (atomic). Returns warnings."""
    notes, skipped = notes_of(song, kit)
    data = write_file(path, notes, float(song.tempo),
                      (song.meter.numerator, song.meter.denominator), song.title)
    write_bytes_atomic(path, data)
    return skipped
