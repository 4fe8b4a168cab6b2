"""Blocks with a meter and a tempo of their own: the song file (format_version 3 only when
needed, old files still load, an older reader refuses rather than loses them), the edits
(undo / redo), the tempo map the timeline times the strokes by, practice scaling, and the
metronome and count-in following each block's meter and tempo, sample by sample."""
from __future__ import annotations

import copy
import tomllib

import numpy as np
import pytest

from drumtutor.core.base.errors import Problems
from drumtutor.core.edit.document import KEEP, AddBlock, Document, EditRefused, SetBlock, SetMeter
from drumtutor.core.song.files import load_song, parse_song, save_song, song_to_toml
from drumtutor.core.song.model import Block, Meter, Note, Song
from drumtutor.core.timeline.strokes import length_seconds, strokes
from drumtutor.core.timeline.tempomap import TempoMap, played_tempos
from tests.conftest import ROOT


def sectioned() -> Song:
    """Two bars of 4/4 at 120, two of 6/8 at 90 (their own), one of 7/8 at the song's."""
    four = {("kick/pedal", 0): Note(100), ("snare/head", 8): Note(90),
            ("hihat/bow", 16): Note(80), ("snare/head", 24): Note(95)}
    six = {("kick/pedal", 0): Note(100), ("snare/head", 12): Note(90),
           ("hihat/bow", 4): Note(70), ("hihat/bow", 16): Note(70)}
    seven = {("kick/pedal", 0): Note(100), ("snare/head", 8): Note(90),
             ("snare/head", 16): Note(90)}
    return Song(title="sections", kit_ref="../kits/default.toml", tempo=120.0,
                meter=Meter(4, 4),
                blocks=[Block(32, notes=dict(four)), Block(32, notes=dict(four)),
                        Block(24, notes=dict(six), meter=Meter(6, 8), tempo=90.0),
                        Block(24, notes=dict(six), meter=Meter(6, 8), tempo=90.0),
                        Block(28, notes=dict(seven), meter=Meter(7, 8))])


def parse(text: str, kit) -> tuple[Song, list]:
    problems = Problems("t.toml")
    song = parse_song(tomllib.loads(text), kit, problems)
    return song, [str(p) for p in problems.items]


# ---- the file ---------------------------------------------------------------------------

def test_the_file_says_block_meters_and_tempos_in_version_3_only_when_needed(default_kit):
    song = sectioned()
    text = song_to_toml(song, default_kit)
    assert text.startswith("format_version = 3\n")
    # The smallest file that says it: the keys only on the blocks that have them.
    assert text.count('meter = "6/8"') == 2 and text.count("tempo = 90\n") == 2
    assert text.count('meter = "7/8"') == 1 and text.count("tempo = ") == 3  # + the song's
    back, problems = parse(text, default_kit)
    assert problems == [] and back == song
    # A song whose blocks all follow the song stays a version 2 file (older programs read it).
    plain = Song(title="plain", kit_ref="k.toml", blocks=[Block(32)])
    assert song_to_toml(plain, default_kit).startswith("format_version = 2\n")


def test_old_files_load_and_new_keys_need_version_3(default_kit, tmp_path):
    for demo in ("rock-beat", "waltz", "shuffle"):
        s, _ = load_song(ROOT / "songs" / f"{demo}.toml")
        assert not s.has_block_settings
    v1 = ('format_version = 1\ntitle = "x"\nkit = "k"\nmeter = "4/4"\ntempo = 90\n'
          '[[blocks]]\nlength = 32\n[blocks.notes]\n"snare/head" = ["8:100"]\n')
    song, problems = parse(v1, default_kit)
    assert problems == [] and song.blocks[0].notes[("snare/head", 8)].velocity == 100
    # Version 2 cannot carry them: said, with the version that can.
    v2 = v1.replace("format_version = 1", "format_version = 2").replace(
        "length = 32", 'length = 24\nmeter = "6/8"')
    _, problems = parse(v2, default_kit)
    assert len(problems) == 1 and "blocks[0]" in problems[0] and "format_version = 3" in \
        problems[0], problems
    # A newer version than this program reads is refused by name (nothing lost silently).
    _, problems = parse(v1.replace("format_version = 1", "format_version = 4"), default_kit)
    assert any("unsupported version 4" in p and "1 and 2 and 3" in p for p in problems)


