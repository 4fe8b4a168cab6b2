"""MIDI import and export: the Groove MIDI Dataset files import with every note placed or
reported; a song exported imports back the same; human timing snaps to the grid; what the
kit or the rules cannot take is reported with its time."""
from __future__ import annotations

import struct
import subprocess
import sys

import mido
import pytest

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.formats import midi
from drumtutor.core.formats.midifile import OutNote, write
from drumtutor.core.song.files import load_song, save_song
from drumtutor.core.song.model import Block, Meter, Note, Song
from tests.conftest import ROOT, TESTDATA

GMD = sorted((TESTDATA / "gmd").glob("*.mid")) if (TESTDATA / "gmd").is_dir() else []


def flat(song: Song) -> set[tuple]:
    """Every note as (song step, hitpoint, velocity, offset, hand, grace, hi-hat state)."""
    out, start = set(), 0
    for b in song.blocks:
        for (h, s), n in b.notes.items():
            out.add((start + s, h, n.velocity, n.offset, n.hand, n.grace, n.hihat))
        start += b.length
    return out


@pytest.mark.skipif(not GMD, reason="../shared/testdata/gmd is absent")
@pytest.mark.parametrize("path", GMD, ids=lambda p: p.stem)
def test_gmd_file_imports_with_every_note_placed_or_reported(path, default_kit, tmp_path):
    song, report = midi.read(path, default_kit)
    for line in report.lines()[:3]:
        print(line)
    mf = mido.MidiFile(str(path))
    note_ons = sum(1 for t in mf.tracks for m in t if m.type == "note_on" and m.velocity > 0)
    assert report.notes_in == note_ons
    assert report.placed + report.reported == note_ons
    graces = {"flam": 1, "drag": 2}
    in_song = sum(1 + graces.get(n.grace or "", 0) for b in {id(b): b for b in song.blocks}
                  .values() for n in b.notes.values()
                  for _ in range(sum(1 for x in song.blocks if x is b)))
    assert in_song == report.placed
    # Almost all of a real groove fits the default kit. Strokes closer together than the
    # grid holds on one drum (a buzz or a five-stroke ruff into an accent, more than the
    # two grace notes of a drag) are each reported with the reason; they are not the kit's.
    finer = sum(i.notes for i in report.issues if "same row in one 1/32 step" in i.reason)
    assert report.placed > 0.9 * (note_ons - finer)
    assert finer <= 0.15 * note_ons
    med, worst = report.quantisation()
    step_ms = 60000 / song.tempo / 8
    assert 0 < med <= worst <= step_ms / 2 * 1.001  # never further than half a 1/32 step
    # Tempo and meter from the file's meta events (also in its name: ..._96_beat_4-4).
    bpm, meter = path.stem.split("_")[-3], path.stem.split("_")[-1].replace("-", "/")
    assert round(song.tempo) == int(bpm) and str(song.meter) == meter
    # The song saves and loads back as a valid song (the rules hold for every note).
    out = tmp_path / "g.toml"
    save_song(song, out, default_kit)
    back, _ = load_song(out)
    assert flat(back) == flat(song)


def demo_song() -> Song:
    """Everything a MIDI file must carry: velocities (127 and 128), triplet thirds, a flam,
    a drag, open / half-open / closed hi-hats on the bow and on the edge, the pedal, both crash
    and ride hitpoints, every tom, a meter and a tempo that is not a round number of us."""
    n = {("kick/pedal", 0): Note(112), ("hihat/bow", 0): Note(70),
         ("snare/head", 8): Note(118, grace="flam"), ("hihat/edge", 6): Note(90),
         ("hihat/pedal", 12): Note(60), ("hihat/edge", 16): Note(85, hihat="half"),
         ("snare/head", 24): Note(100, grace="drag"), ("hihat/bow", 28): Note(40),
         ("tom1/head", 9): Note(77, offset=1), ("tom2/head", 11): Note(66, offset=-1),
         ("floortom1/head", 13): Note(55, offset=1), ("ride/bell", 20): Note(101),
         ("ride/bow", 22): Note(33), ("crash1/edge", 0): Note(127), ("snare/rim", 30): Note(5)}
    second = {("kick/pedal", 4): Note(90), ("snare/head", 10): Note(80, offset=1),
              ("hihat/bow", 16): Note(127), ("hihat/edge", 4): Note(128, hihat="closed"),
              ("hihat/bow", 8): Note(50, hihat="open"), ("hihat/bow", 24): Note(70, hihat="half"),
              ("crash1/edge", 12): Note(128), ("kick/pedal", 12): Note(128)}
    return Song(title="Round trip", tempo=97.0, meter=Meter(4, 4),
                blocks=[Block(32, notes=dict(n)), Block(32, notes=dict(second)),
                        Block(32, notes=dict(n))])


