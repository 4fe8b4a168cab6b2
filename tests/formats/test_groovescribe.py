"""GrooveScribe grooves: a URL written by hand reads as the notes it says; songs go out and
come back the same (letters, triplets, flams, drags, stickings); bad URLs are one line."""
from __future__ import annotations

import subprocess
import sys
import urllib.parse

import pytest

from drumtutor.core.formats import groovescribe
from drumtutor.core.song.files import load_song
from drumtutor.core.song.model import Block, Meter, Note, Song
from tests.conftest import ROOT

from .test_midi import flat


def test_a_groove_url_reads_as_it_says(default_kit):
    url = ("https://www.mikeslessons.com/gscribe?TimeSig=4/4&Div=16&Title=Rock%20one&Tempo=96"
           "&Measures=2&H=|x-x-X-x-o-x-x-x-|r-r-b-r-c-------|&S=|----O---g---O--f|"
           "----x-------d---|&K=|o-------o-o----x|X---------------|"
           "&T1=|----------------|-------------oo-|&T4=|----------------|---------------o|"
           "&Stickings=|R---------------|--------L-------|")
    song, report = groovescribe.read(url, default_kit)
    assert (song.tempo, str(song.meter), song.title) == (96, "4/4", "Rock one")
    assert report.reported == 0 and len(song.blocks) == 2
    a, b = song.blocks[0].notes, song.blocks[1].notes
    assert a[("hihat/bow", 0)].hand == "R" and a[("hihat/bow", 0)].velocity == 90
    assert a[("hihat/bow", 8)].velocity == 120  # X: accented (a 1/16 is two of our steps)
    assert ("hihat/edge", 16) in a  # o: open
    assert a[("snare/head", 8)].velocity == 120 and a[("snare/head", 16)].velocity == 40
    assert a[("snare/head", 30)].grace == "flam" and b[("snare/head", 24)].grace == "drag"
    assert ("snare/rim", 8) in b  # x on S: cross-stick
    assert ("hihat/pedal", 30) in a and {("kick/pedal", 0), ("hihat/pedal", 0)} <= set(b)
    assert ("ride/bow", 0) in b and ("ride/bell", 8) in b and ("crash1/edge", 16) in b
    assert ("tom1/head", 26) in b and ("tom1/head", 28) in b and ("floortom1/head", 30) in b
    assert b[("crash1/edge", 16)].hand == "L"


def canonical_song() -> Song:
    a = {("kick/pedal", 0): Note(90),
         ("hihat/bow", 0): Note(90, hand="R"), ("hihat/bow", 4): Note(120),
         ("snare/head", 8): Note(120, hand="L"), ("hihat/edge", 12): Note(90),
         ("snare/head", 14): Note(40), ("snare/head", 20): Note(90, grace="flam"),
         ("tom1/head", 24): Note(90), ("tom2/head", 26): Note(90),
         ("floortom1/head", 28): Note(90, hand="R"), ("snare/rim", 30): Note(90)}
    b = {("ride/bow", 0): Note(90), ("ride/bell", 4): Note(90), ("crash1/edge", 28): Note(90),
         ("snare/head", 16): Note(90, grace="drag"), ("kick/pedal", 16): Note(90),
         ("hihat/pedal", 16): Note(90)}
    return Song(title="Out and back", tempo=104.0, meter=Meter(4, 4),
                blocks=[Block(32, notes=dict(a)), Block(32, notes=dict(b))])


def test_song_out_and_back_is_the_same(default_kit):
    from drumtutor.core.song.rules import song_violations

    song = canonical_song()
    assert song_violations(default_kit, song) == []
    url, problems = groovescribe.write(song, default_kit)
    assert problems == []
    q = urllib.parse.parse_qs(url.split("?", 1)[1])
    assert q["Div"] == ["16"] and q["Measures"] == ["2"] and q["TimeSig"] == ["4/4"]
    assert q["K"] == ["|o---------------|--------X-------|"]  # kick and hi-hat foot: X
    back, report = groovescribe.read(url, default_kit)
    assert report.reported == 0
    assert flat(back) == flat(song) and back.tempo == song.tempo and back.title == song.title


def test_triplets_and_compound_meters_round_trip(default_kit):
    trip = {("kick/pedal", 0): Note(90), ("snare/head", 8): Note(120),
            ("hihat/bow", 0): Note(90), ("hihat/bow", 3): Note(90, offset=-1),
            ("hihat/bow", 5): Note(90, offset=1), ("hihat/bow", 8): Note(90)}
    song = Song(title="Triplets", tempo=90.0, blocks=[Block(32, notes=dict(trip))])
    url, problems = groovescribe.write(song, default_kit)
    assert "Div=12" in url and problems == []
    assert flat(groovescribe.read(url, default_kit)[0]) == flat(song)
    six = {("kick/pedal", 0): Note(90), ("snare/head", 12): Note(120),
           **{("hihat/bow", s): Note(90) for s in range(0, 24, 4)}}
    song = Song(title="Six", tempo=60.0, meter=Meter(6, 8), blocks=[Block(24, notes=six)])
    url, _ = groovescribe.write(song, default_kit)
    assert "TimeSig=6/8" in url and "Div=8" in url
    assert flat(groovescribe.read(url, default_kit)[0]) == flat(song)


