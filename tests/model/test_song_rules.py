"""Playability rules, auto-update and undo/redo, as the song editor meets them."""
from __future__ import annotations

import pytest

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.edit.document import (
    AddBlock,
    AddPart,
    CopyBlock,
    DeleteBlock,
    Document,
    EditRefused,
    MirrorKit,
    MoveBlock,
    MovePart,
    RemovePart,
    RenamePart,
    ResizeBlock,
    SetMeter,
    SetNote,
    SetRow,
    SetTempo,
    StrikeCell,
)
from drumtutor.core.song.model import Block, Song
from drumtutor.core.song.rules import check_note, song_violations
from drumtutor.core.timeline.strokes import strokes


@pytest.fixture
def doc(default_kit):
    return Document(default_kit, Song(blocks=[Block()]))


def test_rule_1_at_most_two_stick_strokes(doc):
    doc.apply(SetNote(0, "snare/head", 8))
    doc.apply(SetNote(0, "hihat/bow", 8))
    doc.apply(SetNote(0, "kick/pedal", 8))  # feet do not count
    v = check_note(doc.kit, doc.song, 0, "crash1/edge", 8)
    assert not v and "two stick strokes" in v.reason
    with pytest.raises(EditRefused, match="two hands"):
        doc.apply(SetNote(0, "crash1/edge", 8))
    # A third of a step later is another instant.
    doc.apply(SetNote(0, "crash1/edge", 8, offset=1))


def test_rule_2_two_hitpoints_of_one_drum(doc):
    doc.apply(SetNote(0, "snare/head", 0))
    v = check_note(doc.kit, doc.song, 0, "snare/rim", 0)
    assert not v and "same drum" in v.reason
    assert check_note(doc.kit, doc.song, 0, "snare/rim", 1)


def test_rule_3_the_foot_chick_under_a_stick_stroke_is_allowed(doc):
    """The thesis refused the pedal and a stick on the hi-hat at one instant; drummers play
    it all the time (a stroke with the foot's chick under it), closed or as the cymbals
    close. Two sticks on one hi-hat at once are still refused."""
    doc.apply(SetNote(0, "hihat/pedal", 8))
    assert check_note(doc.kit, doc.song, 0, "hihat/bow", 8)
    assert check_note(doc.kit, doc.song, 0, "hihat/bow", 8, hihat="half")
    doc.apply(SetNote(0, "hihat/bow", 4, hihat="open"))
    assert check_note(doc.kit, doc.song, 0, "hihat/pedal", 4)
    doc.apply(SetNote(0, "hihat/bow", 8))
    doc.apply(SetNote(0, "hihat/edge", 12))
    v = check_note(doc.kit, doc.song, 0, "hihat/bow", 12)  # two sticks on one cymbal: no
    assert not v and "same drum" in v.reason
    assert song_violations(doc.kit, doc.song) == []


def test_offsets_only_in_4_4_and_within_the_block(doc):
    doc.apply(SetNote(0, "snare/head", 5, offset=1))
    assert not check_note(doc.kit, doc.song, 0, "snare/head", 0, offset=-1)
    with pytest.raises(EditRefused):
        doc.apply(SetMeter(3, 4))  # the offset note would be lost
    doc.song.blocks[0].notes.clear()
    doc.apply(SetMeter(3, 4))
    assert doc.song.blocks[0].length == 24
    v = check_note(doc.kit, doc.song, 0, "snare/head", 5, offset=1)
    assert not v and "4/4" in v.reason
    assert not check_note(doc.kit, doc.song, 0, "snare/head", 24)  # past the bar


def test_velocity_range(doc):
    assert not check_note(doc.kit, doc.song, 0, "snare/head", 0, velocity=0)
    assert not check_note(doc.kit, doc.song, 0, "snare/head", 0, velocity=129)
    assert check_note(doc.kit, doc.song, 0, "snare/head", 0, velocity=128)


def test_strike_cell_like_the_thesis_click(doc):
    doc.apply(StrikeCell(0, "snare/head", 0, velocity=50))
    assert doc.song.blocks[0].note("snare/head", 0).velocity == 50
    doc.apply(StrikeCell(0, "snare/head", 0))
    assert doc.song.blocks[0].note("snare/head", 0).velocity == 30
    doc.apply(StrikeCell(0, "snare/head", 0))
    doc.apply(StrikeCell(0, "snare/head", 0))  # 10 - 20 <= 0: deleted
    assert doc.song.blocks[0].note("snare/head", 0) is None


