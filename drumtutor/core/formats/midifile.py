"""A MIDI file's drum hits, tempo map and meters (read with mido), and a drum track written.

Positions stay musical: a hit's place is counted in quarter notes from the start
(``beats``), which do not depend on tempo; seconds come from the tempo map.
"""
from __future__ import annotations

import bisect
from dataclasses import dataclass, field
from pathlib import Path

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.base.limits import (
    MAX_METER_CHANGES,
    MAX_MIDI_BYTES,
    MAX_NOTES,
    MAX_TEMPO_CHANGES,
    check_count,
    check_file_size,
)

DRUM_CHANNEL = 9  # MIDI channel 10, counted from 0
HIHAT_PEDAL_CC = 4  # foot controller: how far the hi-hat is closed (0 open .. 127 closed)
# MIDI's High Resolution Velocity Prefix: the low 7 bits of the next note-on's velocity on
# that channel. Our velocities run 1..128 and MIDI's 1..127: a 128 is written as 127 with
# this prefix at 127 (127 + 127/128), so it reads back as 128 and plays as 127 elsewhere.
VELOCITY_LSB_CC = 88
# General Purpose Controller 1: where the stick meets the hi-hat (0 the bow, 127 the edge),
# which GM cannot say (its notes are the sound: 42 closed, 46 open). Players ignore it; our
# import reads it from files that carry MARKER, so a closed edge stroke comes back as one.
HIHAT_PLACE_CC = 16
PER_NOTE_CCS = (VELOCITY_LSB_CC, HIHAT_PLACE_CC)
MARKER = "drumtutor: CC 16 is the hi-hat stick place (0 bow, 127 edge)"
# Our files also say the song's own tempo and meter (blocks may have their own, written as
# tempo and meter changes): "drumtutor: song tempo 97 meter 4/4".
SONG_PREFIX = "drumtutor: song "
DEFAULT_TEMPO_US = 500000  # 120 BPM, MIDI's default


class MidiError(DrumtutorError):
    """A MIDI file that cannot be read."""


@dataclass
class Hit:
    beats: float  # quarter notes from the start
    seconds: float
    pitch: int
    velocity: int
    channel: int
    cc4: int | None  # the hi-hat pedal controller's last value on that channel
    place: int | None = None  # the hi-hat place controller's last value (HIHAT_PLACE_CC)


@dataclass
class Performance:
    ticks_per_beat: int
    hits: list[Hit] = field(default_factory=list)
    tempos: list[tuple[float, float]] = field(default_factory=list)  # (beats, BPM)
    meters: list[tuple[float, int, int]] = field(default_factory=list)  # (beats, num, den)
    title: str = ""
    ours: bool = False  # written by drumtutor (its marker text event)
    song_text: str = ""  # our files: "tempo 97 meter 4/4" (the song's own, SONG_PREFIX)
    end_beats: float | None = None  # where the track ends (its end_of_track)
    other_channels: int = 0  # notes that are not percussion (not channel 10)

    def bpm_at(self, beats: float) -> float:
        # by bisection on the changes themselves: called for every hit, so a file with
        # 10^5 tempo changes must not cost a list of them per call
        i = bisect.bisect_right(self.tempos, beats + 1e-9, key=lambda c: c[0]) - 1
        return self.tempos[max(i, 0)][1] if self.tempos else 120.0