@pytest.mark.parametrize("block,message", [
    ('meter = "6/8"\nlength = 32', "1..24"),  # longer than a bar of its own meter
    ('meter = "11/8"\nlength = 32', "11/8 is not supported"),
    ("tempo = 0.5\nlength = 32", "tempo"),
    ('meter = "6/8"\nlength = 24\n[blocks.notes]\n"snare/head" = ["8+:100"]',
     "triplet offsets exist where the beat divides in two (2/4, 4/4, 5/4, 7/4), not in 6/8"),
])
def test_bad_block_settings_are_one_line_errors_naming_the_place(default_kit, block, message):
    text = (f'format_version = 3\ntitle = "x"\nkit = "k"\nmeter = "4/4"\ntempo = 90\n'
            f"[[blocks]]\n{block}\n")
    _, problems = parse(text, default_kit)
    assert len(problems) == 1 and message in problems[0] and "blocks[0]" in problems[0], \
        problems


def test_saved_and_reopened_identical(default_kit, tmp_path):
    kits = tmp_path / "kits"
    kits.mkdir()
    default_kit.path = None
    from drumtutor.core.kit.files import save_kit

    save_kit(default_kit, kits / "default.toml")
    song = sectioned()
    save_song(song, tmp_path / "s.toml", default_kit)
    back, _ = load_song(tmp_path / "s.toml")
    assert back == song


# ---- the edits --------------------------------------------------------------------------

def test_block_settings_are_edits_with_undo_and_redo(default_kit):
    song = Song(blocks=[Block(32, notes={("snare/head", 8): Note(100)}), Block(32)])
    doc = Document(default_kit, song)
    doc.apply(SetBlock(1, Meter(6, 8), 90.0))
    b = doc.song.blocks[1]
    assert (b.meter, b.tempo, b.length) == (Meter(6, 8), 90.0, 24)  # a whole bar stays one
    # A block added after it goes on in its meter and tempo (as the app adds them).
    doc.apply(AddBlock(2, meter=b.meter, tempo=b.tempo))
    assert doc.song.meter_of(2) == Meter(6, 8) and doc.song.tempo_of(2) == 90.0
    assert doc.song.blocks[2].length == 24
    # The song's meter changes only the blocks that follow it.
    doc.apply(SetMeter(3, 4))
    assert [doc.song.blocks[i].length for i in range(3)] == [24, 24, 24]
    assert [str(doc.song.meter_of(i)) for i in range(3)] == ["3/4", "6/8", "6/8"]
    doc.apply(SetBlock(1, KEEP, None))
    assert doc.song.tempo_of(1) == doc.song.tempo and doc.song.meter_of(1) == Meter(6, 8)
    for _ in range(4):
        doc.undo()
    assert doc.song.blocks[1].meter is None and doc.song.blocks[1].length == 32
    doc.redo()
    assert doc.song.blocks[1].meter == Meter(6, 8)
    # Refusals change nothing: triplet offsets in a 6/8 block, a tempo out of range.
    doc.song.blocks[0].notes[("snare/head", 8)].offset = 1
    before = copy.deepcopy(doc.song)
    with pytest.raises(EditRefused, match="no triplet offsets"):
        doc.apply(SetBlock(0, Meter(6, 8), 80.0))
    with pytest.raises(EditRefused, match="tempo must be"):
        doc.apply(SetBlock(1, KEEP, 500.0))
    assert doc.song == before


# ---- the tempo map and the timeline -----------------------------------------------------

def _expected_times(song: Song, tempo: float | None = None) -> dict[tuple[int, str, int], float]:
    """Each note's time, added up block by block by hand: a 1/32 step is 60 / bpm / 8 s."""
    out, t0 = {}, 0.0
    for bi, (b, bpm) in enumerate(zip(song.blocks, played_tempos(song, tempo))):
        step = 60.0 / bpm / 8
        for (h, s), n in b.notes.items():
            out[(bi, h, s)] = t0 + (s + n.offset / 3) * step
        t0 += b.length * step
    return out


