"""Pads to hitpoints (the importer's maps, learn mode), takes saved and read back, and the
recorder against a scripted input and clock."""
from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from drumtutor.core.base.paths import user_config_dir, user_data_dir
from drumtutor.core.formats import midi as midi_import
from drumtutor.core.listen import recorder as recorder_mod
from drumtutor.core.listen.padmap import (
    PadMap,
    PadMapError,
    learn,
    load_learned,
    pads_path,
    save_learned,
)
from drumtutor.core.listen.rawmidi import Gone, Note
from drumtutor.core.listen.recorder import record
from drumtutor.core.listen.score import Hit
from drumtutor.core.listen.take import Take, load_scores, read_take, save_take


def on(pitch, vel=100, t=0.0):
    return Note(t, 9, pitch, vel, True)


def test_gm_and_td11_maps_land_on_the_kit_by_role(default_kit):
    gm = PadMap(default_kit, "gm")
    assert gm.hitpoint(38) == "snare/head" and gm.hitpoint(36) == "kick/pedal"
    assert gm.hitpoint(42) == "hihat/bow" and gm.hitpoint(44) == "hihat/pedal"
    assert gm.hitpoint(51) == "ride/bow" and gm.hitpoint(53) == "ride/bell"
    assert gm.hitpoint(13) is None
    td = PadMap(default_kit, "td11")
    assert td.hitpoint(22) == "hihat/edge" and td.hitpoint(40) == "snare/rim"
    assert gm.map_note(Note(0.0, 9, 38, 0, False)) is None  # a note-off plays nothing
    with pytest.raises(PadMapError, match="unknown pitch map 'roland'"):
        PadMap(default_kit, "roland")


def test_the_same_pitches_as_the_importer(default_kit, tmp_path):
    """A pad and an imported file with the same note land on the same hitpoint."""
    from drumtutor.core.formats.midifile import OutNote
    from drumtutor.core.formats.midifile import write as write_midi

    pitches = [35, 36, 37, 38, 40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51, 53, 55, 57]
    f = tmp_path / "all.mid"
    f.write_bytes(write_midi(f, [OutNote(i, p, 100) for i, p in enumerate(pitches)], 120,
                             (4, 4), "all"))
    song, _ = midi_import.read(f, default_kit, "gm")
    imported = {hid for b in song.blocks for hid, _step in b.notes}
    pads = PadMap(default_kit, "gm")
    assert imported == {pads.hitpoint(p) for p in pitches}


def test_learn_mode_and_its_file(default_kit):
    m = learn("snare/rim", on(99))
    m = learn("tom1/head", on(71), m)
    assert m == {99: "snare/rim", 71: "tom1/head"}
    with pytest.raises(PadMapError, match="note-on"):
        learn("snare/rim", Note(0.0, 9, 99, 0, False))
    path = save_learned(default_kit, m)
    assert path == pads_path() and path.parent == user_config_dir()
    assert load_learned(default_kit) == (m, [])
    pads = PadMap(default_kit, "gm", m)
    assert pads.hitpoint(99) == "snare/rim" and pads.hitpoint(38) == "snare/head"
    # a learned pad wins over the map
    assert PadMap(default_kit, "gm", learn("tom1/head", on(38))).hitpoint(38) == "tom1/head"


def test_learned_pads_of_a_missing_hitpoint_warn_and_a_bad_file_is_one_line(default_kit):
    p = pads_path()
    p.parent.mkdir(parents=True)
    p.write_text('[kits.default]\n"99" = "gong/head"\n"38" = "snare/head"\n')
    m, warnings = load_learned(default_kit)
    assert m == {38: "snare/head"}
    assert len(warnings) == 1 and "kits.default.99" in warnings[0] and "gong/head" in warnings[0]
    p.write_text('[kits.default]\n"200" = "snare/head"\n')
    with pytest.raises(PadMapError) as e:
        load_learned(default_kit)
    assert str(e.value) == f"{p}: kits.default.200: '200' is not a MIDI note 0..127"
    p.write_text("[kits\n")
    with pytest.raises(PadMapError, match="not a valid pads file"):
        save_learned(default_kit, {38: "snare/head"})
    assert p.read_text() == "[kits\n"  # not replaced


def _take(rock_song, hits, **kw):
    song, kit = rock_song
    return Take(Path("songs/rock-beat.toml").resolve(), song.title, kit.name, 100.0, 100.0,
                hits, **kw)


def test_take_saved_in_the_data_folder_and_read_back(rock_song, tmp_path):
    _, kit = rock_song
    hits = [Hit(-0.031, "snare/head", 90, 38), Hit(0.0, "kick/pedal", 110, 36),
            Hit(0.5127, "hihat/bow", 64, 42), Hit(1.25, "tom2/head", 100, 45)]
    take = _take(rock_song, hits, lead_in_beats=4.0, loops=2, block=3)
    before = sorted(os.listdir(Path("songs").resolve()))
    mid, js = save_take(take, kit, {"summary": {"within_25ms": 0.5}})
    assert mid.parent == user_data_dir() / "takes" / "rock-beat"
    assert sorted(os.listdir(Path("songs").resolve())) == before  # nothing beside the song
    back = read_take(mid, kit)
    assert back.tempo == 100.0 and back.lead_in_s == pytest.approx(2.4)
    assert (back.loops, back.block) == (2, 3)
    assert [(h.hitpoint, h.velocity) for h in back.hits] == [(h.hitpoint, h.velocity)
                                                             for h in hits]
    tick = 60 / 100 / 1920
    for a, b in zip(back.hits, hits, strict=True):
        assert abs(a.time - b.time) <= tick / 2 + 1e-9
    doc = json.loads(js.read_text())
    assert doc["take"] == mid.name and doc["tempo"] == 100.0 and doc["loops"] == 2
    # a second take in the same second gets its own name
    mid2, js2 = save_take(take, kit, {})
    assert mid2 != mid and mid2.name.endswith("-2.mid") and mid.read_bytes()
    scores, bad = load_scores()
    assert [p for p, _ in scores] == [js, js2] and bad == []


