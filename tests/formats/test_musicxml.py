"""MusicXML drum notation: parsed back with music21 (a notation library we did not write),
every note is at its time with the place and notehead drummers read as its instrument;
the raw XML names each note's instrument; tuplets, grace notes, stickings are there."""
from __future__ import annotations

import subprocess
import sys
import xml.etree.ElementTree as ET
from fractions import Fraction

import pytest

from drumtutor.core.formats import musicxml
from drumtutor.core.song.files import load_song
from drumtutor.core.song.model import Block, Meter, Note, Song
from tests.conftest import ROOT

music21 = pytest.importorskip("music21")

# Standard drum-set notation (Weinberg / PAS): staff place and notehead -> instrument.
READ_AS = {("F", 4, "normal"): "kick", ("C", 5, "normal"): "snare", ("C", 5, "x"): "rim",
           ("G", 5, "x"): "hihat closed", ("G", 5, "circle-x"): "hihat open",
           ("D", 4, "x"): "hihat foot", ("F", 5, "x"): "ride", ("F", 5, "diamond"): "bell",
           ("A", 5, "x"): "crash", ("E", 5, "normal"): "high tom", ("D", 5, "normal"): "mid tom",
           ("A", 4, "normal"): "floor tom"}
OURS = {"kick/pedal": "kick", "snare/head": "snare", "snare/rim": "rim",
        "hihat/pedal": "hihat foot", "ride/bow": "ride", "ride/bell": "bell",
        "crash1/edge": "crash", "tom1/head": "high tom", "tom2/head": "mid tom",
        "floortom1/head": "floor tom"}


def expected(song: Song) -> set[tuple[Fraction, str]]:
    out, start = set(), 0
    for b in song.blocks:
        for (h, s), n in b.notes.items():
            if h.startswith("hihat/") and h != "hihat/pedal":
                own = "open" if h == "hihat/edge" else "closed"
                name = "hihat " + ("open" if (n.hihat or own) in ("open", "half") else "closed")
            else:
                name = OURS[h]
            out.add((Fraction((start + s) * 3 + n.offset, 24), name))
        start += song.meter.bar_steps
    return out


def parsed(path) -> tuple[set[tuple[Fraction, str]], int, list[str]]:
    score = music21.converter.parse(str(path))
    got, graces, lyrics = set(), 0, []
    for el in score.flatten().notes:
        notes = el.notes if isinstance(el, music21.percussion.PercussionChord) else [el]
        if el.duration.isGrace:
            graces += 1
            continue
        lyrics += [ly.text for ly in el.lyrics]
        for n in notes:
            got.add((Fraction(el.offset),  # flattened: from the score's start
                     READ_AS[(n.displayStep, n.displayOctave, n.notehead)]))
    return got, graces, lyrics


def articulated() -> Song:
    a = {("kick/pedal", 0): Note(100), ("hihat/bow", 0): Note(90, hand="R"),
         ("snare/head", 8): Note(120, grace="flam"), ("hihat/edge", 12): Note(90),
         ("snare/head", 14): Note(40), ("snare/head", 16): Note(90),
         ("tom1/head", 17): Note(80, offset=1), ("tom2/head", 19): Note(80, offset=-1),
         ("snare/head", 24): Note(100, grace="drag"), ("hihat/bow", 28): Note(80, hihat="open"),
         ("snare/rim", 30): Note(70), ("hihat/pedal", 20): Note(80)}
    b = {("ride/bow", 0): Note(90), ("ride/bell", 12): Note(90), ("crash1/edge", 16): Note(127),
         ("floortom1/head", 26): Note(100), ("kick/pedal", 16): Note(100)}
    return Song(title="Notation", tempo=88.0, meter=Meter(4, 4),
                blocks=[Block(32, notes=a), Block(32, notes=b), Block(32, notes={})])


