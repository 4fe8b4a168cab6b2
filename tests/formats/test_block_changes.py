"""Tempo and meter changes through the interchange formats: a MIDI file's tempo and meter
changes become blocks with those tempos and meters and are written back (a file round
trips); MusicXML says them where they happen and music21 reads the same times back;
GrooveScribe (one TimeSig and Tempo per groove) says in one line what it cannot write."""
from __future__ import annotations

from fractions import Fraction

import mido
import pytest

from drumtutor.core.formats import groovescribe, midi, musicxml
from drumtutor.core.song.model import Block, Meter, Note, Song
from drumtutor.core.timeline.strokes import strokes
from tests.model.test_blocks import sectioned


def _changing_midi(path, tpb: int = 480) -> None:
    """Kick on every quarter for 11 beats: two bars of 4/4 at 100 BPM, then 120 BPM and one
    bar of 3/4, then a bar of 4/4 (still at 120) — written with mido, as another program
    would (no drumtutor marker)."""
    track = mido.MidiTrack()
    events = [(0, mido.MetaMessage("set_tempo", tempo=600000)),
              (0, mido.MetaMessage("time_signature", numerator=4, denominator=4)),
              (8 * tpb, mido.MetaMessage("set_tempo", tempo=500000)),
              (8 * tpb, mido.MetaMessage("time_signature", numerator=3, denominator=4)),
              (11 * tpb, mido.MetaMessage("time_signature", numerator=4, denominator=4))]
    for b in range(15):
        events.append((b * tpb, mido.Message("note_on", channel=9, note=36, velocity=100)))
        events.append((b * tpb + 60, mido.Message("note_off", channel=9, note=36, velocity=0)))
    events.sort(key=lambda e: (e[0], not e[1].is_meta, e[1].type == "note_on"))
    now = 0
    for t, m in events:
        track.append(m.copy(time=t - now))
        now = t
    mf = mido.MidiFile(type=0, ticks_per_beat=tpb)
    mf.tracks.append(track)
    mf.save(str(path))


def test_midi_tempo_and_meter_changes_become_blocks_and_go_back(default_kit, tmp_path):
    src = tmp_path / "changes.mid"
    _changing_midi(src)
    song, report = midi.read(src, default_kit)
    assert report.reported == 0 and report.placed == 15
    assert [b.length for b in song.blocks] == [32, 32, 24, 32]
    assert [song.tempo_of(i) for i in range(4)] == [100.0, 100.0, 120.0, 120.0]
    assert [str(song.meter_of(i)) for i in range(4)] == ["4/4", "4/4", "3/4", "4/4"]
    assert song.meter == Meter(4, 4)
    text = "\n".join(report.lines())
    assert "kept, the blocks split at them" in text and "3/4 at beat 9" in text
    # Played, the kicks land where the file has them (each block at its tempo).
    times = [s.time for s in strokes(default_kit, song)]
    want = [b * 0.6 for b in range(8)] + [4.8 + b * 0.5 for b in range(7)]
    assert times == pytest.approx(want, abs=1e-9)
    # Exported and imported again: the same song, block for block.
    out = tmp_path / "back.mid"
    assert midi.write(song, default_kit, out) == []
    back, report2 = midi.read(out, default_kit)
    assert back == song and report2.reported == 0
    kinds = [m.type for m in mido.MidiFile(str(out)).tracks[0] if m.is_meta]
    assert kinds.count("set_tempo") == 2 and kinds.count("time_signature") == 3


def test_a_song_with_sections_round_trips_through_midi(default_kit, tmp_path):
    song = sectioned()
    song.blocks.append(Block(16))  # a short, empty last block: a bar starts after it
    song.blocks.insert(1, Block(16, notes={("snare/head", 8): Note(100)}))
    out = tmp_path / "s.mid"
    assert midi.write(song, default_kit, out) == []
    back, report = midi.read(out, default_kit)
    assert report.reported == 0 and report.quantisation() == (0.0, 0.0)
    assert (back.tempo, back.meter) == (song.tempo, song.meter)
    strip = [(b.length, b.meter, b.tempo, b.notes) for b in song.blocks]
    assert [(b.length, b.meter, b.tempo, b.notes) for b in back.blocks] == strip


def test_musicxml_meter_and_tempo_changes_parse_back_to_the_same_times(default_kit,
                                                                         tmp_path):
    music21 = pytest.importorskip("music21")
    song = sectioned()
    out = tmp_path / "s.musicxml"
    assert musicxml.write(song, default_kit, out, stickings="none") == []
    score = music21.converter.parse(str(out))
    part = score.parts[0]
    sigs = [(m.number, m.timeSignature.ratioString) for m in part.getElementsByClass("Measure")
            if m.timeSignature is not None]
    assert sigs == [(1, "4/4"), (3, "6/8"), (5, "7/8")]
    marks = [(float(o), mm.number) for o, _, mm in score.flatten().metronomeMarkBoundaries()]
    assert marks[:3] == [(0.0, 120), (8.0, 90), (14.0, 120)]

    def seconds(offset: Fraction) -> float:
        for start, end, mm in score.flatten().metronomeMarkBoundaries():
            if start <= offset < end or end == offset == score.highestTime:
                before = sum((e - s) * 60.0 / m.number for s, e, m in
                             score.flatten().metronomeMarkBoundaries() if e <= start)
                return before + float(offset - Fraction(start)) * 60.0 / mm.number
        raise AssertionError(offset)

    got = sorted(round(seconds(Fraction(n.offset)), 9) for n in score.flatten().notes
                 if not n.duration.isGrace for _ in (n.notes if hasattr(n, "notes") else [n]))
    want = sorted(round(s.time, 9) for s in strokes(default_kit, song) if s.grace == 0)
    assert got == want


def test_groovescribe_says_in_one_line_what_it_cannot_write(default_kit):
    song = sectioned()
    url, problems = groovescribe.write(song, default_kit)
    assert "TimeSig=4/4" in url and "Tempo=120" in url
    lines = [p for p in problems if "own meter or tempo" in p]
    assert len(lines) == 1 and "blocks (3-5)" not in lines[0]
    assert "3 block(s) (3-5)" in lines[0] and "6/8 at 90 BPM" in lines[0] \
        and "7/8 at 120 BPM" in lines[0]
    # A 7/4 block in a 4/4 groove: its notes past the 4/4 bar cannot be written: counted.
    song = Song(tempo=100.0, blocks=[Block(32), Block(56, meter=Meter(7, 4), notes={
        ("snare/head", 8): Note(90), ("snare/head", 40): Note(90)})])
    _, problems = groovescribe.write(song, default_kit)
    assert any("1 note(s) past a bar of 4/4 left out" in p for p in problems), problems
