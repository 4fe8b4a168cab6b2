"""Song format 2: meters beyond 4/4 and 3/4, a note's set hand, flams and drags, hi-hat
states — in the model, the files, the playability rules and the timeline."""
from __future__ import annotations

import pytest

from drumtutor.core.edit.document import Document, EditRefused, SetMeter, SetNote
from drumtutor.core.song.files import load_song, save_song, song_to_toml
from drumtutor.core.song.model import GRACE_LEADS, Block, Meter, Song
from drumtutor.core.song.rules import check_note
from drumtutor.core.timeline.strokes import strokes
from tests.conftest import ROOT

KIT = ROOT / "kits" / "default.toml"


@pytest.mark.parametrize("meter, bar, beats, offsets", [
    ("2/4", 16, (0, 8), True),
    ("3/4", 24, (0, 8, 16), False),
    ("4/4", 32, (0, 8, 16, 24), True),
    ("5/4", 40, (0, 8, 16, 24, 32), True),
    ("7/4", 56, (0, 8, 16, 24, 32, 40, 48), True),
    ("6/8", 24, (0, 12), False),
    ("7/8", 28, (0, 8, 16), False),
    ("9/8", 36, (0, 12, 24), False),
    ("12/8", 48, (0, 12, 24, 36), False),
])
def test_meters_bars_beats_and_offsets(meter, bar, beats, offsets):
    m = Meter.parse(meter)
    assert (m.bar_steps, m.beats, m.allows_offsets) == (bar, beats, offsets)
    assert m.accent(0) == 2 and m.accent(bar) == 2
    assert [m.accent(b) for b in beats[1:]] == [1] * (len(beats) - 1)
    assert m.accent(beats[-1] + 1) == 0
    assert m.beat_of(beats[-1] + 1) == len(beats) - 1
    assert m.is_compound == (meter in ("6/8", "9/8", "12/8"))


def _song_file(tmp_path, meter, length, notes, version=2):
    p = tmp_path / "s.toml"
    rows = "\n".join(f'"{h}" = {cells}' for h, cells in notes.items())
    p.write_text(f'format_version = {version}\ntitle = "t"\nkit = "{KIT.as_posix()}"\n'
                 f'meter = "{meter}"\ntempo = 100\n\n[[blocks]]\nlength = {length}\n'
                 f'[blocks.notes]\n{rows}\n'.replace("'", '"'))
    return p


def test_tags_load_save_and_reload(tmp_path, default_kit):
    p = _song_file(tmp_path, "6/8", 24, {
        "snare/head": ["0:110:L:flam", "12:100:drag", "18:40:R"],
        "hihat/bow": ["6:80:half", "9:70:closed"],
        "hihat/edge": ["15:90:open"],
    })
    song, kit = load_song(p)
    b = song.blocks[0]
    assert str(song.meter) == "6/8"
    assert (b.notes[("snare/head", 0)].hand, b.notes[("snare/head", 0)].grace) == ("L", "flam")
    assert b.notes[("snare/head", 12)].grace == "drag"
    assert b.notes[("hihat/bow", 6)].hihat == "half"
    out = tmp_path / "again.toml"
    save_song(song, out, kit)
    text = out.read_text()
    assert text.startswith("format_version = 2\n")
    assert '"snare/head" = ["0:110:L:flam", "12:100:drag", "18:40:R"]' in text
    again, _ = load_song(out)
    assert again.blocks == song.blocks and again.meter == song.meter


def test_version_1_still_loads_and_takes_no_tags(tmp_path):
    song, _ = load_song(_song_file(tmp_path, "4/4", 32, {"snare/head": ["8:100", "10+:80"]}, 1))
    assert song.blocks[0].notes[("snare/head", 10)].offset == 1
    with pytest.raises(Exception, match=r"blocks\[0\]\.notes\.\"snare/head\"\[0\].*format_version = 2"):
        load_song(_song_file(tmp_path, "4/4", 32, {"snare/head": ["8:100:R"]}, 1))