def test_articulated_song_parses_back(default_kit, tmp_path):
    from drumtutor.core.song.rules import song_violations

    song = articulated()
    assert song_violations(default_kit, song) == []
    out = tmp_path / "a.musicxml"
    assert musicxml.write(song, default_kit, out, stickings="set") == []
    got, graces, lyrics = parsed(out)
    assert got == expected(song)
    assert graces == 1 + 2  # the flam's one, the drag's two
    assert lyrics == ["R"]  # the one set hand
    # The raw XML: each note names its own instrument (the hitpoint), a 3:2 tuplet holds
    # beat 3's thirds, the accent and the ghost note are marked.
    root = ET.parse(out).getroot()
    names = {si.get("id"): si.findtext("instrument-name") for si in root.iter("score-instrument")}
    m1 = root.find("part/measure")
    heard = {names[n.find("instrument").get("id")] for n in m1.iter("note")
             if n.find("instrument") is not None}
    assert heard == {h for (h, _s) in song.blocks[0].notes}
    assert any(n.find("time-modification/actual-notes").text == "3" for n in m1.iter("note")
               if n.find("time-modification") is not None)
    assert sum(1 for _ in m1.iter("accent")) == 1
    assert sum(1 for h in m1.iter("notehead") if h.get("parentheses") == "yes") == 1
    assert root.find("part/measure[3]/note/rest").get("measure") == "yes"


@pytest.mark.parametrize("name", ["funk-16ths", "shuffle", "waltz", "jazz-ride"])
def test_demo_songs_parse_back_with_planned_stickings(name, tmp_path):
    song, kit = load_song(ROOT / "songs" / f"{name}.toml")
    out = tmp_path / "d.musicxml"
    if name == "shuffle":  # once through the command line
        r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "export-musicxml",
                            str(ROOT / "songs" / f"{name}.toml"), "-o", str(out)], cwd=ROOT,
                           capture_output=True, text=True, check=False)
        assert r.returncode == 0, r.stderr
    else:
        assert musicxml.write(song, kit, out) == []
    got, _, lyrics = parsed(out)
    assert got == expected(song)
    assert lyrics and set("".join(lyrics)) <= {"R", "L"}
    # Beaming by beat: a beam never runs across a beat (in either voice). Two voices: the
    # hands stems up in voice 1, the feet stems down in voice 2, each filling the bar.
    root = ET.parse(out).getroot()
    bar = song.meter.bar_steps * 3
    for m in root.iter("measure"):
        t, open_at, filled = 0, None, {}
        for n in m:
            if n.tag == "backup":
                t -= int(n.findtext("duration"))
                continue
            if n.tag != "note" or n.find("chord") is not None or n.find("grace") is not None:
                continue
            voice = n.findtext("voice")
            if n.find("rest") is None:
                foot = n.find("unpitched/display-octave").text == "4" and \
                    n.find("unpitched/display-step").text in ("F", "D")
                assert (voice, n.findtext("stem")) == (("2", "down") if foot else ("1", "up"))
            beam = n.find("beam")
            if beam is not None and beam.text == "begin":
                open_at = t // 24
            if beam is not None and beam.text == "end":
                assert t // 24 == open_at
            t += int(n.findtext("duration"))
            filled[voice] = filled.get(voice, 0) + int(n.findtext("duration"))
        assert set(filled.values()) == {bar}, filled


def test_a_beat_mixing_32nds_and_thirds(default_kit, tmp_path):
    """Step 1 (a 1/32) and step 2 + 1/3 in one beat: the beat becomes 1/64 triplets, every
    note still at its time."""
    song = Song(title="mixed", tempo=70.0, blocks=[Block(32, notes={
        ("snare/head", 0): Note(100), ("snare/head", 1): Note(60),
        ("tom1/head", 2): Note(70, offset=1), ("kick/pedal", 5): Note(90)})])
    out = tmp_path / "m.musicxml"
    assert musicxml.write(song, default_kit, out, stickings="none") == []
    got, _, _ = parsed(out)
    assert got == expected(song)