def test_export_then_import_gives_the_same_song(default_kit, tmp_path):
    from drumtutor.core.song.rules import song_violations

    song = demo_song()
    assert song_violations(default_kit, song) == []
    out = tmp_path / "rt.mid"
    assert midi.write(song, default_kit, out) == []
    back, report = midi.read(out, default_kit)
    assert report.reported == 0 and report.quantisation() == (0.0, 0.0)
    assert (back.tempo, back.meter, back.title) == (song.tempo, song.meter, song.title)
    assert flat(back) == flat(song)
    assert len(back.blocks) == 3 and back.blocks[0] is back.blocks[2]  # a repeat, reused
    assert [b.name for b in back.blocks] == ["A", "B", "A"]
    assert report.flams == 2 and report.drags == 2


def test_export_in_compound_meter(default_kit, tmp_path):
    notes = {("kick/pedal", 0): Note(100), ("snare/head", 12): Note(90, grace="flam"),
             ("hihat/bow", 4): Note(60), ("hihat/bow", 8): Note(61), ("hihat/edge", 20): Note(80)}
    song = Song(title="six eight", tempo=63.5, meter=Meter(6, 8),
                blocks=[Block(24, notes=dict(notes)), Block(24, notes={})])
    out = tmp_path / "68.mid"
    midi.write(song, default_kit, out)
    mf = mido.MidiFile(str(out))
    ts = next(m for m in mf.tracks[0] if m.type == "time_signature")
    assert (ts.numerator, ts.denominator) == (6, 8)
    back, report = midi.read(out, default_kit)
    assert back.meter == Meter(6, 8) and back.tempo == 63.5
    assert flat(back) == flat(song) and report.reported == 0


def test_triplet_thirds_are_exact_midi_ticks(default_kit, tmp_path):
    song = demo_song()
    out = tmp_path / "t.mid"
    midi.write(song, default_kit, out)
    mf = mido.MidiFile(str(out))
    tpb, t, starts = mf.ticks_per_beat, 0, []
    for m in mf.tracks[0]:
        t += m.time
        if m.type == "note_on" and m.note == 48:  # tom 1, step 9 + 1/3 of block 1 and 3
            starts.append(t)
    assert starts[0] * 24 == (9 * 3 + 1) * tpb  # exactly 28 ticks of 1/24 quarter
    assert starts[1] - starts[0] == 2 * 4 * tpb


def humanised(notes: list[tuple[float, int, int]], jitter_s: float, bpm: float, seed: int = 5):
    import random

    rng = random.Random(seed)
    return [OutNote(b + rng.uniform(-jitter_s, jitter_s) * bpm / 60, p, v) for b, p, v in notes]


def test_human_timing_snaps_to_the_grid_and_triplets(default_kit, tmp_path):
    """Straight 16ths on the hats, 8th-note triplets on the snare, all played up to 4 ms
    off: each lands on its place, and the reported errors are the jitter."""
    bpm = 100.0
    notes = []
    for bar in range(2):
        for k in range(16):
            notes.append((bar * 4 + k / 4, 42, 70))
        for k in range(3):  # a triplet on beat 2
            notes.append((bar * 4 + 1 + k / 3, 38, 90))
        notes.append((bar * 4, 36, 110))
    out = tmp_path / "h.mid"
    out.write_bytes(write(out, humanised(notes, 0.004, bpm), bpm, (4, 4), "human"))
    song, report = midi.read(out, default_kit)
    med, worst = report.quantisation()
    assert 0 < med < worst <= 4.0 + 1e-6
    got = flat(song)
    snare = sorted((s, o) for s, h, *_rest in got if h == "snare/head"
                   for o in [next(x[3] for x in got if x[0] == s and x[1] == h)])
    assert snare[:3] == [(8, 0), (11, -1), (13, 1)]  # beat 2 as three exact thirds
    assert sum(1 for x in got if x[1] == "hihat/bow") == 32 - report.reported


def test_what_cannot_be_placed_is_reported_with_its_time(default_kit, tmp_path):
    bpm = 120.0
    notes = [OutNote(0, 36, 100), OutNote(1, 56, 90),  # cowbell: the default kit has none
             OutNote(2, 38, 100), OutNote(2, 42, 90), OutNote(2, 51, 80),  # three sticks
             OutNote(3, 81, 70)]  # open triangle: no drum in the map
    out = tmp_path / "r.mid"
    out.write_bytes(write(out, notes, bpm, (4, 4), "report me"))
    # And a note on a melodic channel.
    mf = mido.MidiFile(str(out))
    mf.tracks[0].insert(-1, mido.Message("note_on", channel=0, note=60, velocity=64, time=0))
    mf.save(str(out))
    _, report = midi.read(out, default_kit, "gm")
    assert report.notes_in == 7 and report.placed == 3 and report.reported == 4
    reasons = {i.reason for i in report.issues}
    assert "the kit has nothing to play it on" in reasons
    assert "not a drum of the pitch map" in reasons
    assert any("two hands" in r for r in reasons)
    cow = next(i for i in report.issues if i.what == "cowbell")
    assert cow.seconds == pytest.approx(0.5) and cow.where == "beat 2.00"
    two_hands = next(i for i in report.issues if "two hands" in i.reason)
    assert two_hands.seconds == pytest.approx(1.0) and two_hands.where == "bar 1 beat 3"
    assert two_hands.what == "ride 1"  # the softest of the three gives way
    text = "\n".join(report.lines())
    assert "7 notes: 3 placed" in text and "1.000 s" in text


