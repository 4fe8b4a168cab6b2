"""Hand planner principles, pinned on reference stickings of our own.

Each case is a rhythm with the sticking a drummer would play, and why. The default
(``natural``) planner must match them; the ``thesis`` planner is the baseline it beats.
"""
from __future__ import annotations

import copy

import pytest

from drumtutor.core.edit.document import Document, SetNote, SetTempo
from drumtutor.core.kit import ops
from drumtutor.core.motion.plan import planned_strokes
from drumtutor.core.motion.planner import plan, unreachable_strokes
from drumtutor.core.song.model import Block, Song
from drumtutor.core.timeline.strokes import strokes


def make(kit, tempo, notes):
    doc = Document(copy.deepcopy(kit), Song(blocks=[Block()]))
    doc.apply(SetTempo(tempo))
    for hid, steps in notes.items():
        for s in steps:
            doc.apply(SetNote(0, hid, s, 100))
    return doc.kit, doc.song


def sticking(kit, song, planner="natural"):
    """{hitpoint: "R-L-..."} one character per 1/32 step."""
    rows: dict[str, list[str]] = {}
    for s in planned_strokes(kit, song, planner=planner):
        if s.limb in ("RH", "LH"):
            rows.setdefault(s.hitpoint, ["-"] * song.blocks[0].length)[s.step] = s.limb[0]
    return {h: "".join(c) for h, c in rows.items()}


ROCK = {"hihat/bow": range(0, 32, 4), "snare/head": [8, 24], "kick/pedal": [0, 16, 20]}
FILL = {"snare/head": [0, 2, 4, 6], "tom1/head": [8, 10, 12, 14],
        "tom2/head": [16, 18, 20, 22], "floortom1/head": [24, 26, 28, 30]}

# (name, tempo, notes, expected sticking per row, reasoning)
REFERENCE = [
    ("rock 8ths", 100, ROCK,
     {"hihat/bow": "R---R---R---R---R---R---R---R---", "snare/head": "--------L---------------L-------"},
     ("The lead hand keeps time on the hi-hat (crossed over the left), the left takes the "
      "backbeat; 8ths at 100 BPM are easy for one hand, so no alternation on the hat.")),
    ("one-handed 16th hats", 96,
     {"hihat/bow": range(0, 32, 2), "snare/head": [8, 24], "kick/pedal": [0, 6, 20]},
     {"hihat/bow": "R-R-R-R-R-R-R-R-R-R-R-R-R-R-R-R-", "snare/head": "--------L---------------L-------"},
     "16ths at 96 BPM (6.4 strokes/s) are played one-handed: the time-keeping stays in the lead hand."),
    ("16th hats at 112 with backbeat", 112,
     {"hihat/bow": range(0, 32, 2), "snare/head": [8, 24], "kick/pedal": [0, 16]},
     {"hihat/bow": "R-R-R-R-R-R-R-R-R-R-R-R-R-R-R-R-", "snare/head": "--------L---------------L-------"},
     ("Still one hand at 112 BPM (7.5 strokes/s); the left stays on the snare, crossed "
      "under the right, rather than grabbing odd hi-hat notes.")),
    ("tom fill singles", 110, FILL,
     {"snare/head": "R-L-R-L-------------------------", "tom1/head": "--------R-L-R-L-----------------",
      "tom2/head": "----------------R-L-R-L---------", "floortom1/head": "------------------------R-L-R-L-"},
     ("A 16th-note fill is alternating single strokes with the lead hand on the 8ths, "
      "moving left to right around the kit without crossing.")),
    ("ascending fill", 100,
     {"floortom1/head": [0, 2, 4, 6], "tom2/head": [8, 10, 12, 14],
      "tom1/head": [16, 18, 20, 22], "snare/head": [24, 26, 28, 30]},
     {"floortom1/head": "R-L-R-L-------------------------",
      "tom2/head": "--------R-L-R-L-----------------",
      "tom1/head": "----------------R-L-R-L---------",
      "snare/head": "------------------------R-L-R-L-"},
     ("Right to left is still singles with the lead hand on the 8ths: at each change of "
      "drum the right arm passes the left, which is already on its way.")),
    ("ride and backbeat", 120, {"ride/bow": range(0, 32, 4), "snare/head": [8, 24]},
     {"ride/bow": "R---R---R---R---R---R---R---R---", "snare/head": "--------L---------------L-------"},
     "The ride on the right is the lead hand's; the backbeat goes to the other hand."),
    ("hands on their side", 100, {"crash1/edge": [0], "floortom1/head": [0]},
     {"crash1/edge": "L" + "-" * 31, "floortom1/head": "R" + "-" * 31},
     "Two strokes at once on opposite sides: each hand takes the drum on its side."),
    ("32nd roll", 100, {"snare/head": range(32)},
     {"snare/head": "RL" * 16},
     "A fast single-stroke roll alternates strictly, lead hand first."),
]


def _agreement(got: dict, want: dict) -> float:
    total = same = 0
    for h, w in want.items():
        g = got.get(h, "")
        for a, b in zip(w, g.ljust(len(w), "-")):
            if a != "-":
                total += 1
                same += a == b
    return same / total


@pytest.mark.parametrize("name,tempo,notes,want,why", REFERENCE, ids=[r[0] for r in REFERENCE])
def test_natural_planner_matches_reference(default_kit, name, tempo, notes, want, why):
    kit, song = make(default_kit, tempo, notes)
    got = sticking(kit, song)
    for h, w in want.items():
        assert got[h] == w, f"{name}: {h}\n want {w}\n  got {got[h]}\n ({why})"


