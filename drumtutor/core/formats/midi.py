"""MIDI drum files <-> songs.

    from drumtutor.core.formats import midi
    song, report = midi.read("groove.mid", kit)      # import; report.lines() says what
    midi.write(song, kit, "out.mid")                 # export (atomic)

Import: the drum hits (channel 10) are mapped to the kit's hitpoints by role
(``drumtutor.core.formats.drummap``), flams and drags found among the played strokes, every hit
quantised to the grid, and the song built bar by bar (``drumtutor.core.formats.builder``).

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

from drumtutor.core.base.atomic import write_bytes_atomic
from drumtutor.core.formats.builder import TICKS_PER_QUARTER, Placing, Report, TooLong, build_song
from drumtutor.core.formats.drummap import MAPS, KitMap, Sound, guess_map
from drumtutor.core.formats.midifile import MidiError, OutNote
from drumtutor.core.formats.midifile import read as read_file
from drumtutor.core.formats.midifile import write as write_file
from drumtutor.core.song.model import GRACE_LEADS, SUPPORTED_METERS, TEMPO_RANGE, Meter, Song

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
    first_meter, meters = _meters(perf, path, report)
    tempo = _tempo(perf, report)
    song_meter, tempo = _song_own(perf, first_meter, tempo)
    tempos = _tempo_changes(perf, tempo, report)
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
    graces = _find_graces(mapped, kit, perf, lambda t: _grid_tick(t, meters))
    exact = all(abs(h.beats * TICKS_PER_QUARTER - round(h.beats * TICKS_PER_QUARTER)) < EXACT
                for i, (h, _, _) in enumerate(mapped) if i not in graces.consumed)
    placings = []
    for i, (h, snd, target) in enumerate(mapped):
        if i in graces.consumed:
            continue
        t = h.beats * TICKS_PER_QUARTER
        q = round(t) if exact else _snap(t, meters_at(meters, t).allows_offsets)
        if q % 3 == 2 and _bar_line_after(q, meters, path):
            q += 1  # a third before a bar line is the bar line (a block cannot start early)
        report.errors_ms.append(abs(q - t) * 60.0 / (perf.bpm_at(h.beats) * TICKS_PER_QUARTER)
                                * 1000.0)
        grace = graces.kind.get(i)
        placings.append(Placing(q, target.hitpoint, min(128, max(1, h.velocity)), target.hihat,
                                grace, h.seconds, snd.name or f"note {h.pitch}",
                                1 + {"flam": 1, "drag": 2}.get(grace or "", 0)))
    title = perf.title if perf.title and perf.title != "Midi Drums" else path.stem
    try:
        # Our files (since they say the song's own tempo) end where the song ends.
        end_tick = (round(perf.end_beats * TICKS_PER_QUARTER)
                    if perf.ours and perf.song_text and perf.end_beats is not None else None)
        song = build_song(kit, placings, meters, tempo, title, report, end_tick, tempos,
                          song_meter, end_exact=end_tick is not None)
    except TooLong as exc:
        raise MidiError(f"too long to import: {exc}", path) from None
    assert report.placed + report.reported == report.notes_in, "a note was lost"
    return song, report


def _issue(h, what: str, reason: str):
    from drumtutor.core.formats.builder import Issue

    return Issue(h.seconds, f"beat {h.beats + 1:.2f}", what, reason)


def _issue_other(n: int):
    from drumtutor.core.formats.builder import Issue

    return Issue(0.0, "whole file", "notes on other channels",
                 "not percussion (channel 10 only)", n)


def meters_at(meters: list[tuple[int, Meter]], tick: float) -> Meter:
    m = meters[0][1]
    for t, mm in meters:
        if t <= tick + 0.5:
            m = mm
    return m


def _bar_line_after(q: int, meters, path) -> bool:
    from drumtutor.core.formats.builder import bar_starts

    try:
        starts, _ = bar_starts(meters, q + 1)
    except TooLong as exc:  # a note past the bar limit (found by fuzzing)
        raise MidiError(f"too long to import: {exc}", path) from None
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
        else:  # the same meter again is kept too: a bar starts there (after a short one)
            out.append((tick, m))
    if out[0][0] != 0:
        out.insert(0, (0, out[0][1]))
    changes = [(t, m) for i, (t, m) in enumerate(out) if i and m != out[i - 1][1]]
    if changes:
        report.remarks.append("meter changes: " + ", ".join(
            f"{m} at beat {t / TICKS_PER_QUARTER + 1:g}" for t, m in changes)
            + f" (kept: the bars from each are blocks in that meter; the song is in "
              f"{out[0][1]})")
    return out[0][1], out


def _song_own(perf, meter: Meter, tempo: float) -> tuple[Meter, float]:
    """The song's own meter and tempo: as our files say them (``SONG_PREFIX``), else the
    first meter and the tempo held longest."""
    if not perf.ours or not perf.song_text:
        return meter, tempo
    words = perf.song_text.split()
    try:
        i, j = words.index("tempo"), words.index("meter")
        own_tempo, own_meter = float(words[i + 1]), Meter.parse(words[j + 1])
    except (ValueError, IndexError):
        return meter, tempo
    lo, hi = TEMPO_RANGE
    if (own_meter.numerator, own_meter.denominator) not in SUPPORTED_METERS \
            or not lo <= own_tempo <= hi:
        return meter, tempo
    return own_meter, own_tempo


def _tempo_changes(perf, song_tempo: float, report) -> list[tuple[int, float]]:
    """(tick, BPM) where each tempo takes effect, from the first: the blocks are split at
    them and each plays at its own. BPM to 0.01 (MIDI keeps microseconds per quarter); a
    change off the 1/32 grid is moved to the nearest step (said in the report)."""
    lo, hi = TEMPO_RANGE
    out: list[tuple[int, float]] = []
    moved = 0
    for beats, bpm in perf.tempos:
        t = beats * TICKS_PER_QUARTER
        tick = round(t / 3) * 3
        moved += abs(tick - t) > EXACT
        bpm = min(hi, max(lo, round(bpm, 2)))
        if abs(bpm - song_tempo) <= 0.01:  # the song's, as microseconds per quarter keep it
            bpm = song_tempo
        if out and out[-1][0] == tick:
            out[-1] = (tick, bpm)
        elif not out or out[-1][1] != bpm:
            out.append((tick, bpm))
    if not out or out[0][0] != 0:
        out.insert(0, (0, song_tempo if not out else out[0][1]))
    if moved:
        report.remarks.append(f"{moved} tempo change(s) off the 1/32 grid: moved to the "
                              "nearest step")
    return out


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
            f"{len(used) - 1} tempo changes ({distinct[0]:g}..{distinct[-1]:g} BPM): kept, the "
            f"blocks split at them, each at its tempo; the song's tempo is {bpm:g} BPM (held "
            f"longest)")
    lo, hi = TEMPO_RANGE
    if not lo <= bpm <= hi:
        report.remarks.append(f"tempo {bpm:g} BPM is outside {lo:g}..{hi:g}: set to the limit")
        bpm = min(hi, max(lo, bpm))
    return float(bpm)


class _Graces:
    def __init__(self) -> None:
        self.kind: dict[int, str] = {}  # index of a main note -> "flam" / "drag"
        self.consumed: set[int] = set()  # indices that became grace notes


def _grid_tick(t: float, meters) -> int:
    """Where a hit at tick ``t`` lands on the song's grid (our own files: on their tick)."""
    if abs(t - round(t)) < EXACT:
        return round(t)
    return _snap(t, meters_at(meters, t).allows_offsets)