def test_tempo_and_meter_changes_are_reported(default_kit, tmp_path):
    out = tmp_path / "c.mid"
    data = write(out, [OutNote(b, 36, 100) for b in range(16)], 100.0, (4, 4), "changes")
    out.write_bytes(data)
    mf = mido.MidiFile(str(out))
    tr = mf.tracks[0]
    # A tempo change at beat 8 and a 3/4 bar from beat 8 to 11, then 4/4 again.
    tpb = mf.ticks_per_beat
    abs_msgs, t = [], 0
    for m in tr:
        t += m.time
        abs_msgs.append((t, m))
    abs_msgs += [(8 * tpb, mido.MetaMessage("set_tempo", tempo=500000)),
                 (8 * tpb, mido.MetaMessage("time_signature", numerator=3, denominator=4)),
                 (11 * tpb, mido.MetaMessage("time_signature", numerator=4, denominator=4))]
    abs_msgs.sort(key=lambda x: (x[0], not x[1].is_meta))
    end = [x for x in abs_msgs if x[1].type == "end_of_track"]
    abs_msgs = [x for x in abs_msgs if x[1].type != "end_of_track"] + end
    tr.clear()
    now = 0
    for t, m in abs_msgs:
        tr.append(m.copy(time=max(0, t - now)))
        now = max(now, t)
    mf.save(str(out))
    song, report = midi.read(out, default_kit)
    text = "\n".join(report.lines())
    assert "1 tempo changes (100..120 BPM)" in text
    assert "3/4 at beat 9" in text
    assert [b.length for b in song.blocks][:4] == [32, 32, 24, 32]
    assert report.reported == 0 and report.placed == 16


def test_a_note_past_the_bar_limit_is_a_one_line_error(default_kit, tmp_path):
    # Found by fuzzing: a triplet eighth far past the bar limit (its bar line is looked up)
    # escaped as TooLong instead of the reader's own error.
    out = tmp_path / "far.mid"
    # (human timing: one note off the exact ticks, so the grid is snapped to)
    out.write_bytes(write(out, [OutNote(0.013, 36, 100), OutNote(4500 + 1 / 3, 38, 100)], 120.0,
                          (4, 4), "far"))
    with pytest.raises(midi.MidiError, match="too long to import: more than 1000 bars"):
        midi.read(out, default_kit)


@pytest.mark.parametrize("content,message", [
    (b"not a midi file at all", "not a readable MIDI file"),
    (b"", "not a readable MIDI file"),
])
def test_bad_midi_is_a_one_line_error(tmp_path, content, message):
    bad = tmp_path / "bad.mid"
    bad.write_bytes(content)
    out = tmp_path / "out.toml"
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", str(bad), "-o", str(out)],
                       cwd=ROOT, capture_output=True, text=True, check=False)
    assert r.returncode == 1 and r.stdout == ""
    assert r.stderr.count("\n") == 1 and message in r.stderr and str(bad) in r.stderr
    assert not out.exists()


@pytest.mark.skipif(not GMD, reason="../shared/testdata/gmd is absent")
def test_cli_import_and_export_round(tmp_path):
    song_path = tmp_path / "groove.toml"
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", str(GMD[0]), "-o",
                        str(song_path)], cwd=ROOT, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert "quantisation to the 1/32 grid" in r.stdout and "median" in r.stdout
    song, kit = load_song(song_path)
    mid = tmp_path / "groove.mid"
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "export-midi", str(song_path), "-o",
                        str(mid)], cwd=ROOT, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    back, report = midi.read(mid, kit)
    assert report.reported == 0
    assert flat(back) == flat(song)  # closed edge strokes too (the place controller)