@pytest.mark.parametrize("name", ["rock-beat", "funk-16ths", "shuffle", "waltz", "tom-fill",
                                  "jazz-ride"])
def test_demo_songs_keep_every_note_place(name):
    song, kit = load_song(ROOT / "songs" / f"{name}.toml")
    url, problems = groovescribe.write(song, kit)
    back, report = groovescribe.read(url, kit)
    assert report.reported == 0, report.lines()
    def places(s):
        return {(a, h, o, g) for a, h, v, o, hd, g, t in flat(s)}
    assert places(back) == places(song), problems


def test_planned_stickings_name_a_hand_for_every_stick_stroke():
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    url, _ = groovescribe.write(song, kit, stickings="planned")
    st = urllib.parse.parse_qs(url.split("?", 1)[1])["Stickings"][0]
    h = urllib.parse.parse_qs(url.split("?", 1)[1])["H"][0]
    s = urllib.parse.parse_qs(url.split("?", 1)[1])["S"][0]
    for i, c in enumerate(st):
        played = h[i] not in "-|" or s[i] not in "-|"
        assert (c in "RLB") == played, (i, c, h[i], s[i])


@pytest.mark.parametrize("arg,message", [
    ("https://example.com/?a=1", "not a GrooveScribe groove"),
    ("https://x/?TimeSig=11/4&H=|x|", "TimeSig 11/4 is not supported"),
    ("https://x/?TimeSig=4/4&Div=7&H=|x|", "Div 7 is not one of"),
])
def test_bad_groove_is_one_line(tmp_path, arg, message):
    bad = tmp_path / "g.txt"
    bad.write_text(arg)
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", str(bad), "-o",
                        str(tmp_path / "o.toml")], cwd=ROOT, capture_output=True, text=True,
                       check=False)
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and message in r.stderr, r.stderr
    assert str(bad) in r.stderr


def test_cli_export_then_import_url(tmp_path):
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "export-groove",
                        str(ROOT / "songs" / "rock-beat.toml")], cwd=ROOT, capture_output=True,
                       text=True, check=True)
    url = r.stdout.strip()
    assert url.startswith("https://www.mikeslessons.com/gscribe?TimeSig=4/4")
    out = tmp_path / "r.toml"
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", url, "-o", str(out)],
                       cwd=ROOT, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    song, _ = load_song(out)
    assert len(song.blocks) == 4


def test_a_sticking_belongs_to_its_own_measure(default_kit):
    url = ("?TimeSig=4/4&Div=8&Tempo=100&Measures=2&H=|xxxxxxxx|xxxxxxxx|&S=|--o---o-|--o---o-|"
           "&K=|o---o---|o---o---|&Stickings=|R-------|--------|")
    song, _ = groovescribe.read(url, default_kit)
    assert song.blocks[0].notes[("hihat/bow", 0)].hand == "R"
    assert song.blocks[1].notes[("hihat/bow", 0)].hand is None
    assert song.blocks[0] is not song.blocks[1]
    plain = groovescribe.read(url.replace("R-------", "--------"), default_kit)[0]
    assert plain.blocks[0] is plain.blocks[1]  # the same bar twice: one block, reused


def test_no_division_holds_all_the_best_one_and_the_rest_listed(default_kit):
    song = Song(title="mixed", tempo=70.0, blocks=[Block(32, notes={
        ("snare/head", 0): Note(90), ("snare/head", 3): Note(90),  # a 1/32 off the beat
        ("hihat/bow", 8): Note(90), ("hihat/bow", 11): Note(90, offset=-1),
        ("hihat/bow", 13): Note(90, offset=1)})])  # triplets on beat 2
    url, problems = groovescribe.write(song, default_kit)
    # Div 32 would move the two triplet thirds, Div 12 only the snare's 1/32 (to tick 8).
    assert "Div=12" in url and len(problems) == 1
    assert problems[0].startswith("1 notes moved by one tick") and "Div=12" in problems[0]
    back, _ = groovescribe.read(url, default_kit)
    assert len(flat(back)) == len(flat(song))
    assert (3, "snare/head", -1) in {(s, h, o) for s, h, _, o, *_ in flat(back)}  # tick 8


def test_a_groove_of_32nds_and_triplets_keeps_every_note(default_kit):
    """GMD's rock groove imports with 1/32 notes and triplet thirds: exported, every note
    stays (28 were left out when off-grid notes were dropped), each at most a tick away."""
    import pytest

    from drumtutor.core.formats import midi
    from tests.formats.test_midi import GMD

    path = next((p for p in GMD if "rock_105" in p.name), None)
    if path is None:
        pytest.skip("../shared/testdata/gmd is absent")
    song, _ = midi.read(path, default_kit)
    url, problems = groovescribe.write(song, default_kit)
    assert not [p for p in problems if "left out" in p], problems[:3]
    moved = [p for p in problems if "moved by one tick" in p]
    assert len(moved) == 1
    back, _ = groovescribe.read(url, default_kit)
    assert len(flat(back)) == len(flat(song))