def _find_graces(mapped, kit, perf, grid_tick) -> _Graces:
    """Softer strokes just before another on the same drum (stick hitpoints only).

    A gap counts as a grace's when it is one as played or as it lands on the grid: two
    strokes 53 ms apart that the grid puts 42 ms apart are written as a flam, since a file
    exported from the song plays them 42 ms apart and a second import must read the same
    song (``grid_tick``: a hit's tick on the grid)."""
    from drumtutor.core.kit.catalog import STICK_KINDS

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
                tick_s = step_s / 3
                grid_gap = (grid_tick(nxt.beats * TICKS_PER_QUARTER)
                            - grid_tick(p.beats * TICKS_PER_QUARTER)) * tick_s
                grid_span = (grid_tick(h.beats * TICKS_PER_QUARTER)
                             - grid_tick(p.beats * TICKS_PER_QUARTER)) * tick_s
                if gap < FLAM_MIN_S or min(gap, grid_gap) > limit or p.velocity > h.velocity \
                        or min(h.seconds - p.seconds, grid_span) > DRAG_MAX_S:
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
    for bi, block in enumerate(song.blocks):
        beats_per_s = song.tempo_of(bi) / 60.0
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
                from drumtutor.core.song.model import GRACE_VELOCITY

                vel = max(1, round(note.velocity * GRACE_VELOCITY))
                for lead in GRACE_LEADS[note.grace]:
                    out.append(OutNote(max(0.0, beats - lead * beats_per_s), pitch, vel, cc4,
                                       place))
        start += block.length
    return out, skipped


def changes_of(song: Song) -> tuple[list[tuple[float, float]], list[tuple[float, int, int]]]:
    """The tempo changes (beats, BPM) and meter events (beats, num, den) after the song's
    first: where a block's tempo differs from the block before, and where a block's meter
    differs or the block before was shorter than its bar (a bar starts again there)."""
    tempos: list[tuple[float, float]] = []
    meters: list[tuple[float, int, int]] = []
    start = 0
    for bi, block in enumerate(song.blocks):
        if bi:
            beats = start * 3 / TICKS_PER_QUARTER
            if song.tempo_of(bi) != song.tempo_of(bi - 1):
                tempos.append((beats, song.tempo_of(bi)))
            m, prev = song.meter_of(bi), song.meter_of(bi - 1)
            if m != prev or song.blocks[bi - 1].length < prev.bar_steps:
                meters.append((beats, m.numerator, m.denominator))
        start += block.length
    return tempos, meters


def write(song: Song, kit, path: str | Path) -> list[str]:
    """Export ``song`` as a type-0 General MIDI drum file (atomic): each block's tempo
    and meter as tempo and time-signature changes, the song's own in a text event (so
    the file imports back to the same song). Returns warnings."""
    notes, skipped = notes_of(song, kit)
    tempos, meters = changes_of(song)
    m0 = song.meter_of(0) if song.blocks else song.meter
    data = write_file(path, notes, song.tempo_of(0) if song.blocks else float(song.tempo),
                      (m0.numerator, m0.denominator), song.title,
                      tempo_changes=tempos, meter_changes=meters,
                      song_text=f"tempo {float(song.tempo)!r} meter {song.meter}",
                      end_beats=song.length_steps * 3 / TICKS_PER_QUARTER)
    write_bytes_atomic(path, data)
    return skipped