def read(path: str | Path) -> Performance:
    """Every note-on (velocity > 0) with its place, the tempo and meter changes."""
    import mido

    path = Path(path)
    # mido holds every event as an object (10^6 notes: ~15 s and 270 MiB): the size first
    check_file_size(path, MAX_MIDI_BYTES, MidiError)
    try:
        mf = mido.MidiFile(str(path), clip=True)
    except FileNotFoundError:
        raise MidiError("file not found", path) from None
    except (OSError, EOFError, ValueError, KeyError, IndexError, TypeError,
            mido.midifiles.meta.KeySignatureError) as exc:
        raise MidiError(f"not a readable MIDI file ({exc or type(exc).__name__})", path) from None
    if mf.type == 2:
        raise MidiError("MIDI type 2 (independent patterns) is not supported", path)
    tpb = mf.ticks_per_beat
    if not tpb or tpb <= 0:
        raise MidiError("SMPTE time division is not supported (needs ticks per beat)", path)
    perf = Performance(tpb)
    events = []  # (tick, order, msg): meta first at a tick, then controllers, then notes
    for ti, track in enumerate(mf.tracks):
        tick = 0
        for msg in track:
            tick += msg.time
            # A velocity prefix and a stick place stay just before their note (the same
            # order as the notes); the other controllers come before every note of a tick.
            order = 0 if msg.is_meta else 2 if (
                msg.type == "control_change" and msg.control in PER_NOTE_CCS) else (
                1 if msg.type == "control_change" else 2)
            events.append((tick, order, ti, msg))
    events.sort(key=lambda e: (e[0], e[1], e[2]))
    tempo_us, last_tick, seconds = DEFAULT_TEMPO_US, 0, 0.0
    cc4: dict[int, int] = {}
    lsb: dict[int, int] = {}  # a velocity prefix waiting for its note, by channel
    place: dict[int, int] = {}
    perf.tempos.append((0.0, 60e6 / DEFAULT_TEMPO_US))
    for tick, _, _, msg in events:
        seconds += (tick - last_tick) / tpb * tempo_us / 1e6
        last_tick = tick
        beats = tick / tpb
        if msg.type == "set_tempo":
            if msg.tempo <= 0:  # a broken file; MIDI has no tempo 0
                continue
            tempo_us = msg.tempo
            bpm = 60e6 / msg.tempo
            if perf.tempos and abs(perf.tempos[-1][0] - beats) < 1e-9:
                perf.tempos[-1] = (beats, bpm)
            else:
                perf.tempos.append((beats, bpm))
        elif msg.type == "time_signature" and msg.denominator > 0:
            perf.meters.append((beats, msg.numerator, msg.denominator))
        elif msg.type == "track_name" and not perf.title and msg.name.strip():
            perf.title = msg.name.strip()
        elif msg.type == "text" and msg.text == MARKER:
            perf.ours = True
        elif msg.type == "text" and msg.text.startswith(SONG_PREFIX):
            perf.song_text = msg.text[len(SONG_PREFIX):]
        elif msg.type == "end_of_track":
            perf.end_beats = max(perf.end_beats or 0.0, beats)
        elif msg.type == "control_change" and msg.control == HIHAT_PEDAL_CC:
            cc4[msg.channel] = msg.value
        elif msg.type == "control_change" and msg.control == HIHAT_PLACE_CC:
            place[msg.channel] = msg.value
        elif msg.type == "control_change" and msg.control == VELOCITY_LSB_CC:
            lsb[msg.channel] = msg.value
        elif msg.type == "note_on" and msg.velocity > 0:
            low = lsb.pop(msg.channel, 0)
            if msg.channel != DRUM_CHANNEL:
                perf.other_channels += 1
                continue
            velocity = min(128, msg.velocity + (1 if low >= 64 else 0))
            perf.hits.append(Hit(beats, seconds, msg.note, velocity, msg.channel,
                                 cc4.get(msg.channel), place.get(msg.channel)))
    if not perf.meters:
        perf.meters.append((0.0, 4, 4))
    check_count(len(perf.hits), MAX_NOTES, "drum notes for one song (split the file)", path)
    check_count(len(perf.tempos), MAX_TEMPO_CHANGES, "tempo changes", path)
    check_count(len(perf.meters), MAX_METER_CHANGES, "meter changes", path)
    return perf


@dataclass
class OutNote:
    beats: float  # quarter notes from the start
    pitch: int
    velocity: int  # 1..128 (128: 127 with a velocity prefix)
    cc4: int | None = None  # hi-hat pedal position to send just before (None: none)
    place: int | None = None  # hi-hat stick place to send just before (None: none)