@pytest.mark.parametrize("cell, message", [
    ("8:100:X", "unknown tag 'X'"),
    ("8:100:R:L", "two hand tags"),
    ("8:100:open", "only a stick note on a hi-hat"),
    ("8:100:flam:drag", "two grace tags"),
])
def test_bad_tags_name_the_note(tmp_path, cell, message):
    with pytest.raises(Exception, match=message) as err:
        load_song(_song_file(tmp_path, "4/4", 32, {"snare/head": [cell]}))
    assert "s.toml" in str(err.value) and "\n" not in str(err.value)


def test_offsets_refused_in_compound_meters(tmp_path):
    with pytest.raises(Exception, match="triplet offsets"):
        load_song(_song_file(tmp_path, "6/8", 24, {"snare/head": ["4+:100"]}))
    load_song(_song_file(tmp_path, "5/4", 40, {"snare/head": ["36+:100"]}))


def test_meter_change_through_the_document(default_kit):
    doc = Document(default_kit, Song(blocks=[Block()]))
    doc.apply(SetMeter(7, 8))
    assert doc.song.blocks[0].length == 28
    doc.apply(SetNote(0, "snare/head", 27))
    with pytest.raises(EditRefused):
        doc.apply(SetNote(0, "snare/head", 28))
    doc.apply(SetMeter(12, 8))
    assert doc.song.blocks[0].length == 48


def test_grace_needs_the_other_hand(default_kit):
    doc = Document(default_kit, Song(blocks=[Block()]))
    doc.apply(SetNote(0, "hihat/bow", 8))
    v = check_note(doc.kit, doc.song, 0, "snare/head", 8, grace="flam")
    assert not v and "needs the other hand" in v.reason
    doc.apply(SetNote(0, "snare/head", 16, grace="flam"))  # alone: fine
    with pytest.raises(EditRefused, match="other hand"):
        doc.apply(SetNote(0, "hihat/bow", 16))


def test_set_hands_at_one_instant_must_differ(default_kit):
    doc = Document(default_kit, Song(blocks=[Block()]))
    doc.apply(SetNote(0, "hihat/bow", 8, hand="R"))
    with pytest.raises(EditRefused, match="both set to the right hand"):
        doc.apply(SetNote(0, "snare/head", 8, hand="R"))
    doc.apply(SetNote(0, "snare/head", 8, hand="L"))
    with pytest.raises(EditRefused, match="not a stick hitpoint of a hi-hat"):
        doc.apply(SetNote(0, "snare/head", 0, hihat="open"))


def test_timeline_grace_strokes_and_set_hands(default_kit):
    song = Song(tempo=120, blocks=[Block()])
    doc = Document(default_kit, song)
    doc.apply(SetNote(0, "snare/head", 8, velocity=100, hand="L", grace="flam"))
    doc.apply(SetNote(0, "snare/head", 16, velocity=90, grace="drag"))
    doc.apply(SetNote(0, "hihat/bow", 0, hihat="half"))
    ss = strokes(doc.kit, doc.song)
    main8 = next(s for s in ss if s.step == 8 and s.grace == 0)
    grace8 = [s for s in ss if s.step == 8 and s.grace]
    assert main8.set_hand == "LH" and main8.time == pytest.approx(0.5)
    assert [(g.grace, g.set_hand, g.tick) for g in grace8] == [(1, None, main8.tick)]
    assert grace8[0].time == pytest.approx(0.5 - GRACE_LEADS["flam"][0])
    assert grace8[0].velocity == 45
    drag = [s for s in ss if s.step == 16]
    assert [s.grace for s in drag] == [2, 1, 0]  # in time order: farthest grace first
    assert drag[0].time == pytest.approx(1.0 - GRACE_LEADS["drag"][0])
    assert next(s for s in ss if s.step == 0).hihat == "half"
    assert [s.time for s in ss] == sorted(s.time for s in ss)


def test_a_plain_note_is_written_as_in_version_1(rock_song):
    song, kit = rock_song
    cells = [c for c in song_to_toml(song, kit).split('"') if c[:1].isdigit() and "/" not in c]
    assert cells and all(c.count(":") == 1 for c in cells)