def test_strokes_are_timed_by_each_blocks_tempo(default_kit):
    song = sectioned()
    got = {(s.block, s.hitpoint, s.step): s.time for s in strokes(default_kit, song)}
    want = _expected_times(song)
    assert got.keys() == want.keys()
    assert all(abs(got[k] - want[k]) < 1e-12 for k in want)
    # 2 bars of 4/4 at 120 (4 s), 2 of 6/8 at 90 (4 s), 1 of 7/8 at 120 (1.75 s)
    assert length_seconds(song) == pytest.approx(9.75)
    # Practice at 60 (the song's tempo halved): every block at half its tempo, twice as long.
    assert played_tempos(song, 60.0) == [60.0, 60.0, 45.0, 45.0, 60.0]
    slow = {(s.block, s.hitpoint, s.step): s.time for s in strokes(default_kit, song, 60.0)}
    assert all(abs(slow[k] - 2 * got[k]) < 1e-9 for k in got)
    # Each stroke knows its place in its block's meter (the planner's accents).
    acc = {(s.block, s.step): s.accent for s in strokes(default_kit, song)}
    assert acc[(2, 0)] == 2 and acc[(2, 12)] == 1 and acc[(2, 4)] == 0  # 6/8: 2 beats
    assert acc[(4, 8)] == 1 and acc[(4, 16)] == 1  # 7/8 as 2+2+3


def test_one_tempo_songs_keep_their_times_to_the_bit(default_kit):
    song, _ = load_song(ROOT / "songs" / "tom-fill.toml")
    ts = 60.0 / (song.tempo * 24)
    assert TempoMap.of_song(song).uniform
    assert all(s.time == s.tick * ts for s in strokes(default_kit, song) if s.grace == 0)


def test_tempo_map_inverse_and_loops():
    tm = TempoMap.build([32, 24, 28], [120.0, 90.0, 120.0])
    assert not tm.uniform and len(tm.starts) == 3
    for tick in (0, 50, 96, 97, 150, 168, 200, 251):
        assert tm.ticks(tm.seconds(tick)) == pytest.approx(tick)
    # neighbours of the same tempo are one segment
    assert TempoMap.build([32, 32, 24], [100.0, 100.0, 80.0]).starts == (0, 192)


def test_planner_strength_follows_each_beat_of_the_block():
    from drumtutor.core.motion.planner import _subdivision_strong

    # A 6/8 bar of eighths (12 ticks apart): each dotted-quarter beat starts strong (R L R
    # R L R), where counting from the song's first tick would make the 4th eighth weak.
    ticks = [0, 12, 24, 36, 48, 60]
    beats = [(0, 36)] * 3 + [(36, 36)] * 3
    assert [_subdivision_strong(ticks, k, beats) for k in range(6)] == \
        [True, False, True, True, False, True]
    assert _subdivision_strong(ticks, 3) is False  # no beats known: as before


# ---- the metronome and the count-in, as samples -----------------------------------------

def _onsets(audio: np.ndarray, rate: int) -> list[int]:
    """Samples where sound starts after at least 20 ms of silence."""
    loud = np.nonzero(np.abs(audio).max(axis=1) > 1e-4)[0]
    out, last = [], -rate
    for i in loud:
        if i - last > 0.02 * rate:
            out.append(int(i))
        last = i
    return out


def test_metronome_clicks_follow_each_blocks_meter_and_tempo(default_kit):
    from drumtutor.core.audio.mixer import VoiceBank
    from drumtutor.core.audio.render import render
    from drumtutor.core.audio.schedule import METRONOME_ACCENT, Program, Score

    rate = 44100
    song = sectioned()
    for b in song.blocks:
        b.notes.clear()  # the clicks alone
    score = Score.from_song(default_kit, song)
    bank = VoiceBank(rate)
    out = render(bank, score, metronome=True, count_in=True)
    # Expected clicks: a count-in bar of block 1's 4/4 at 120, then each block's beats at
    # its tempo, the first of each bar accented.
    want, accents, t0 = [], [], 0.0
    for i in range(4):
        want.append(-2.0 + i * 0.5)
        accents.append(i == 0)
    for b, bpm in zip(song.blocks, played_tempos(song)):
        m = song.meter_of(song.blocks.index(b)) if b.meter is None else b.meter
        step = 60.0 / bpm / 8
        for beat in m.beats:
            want.append(t0 + beat * step)
            accents.append(beat == 0)
        t0 += b.length * step
    got = _onsets(out.audio, rate)
    assert got == [out.song_start + round(t * rate) for t in want]
    prog = Program.build(bank, score, None, True)
    accent_sound = bank.voices[METRONOME_ACCENT].layers[0].sound
    clicks = prog.clicks(0, score.length_ticks)
    assert [bool(s == accent_sound) for s in clicks.sound] == accents[4:]
    # The count-in before the 6/8 block (looped) is a bar of 6/8 at 90: two clicks 1 s apart.
    ci = prog.count_in(0.0, 0, prog.span(2)[0])
    assert list(np.round(ci.time, 9)) == [-2.0, -1.0]