def test_natural_beats_thesis_on_the_reference_set(default_kit):
    nat = thes = 0.0
    for _, tempo, notes, want, _ in REFERENCE:
        kit, song = make(default_kit, tempo, notes)
        nat += _agreement(sticking(kit, song, "natural"), want)
        thes += _agreement(sticking(kit, song, "thesis"), want)
    assert nat == pytest.approx(len(REFERENCE))
    assert thes < nat - 1.0  # the baseline misses whole cases (alternating hats, RRRR fills)


def test_mirrored_kit_mirrors_every_choice(default_kit):
    lefty = ops.mirror_kit(default_kit)
    swap = str.maketrans("RL", "LR")
    for _, tempo, notes, _, _ in REFERENCE:
        a = sticking(*make(default_kit, tempo, notes))
        b = sticking(*make(lefty, tempo, notes))
        assert b == {h: s.translate(swap) for h, s in a.items()}


def test_fast_time_keeping_is_shared_between_hands(default_kit):
    kit, song = make(default_kit, 160, {"hihat/bow": range(0, 32, 2), "kick/pedal": [0, 16]})
    got = sticking(kit, song)["hihat/bow"]
    assert got == "R-L-" * 8  # 16ths at 160 BPM: too fast for one hand, the lead on the 8ths
    kit, song = make(default_kit, 100, {"hihat/bow": range(0, 32, 2)})
    assert set(sticking(kit, song)["hihat/bow"].replace("-", "")) == {"R"}


def test_no_stroke_is_given_to_a_hand_that_cannot_get_there(default_kit):
    # 32nds at 200 BPM: 26.7 strokes/s, only possible with both hands alternating.
    kit, song = make(default_kit, 200, {"snare/head": range(32)})
    assert unreachable_strokes(kit, planned_strokes(kit, song)) == []
    # 16ths at 200 BPM jumping around the kit: possible only when the hands share the
    # work by where the drums are. The baseline sends a hand where it cannot get in time.
    jumps = ["hihat/bow", "snare/head", "tom2/head", "snare/head", "snare/head", "snare/head",
             "ride/bow", "hihat/bow", "snare/head", "floortom1/head", "ride/bow", "tom1/head",
             "floortom1/head", "ride/bow", "snare/head", "hihat/bow"]
    notes: dict[str, list[int]] = {}
    for i, h in enumerate(jumps):
        notes.setdefault(h, []).append(2 * i)
    kit, song = make(default_kit, 200, notes)
    assert unreachable_strokes(kit, planned_strokes(kit, song)) == []
    assert len(unreachable_strokes(kit, planned_strokes(kit, song, planner="thesis"))) >= 3


def test_priorities_from_the_kit_still_matter(default_kit):
    kit, song = make(default_kit, 100, {"tom2/head": [0, 16]})
    assert set(sticking(kit, song)["tom2/head"].replace("-", "")) <= {"R", "L"}
    ops.set_priority(kit, "tom2", -3)
    assert set(sticking(kit, song)["tom2/head"].replace("-", "")) == {"L"}
    ops.set_priority(kit, "tom2", 3)
    assert set(sticking(kit, song)["tom2/head"].replace("-", "")) == {"R"}


def test_feet_take_their_pedals_and_a_double_pedal_splits(default_kit):
    kit, song = make(default_kit, 100, {"kick/pedal": [0, 8], "hihat/pedal": [8, 24]})
    limbs = {(s.hitpoint, s.step): s.limb for s in planned_strokes(kit, song)}
    assert limbs[("kick/pedal", 0)] == "RF" and limbs[("hihat/pedal", 8)] == "LF"
    ops.add_part(kit, "kick", "double-pedal")
    kit2, song2 = make(kit, 120, {"kick/pedal": range(0, 32, 2)})
    feet = [s.limb for s in planned_strokes(kit2, song2)]
    assert feet[:4] == ["RF", "LF", "RF", "LF"]


def test_every_stroke_gets_a_limb_and_the_thesis_planner_runs(rock_song):
    song, kit = rock_song
    for planner in ("natural", "thesis"):
        ss = planned_strokes(kit, song, planner=planner)
        assert all(s.limb in ("RH", "LH", "RF", "LF") for s in ss)
    with pytest.raises(ValueError):
        plan(kit, strokes(kit, song), planner="nope")



def test_triplet_fill_alternates(default_kit):
    # Eighth-note triplets around the kit (3 per beat, written with the third-step offsets):
    # single strokes throughout, whatever the drum's own priority.
    doc = Document(copy.deepcopy(default_kit), Song(blocks=[Block()]))
    doc.apply(SetTempo(90))
    drums = ["snare/head", "tom1/head", "tom2/head", "floortom1/head"]
    for beat, hid in enumerate(drums):
        for step, off in ((beat * 8, 0), (beat * 8 + 3, -1), (beat * 8 + 5, 1)):
            doc.apply(SetNote(0, hid, step, 100, off))
    hands = "".join(s.limb[0] for s in planned_strokes(doc.kit, doc.song))
    assert hands == "RL" * 6
    thesis = "".join(s.limb[0] for s in planned_strokes(doc.kit, doc.song, planner="thesis"))
    assert thesis != hands