def test_removing_a_drum_reports_and_removes_its_notes(doc):
    doc.apply(SetNote(0, "tom1/head", 0))
    doc.apply(SetNote(0, "tom1/head", 4))
    doc.apply(SetRow("tom1/head", volume=0.5))
    result = doc.apply(RemovePart("tomholder1"))
    assert any("removed 2 notes on tom1/head" in d for d in result.dropped)
    assert all(h != "tom1/head" for (h, _) in doc.song.blocks[0].notes)
    assert "tom1/head" not in doc.song.rows
    # Undo brings the drum and its notes back exactly.
    doc.undo()
    assert doc.song.blocks[0].note("tom1/head", 4) is not None
    assert doc.song.rows["tom1/head"].volume == 0.5


def test_adding_a_drum_adds_its_rows(doc):
    doc.apply(AddPart("root", "cymbal-stand"))
    doc.apply(AddPart("cymbalstand2", "splash"))
    assert "splash1/edge" in doc.kit.hitpoint_ids()
    doc.apply(SetNote(0, "splash1/edge", 0))


def test_renaming_a_part_keeps_its_notes(doc):
    doc.apply(SetNote(0, "floortom1/head", 12, velocity=77))
    doc.apply(SetRow("floortom1/head", mute=True))
    doc.apply(RenamePart("floortom1", "floor"))
    assert doc.song.blocks[0].note("floor/head", 12).velocity == 77
    assert doc.song.rows["floor/head"].mute
    assert strokes(doc.kit, doc.song)[0].hitpoint == "floor/head"


def test_undo_redo_every_kind_of_edit(doc):
    base = doc.snapshot()
    edits = [SetNote(0, "snare/head", 8), SetTempo(150), AddBlock(1), CopyBlock(0),
             MoveBlock(0, 2), ResizeBlock(1, 16), DeleteBlock(1), MovePart("snare", "y", 0.05),
             AddPart("root", "cymbal-stand"), MirrorKit(), SetRow("snare/head", solo=True)]
    states = [doc.snapshot()]
    for e in edits:
        doc.apply(e)
        states.append(doc.snapshot())
    for i in range(len(edits), 0, -1):
        assert doc.snapshot() == states[i]
        assert doc.undo() is not None
    assert doc.snapshot() == base and doc.undo() is None
    for i in range(1, len(edits) + 1):
        doc.redo()
        assert doc.snapshot() == states[i]
    assert doc.redo() is None


def test_refused_edit_changes_nothing(doc):
    before = doc.snapshot()
    with pytest.raises(EditRefused):
        doc.apply(SetTempo(201))
    with pytest.raises(DrumtutorError):
        doc.apply(MovePart("kick", "y", 0.1))
    assert doc.snapshot() == before and not doc.can_undo


def test_blocks_add_copy_move_delete(doc):
    doc.apply(SetNote(0, "kick/pedal", 0))
    doc.apply(CopyBlock(0))
    doc.apply(AddBlock(2, length=8))
    assert [b.length for b in doc.song.blocks] == [32, 32, 8]
    doc.apply(MoveBlock(2, 0))
    assert [b.length for b in doc.song.blocks] == [8, 32, 32]
    doc.apply(DeleteBlock(0))
    assert len(doc.song.blocks) == 2
    with pytest.raises(EditRefused, match="one bar"):
        doc.apply(AddBlock(0, length=33))


def test_strokes_times_follow_tempo_triplets_and_blocks(doc):
    doc.apply(SetTempo(120))
    doc.apply(SetNote(0, "snare/head", 8))
    doc.apply(SetNote(0, "hihat/bow", 5, offset=1))
    doc.apply(CopyBlock(0))
    ss = strokes(doc.kit, doc.song)
    step = 60 / 120 / 8
    assert [s.time for s in ss] == pytest.approx(
        [5.333333 * step, 8 * step, (32 + 5.333333) * step, 40 * step], rel=1e-6)
    slow = strokes(doc.kit, doc.song, tempo=60)
    assert slow[1].time == pytest.approx(2 * ss[1].time)
    looped = strokes(doc.kit, doc.song, block=1, loops=3)
    assert len(looped) == 6 and looped[2].time == pytest.approx((32 + 5 + 1 / 3) * step)