def test_a_foreign_take_is_read_from_its_start(rock_song, tmp_path):
    from drumtutor.core.formats.midifile import OutNote
    from drumtutor.core.formats.midifile import write as write_midi

    _, kit = rock_song
    f = tmp_path / "daw.mid"
    f.write_bytes(write_midi(f, [OutNote(0, 38, 100), OutNote(1, 99, 100)], 90, (4, 4), "x"))
    t = read_take(f, kit)
    assert t.tempo == 90.0 and t.lead_in_s == 0.0 and t.loops is None
    assert [(h.time, h.hitpoint) for h in t.hits] == [(0.0, "snare/head")]
    assert any("99 ×1" in r for r in t.remarks)


# ---- the recorder, on a scripted input and clock -------------------------------------------


class ScriptedInput:
    """Events due at given clock times; ``poll`` advances the clock by its timeout."""

    def __init__(self, events, clock):
        self.events = sorted(events, key=lambda e: e.time)
        self.clock = clock

    def poll(self, timeout):
        until = self.clock.now + timeout
        due = [e for e in self.events if e.time <= until]
        self.events = self.events[len(due):]
        self.clock.now = until if not due else max(self.clock.now, due[-1].time)
        return due


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_recorder_keeps_hits_on_the_song_clock_with_the_count_in(default_kit):
    clock = Clock()
    # count-in of 4 beats of 0.5 s: the song starts at 102.0
    evs = [on(38, 90, 101.98), Note(102.0, 9, 38, 0, False), on(36, 110, 102.5),
           on(13, 50, 102.7), on(42, 70, 103.0)]
    beats = []
    rec = record(ScriptedInput(evs, clock), PadMap(default_kit), 1.0, [0, 0.5, 1.0, 1.5],
                 2.0, 0.1, on_beat=beats.append, clock=clock)
    assert [(round(h.time, 6), h.hitpoint, h.velocity, h.pitch) for h in rec.hits] == [
        (-0.02, "snare/head", 90, 38), (0.5, "kick/pedal", 110, 36),
        (1.0, "hihat/bow", 70, 42)]
    assert beats == [1, 2, 3, 4, 0] and rec.ended == "end" and rec.unmapped == {13: 1}


def test_recorder_keeps_the_take_when_the_input_goes(default_kit):
    clock = Clock()
    evs = [on(38, 90, 102.1), Gone(102.4, "the device was closed"), on(36, 100, 102.6)]
    rec = record(ScriptedInput(evs, clock), PadMap(default_kit), 5.0, [0], 2.0, 0.1,
                 clock=clock)
    assert rec.ended == "gone" and [h.hitpoint for h in rec.hits] == ["snare/head"]
    assert "went away at 0.40 s" in rec.events[0] and "kept" in rec.events[0]


def test_recorder_stops_on_request_and_on_a_flood(default_kit, monkeypatch):
    clock = Clock()
    stop = iter([False, False, True])
    rec = record(ScriptedInput([on(38, 90, 100.01)], clock), PadMap(default_kit), 60.0,
                 [], 0.0, 0.1, stop=lambda: next(stop), clock=clock)
    assert rec.ended == "stopped" and len(rec.hits) == 1
    monkeypatch.setattr(recorder_mod, "MAX_TAKE_HITS", 50)
    flood = [on(38, 90, 100.5 + i * 1e-5) for i in range(1000)]
    rec = record(ScriptedInput(flood, Clock()), PadMap(default_kit), 60.0, [], 0.0, 0.1,
                 clock=Clock())
    assert rec.ended == "full" and len(rec.hits) == 50 and "flooding" in rec.events[0]


def test_learn_session_asks_each_hitpoint_in_turn(default_kit):
    from drumtutor.core.listen.padmap import learn_session

    clock = Clock()
    # the snare answered twice in one read (a retrigger): only the first counts
    evs = [on(99, 90, 100.5), on(99, 60, 100.5), Note(100.6, 9, 99, 0, False),
           on(71, 80, 101.0)]
    asked = []
    m, skipped = learn_session(ScriptedInput(evs, clock), ["snare/rim", "tom1/head",
                                                           "ride/bell"],
                               asked.append, timeout_s=5.0, clock=clock)
    assert asked == ["snare/rim", "tom1/head", "ride/bell"]
    assert m == {99: "snare/rim", 71: "tom1/head"} and skipped == ["ride/bell"]
    with pytest.raises(PadMapError, match="went away during learn mode"):
        learn_session(ScriptedInput([Gone(100.1, "unplugged")], Clock()), ["snare/rim"],
                      asked.append, clock=Clock())