def test_velocity_128_goes_out_as_127_with_the_prefix_and_comes_back(default_kit, tmp_path):
    song = Song(title="loud", tempo=100.0, meter=Meter(4, 4), blocks=[Block(32, notes={
        ("snare/head", 0): Note(128), ("snare/head", 8): Note(127), ("kick/pedal", 8): Note(128),
        ("snare/head", 16): Note(1)})])
    out = tmp_path / "v.mid"
    midi.write(song, default_kit, out)
    msgs = [m for m in mido.MidiFile(str(out)).tracks[0] if not m.is_meta]
    ons = [m.velocity for m in msgs if m.type == "note_on"]
    assert max(ons) == 127 and sorted(ons) == [1, 127, 127, 127]  # what other players hear
    prefixes = [i for i, m in enumerate(msgs) if m.type == "control_change" and m.control == 88]
    assert len(prefixes) == 2 and all(msgs[i + 1].type == "note_on" for i in prefixes)
    back, report = midi.read(out, default_kit)
    assert flat(back) == flat(song) and report.reported == 0


def test_place_controller_is_read_only_from_our_own_files(default_kit, tmp_path):
    """A file of another program: CC 16 means nothing there; 42 stays a closed bow."""
    out = tmp_path / "other.mid"
    mf = mido.MidiFile(ticks_per_beat=480)
    tr = mido.MidiTrack()
    tr.append(mido.Message("control_change", channel=9, control=16, value=127))
    tr.append(mido.Message("note_on", channel=9, note=42, velocity=90, time=0))
    tr.append(mido.Message("note_on", channel=9, note=42, velocity=0, time=60))
    mf.tracks.append(tr)
    mf.save(str(out))
    song, _ = midi.read(out, default_kit)
    assert {(h, t) for _, h, _, _, _, _, t in flat(song)} == {("hihat/bow", None)}


def _smf(events: bytes) -> bytes:
    """A type-0 MIDI file around one track's raw event bytes."""
    return (b"MThd" + struct.pack(">IHHH", 6, 0, 1, 480)
            + b"MTrk" + struct.pack(">I", len(events) + 4) + events + b"\x00\xff\x2f\x00")


def test_a_file_of_a_million_running_status_notes_is_refused_before_it_is_parsed(tmp_path):
    """3 MB of notes (the tester's 10^6 took 47 s and 892 MiB): refused by its size, in
    one line, before mido holds an object per event."""
    bomb = tmp_path / "notes.mid"
    bomb.write_bytes(_smf(b"\x00\x99\x26\x64" + b"\x01\x26\x64" * (10**6 - 1)))
    out = tmp_path / "out.toml"
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", str(bomb), "-o", str(out)],
                       cwd=ROOT, capture_output=True, text=True, check=False, timeout=60)
    assert r.returncode != 0
    assert r.stderr.count("\n") == 1 and "notes.mid" in r.stderr and "too large" in r.stderr
    assert not out.exists()


def test_more_notes_than_a_song_holds_are_refused_in_one_line(default_kit, tmp_path):
    many = tmp_path / "many.mid"  # 25,000 notes in 75 KB: under the size limit
    many.write_bytes(_smf(b"\x00\x99\x26\x64" + b"\x01\x26\x64" * 24_999))
    with pytest.raises(DrumtutorError, match="too many drum notes for one song .*25000"):
        midi.read(many, default_kit)


def test_a_hundred_thousand_tempo_changes_import_in_linear_time(default_kit, tmp_path):
    """10^4 tempo changes took 13.6 s, 10^5 over 60 s (a list of them per lookup): refused
    past the limit, and up to it every lookup is a bisection (no timing asserted; a
    quadratic path would take minutes and hit the test's timeout)."""
    def tempo_track(n: int) -> bytes:
        ev = b"".join(b"\x01\xff\x51\x03" + struct.pack(">I", 400000 + i % 1000)[1:]
                      for i in range(n))
        return _smf(ev + b"".join(b"\x78\x99\x26\x64" for _ in range(2000)))  # 16ths

    over = tmp_path / "over.mid"
    over.write_bytes(tempo_track(10**5))
    with pytest.raises(DrumtutorError, match="too many tempo changes"):
        midi.read(over, default_kit)
    under = tmp_path / "under.mid"
    under.write_bytes(tempo_track(19_000))
    _, report = midi.read(under, default_kit)
    assert report.placed == 2000


@pytest.mark.parametrize("title", ["Groove \u202e reversed", "Drum \U0001f941 song", "Caf\u00e9"])
def test_a_title_beyond_latin_1_exports_and_reads_back(default_kit, tmp_path, title):
    """MIDI text is Latin-1: a title beyond it (bidi controls, emoji) ended export-midi in
    an UnicodeEncodeError; what Latin-1 holds is kept, the rest written as "?"."""
    song = Song(title=title, tempo=100.0,
                blocks=[Block(length=32, notes={("snare/head", 8): Note(100)})])
    path = tmp_path / "t.toml"
    save_song(song, path, default_kit)
    out = tmp_path / "t.mid"
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "export-midi", str(path), "-o",
                        str(out)], cwd=ROOT, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    back, _ = midi.read(out, default_kit)
    assert back.title == title.encode("latin-1", "replace").decode("latin-1")