def write(path: str | Path, notes: list[OutNote], bpm: float, meter: tuple[int, int],
          title: str, ticks_per_beat: int = 480, note_len: int = 60,
          tempo_changes: list[tuple[float, float]] = (),
          meter_changes: list[tuple[float, int, int]] = (),
          song_text: str | None = None, end_beats: float | None = None) -> bytes:
    """A type-0 MIDI file: tempo, meter, track name and the notes on channel 10; each note
    lasts ``note_len`` ticks or until just before the next hit of its pitch. Returns the
    bytes (the caller writes them atomically). ``tempo_changes`` (beats, BPM) and
    ``meter_changes`` (beats, num, den) after the first; ``song_text``: the song's own
    tempo and meter (SONG_PREFIX); ``end_beats``: where the track ends."""
    import io

    import mido

    tpb = ticks_per_beat
    timed = sorted(((round(n.beats * tpb), n) for n in notes), key=lambda x: (x[0], x[1].pitch))
    msgs: list[tuple[int, int, object]] = []  # (tick, order, message)
    num, den = meter
    # MIDI's text events are Latin-1 (as mido writes them): a title beyond it (a bidi
    # control, an emoji) ended the export in a UnicodeEncodeError; it keeps what Latin-1
    # can say, with "?" for the rest.
    name = title.encode("latin-1", "replace").decode("latin-1")
    msgs.append((0, 0, mido.MetaMessage("track_name", name=name)))
    msgs.append((0, 0, mido.MetaMessage("text", text=MARKER)))
    msgs.append((0, 0, mido.MetaMessage("set_tempo", tempo=round(60e6 / bpm))))
    msgs.append((0, 0, mido.MetaMessage("time_signature", numerator=num, denominator=den,
                                        clocks_per_click=24, notated_32nd_notes_per_beat=8)))
    if song_text:
        msgs.append((0, 0, mido.MetaMessage("text", text=SONG_PREFIX + song_text)))
    for beats, t_bpm in tempo_changes:
        msgs.append((round(beats * tpb), 0, mido.MetaMessage("set_tempo",
                                                             tempo=round(60e6 / t_bpm))))
    for beats, n_, d_ in meter_changes:
        msgs.append((round(beats * tpb), 0, mido.MetaMessage(
            "time_signature", numerator=n_, denominator=d_, clocks_per_click=24,
            notated_32nd_notes_per_beat=8)))
    next_same: dict[int, list[int]] = {}
    for t, n in timed:
        next_same.setdefault(n.pitch, []).append(t)
    last_cc4 = last_place = None
    for t, n in timed:
        if n.cc4 is not None and n.cc4 != last_cc4:
            msgs.append((t, 1, mido.Message("control_change", channel=DRUM_CHANNEL,
                                            control=HIHAT_PEDAL_CC, value=n.cc4)))
            last_cc4 = n.cc4
        if n.place is not None and n.place != last_place:
            msgs.append((t, 3, mido.Message("control_change", channel=DRUM_CHANNEL,
                                            control=HIHAT_PLACE_CC, value=n.place)))
            last_place = n.place
        later = [u for u in next_same[n.pitch] if u > t]
        length = max(1, min(note_len, (later[0] - t - 1) if later else note_len))
        vel = max(1, min(128, int(n.velocity)))
        if vel > 127:  # the prefix just before its note (the sort keeps insertion order)
            msgs.append((t, 3, mido.Message("control_change", channel=DRUM_CHANNEL,
                                            control=VELOCITY_LSB_CC, value=127)))
            vel = 127
        msgs.append((t, 3, mido.Message("note_on", channel=DRUM_CHANNEL, note=n.pitch,
                                        velocity=vel)))
        msgs.append((t + length, 2, mido.Message("note_off", channel=DRUM_CHANNEL,
                                                 note=n.pitch, velocity=0)))
    msgs.sort(key=lambda m: (m[0], m[1]))
    track = mido.MidiTrack()
    now = 0
    for t, _, msg in msgs:
        track.append(msg.copy(time=t - now))
        now = t
    end = round(end_beats * tpb) if end_beats is not None else now
    track.append(mido.MetaMessage("end_of_track", time=max(0, end - now)))
    mf = mido.MidiFile(type=0, ticks_per_beat=tpb)
    mf.tracks.append(track)
    buf = io.BytesIO()
    mf.save(file=buf)
    return buf.getvalue()
