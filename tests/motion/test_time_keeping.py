"""The lead hand keeps the time on the hi-hat or ride: its beats stay with it while it is
free, and a ghost note squeezed just before a downbeat goes to the other hand instead of
handing it the downbeat (a GMD pop groove played its bar-5 downbeat left-handed)."""
from __future__ import annotations

from pathlib import Path

import pytest

from drumtutor.core.formats import midi
from drumtutor.core.kit.files import load_kit
from drumtutor.core.motion.planner import plan
from drumtutor.core.song.model import Block, Note, Song
from drumtutor.core.timeline.strokes import strokes

ROOT = Path(__file__).resolve().parents[2]
POP = ROOT.parent / "shared" / "testdata" / "gmd" / "gmd_drummer7__session2__96_pop_142_beat_4-4.mid"


@pytest.fixture(scope="module")
def kit():
    return load_kit(ROOT / "kits" / "default.toml")


def _beats_off_the_lead(kit, ss) -> list[tuple[float, str]]:
    """Hi-hat/ride beats the left hand plays while the right plays nothing at that instant."""
    at: dict[float, list] = {}
    for s in ss:
        at.setdefault(round(s.time, 6), []).append(s)
    return [(s.time, s.hitpoint) for s in ss
            if s.limb == "LH" and s.grace == 0 and s.accent > 0
            and s.hitpoint.split("/")[0] in ("hihat", "ride")
            and not any(o.limb == "RH" for o in at[round(s.time, 6)])]


def test_a_ghost_before_the_downbeat_goes_to_the_other_hand(kit):
    """Hi-hat 8ths with a soft stroke a third of a 1/32 before the next bar's downbeat
    (70 ms at 142 BPM): the right hand keeps the downbeat, the left takes the ghost."""
    bar = {("hihat/bow", s): Note(100 if s % 8 == 0 else 70) for s in range(0, 32, 4)}
    bar[("snare/head", 8)] = Note(110)
    bar[("snare/head", 24)] = Note(110)
    first = dict(bar)
    first[("hihat/bow", 31)] = Note(12, offset=-1)  # ghost just before bar 2
    song = Song(title="ghost", tempo=142.0,
                blocks=[Block(length=32, notes=first), Block(length=32, notes=dict(bar))])
    ss = plan(kit, strokes(kit, song))
    by = {(s.block, s.step, s.hitpoint): s.limb for s in ss}
    assert by[(0, 31, "hihat/bow")] == "LH"
    assert by[(1, 0, "hihat/bow")] == "RH"
    assert all(by[(b, s, "hihat/bow")] == "RH" for b in (0, 1) for s in range(0, 32, 4))
    assert _beats_off_the_lead(kit, ss) == []


@pytest.mark.skipif(not POP.exists(), reason="../shared/testdata/gmd is absent")
def test_a_real_pop_groove_keeps_its_beats_in_the_lead_hand(kit):
    song, _ = midi.read(POP, kit)
    song.blocks = song.blocks[:8]
    ss = plan(kit, strokes(kit, song))
    assert _beats_off_the_lead(kit, ss) == []


GMD = sorted((ROOT.parent / "shared" / "testdata" / "gmd").glob("*.mid"))


@pytest.mark.slow
@pytest.mark.skipif(not GMD, reason="../shared/testdata/gmd is absent")
@pytest.mark.parametrize("path", GMD, ids=lambda p: p.stem)
def test_every_gmd_groove_keeps_its_beats_in_the_lead_hand(kit, path):
    song, _ = midi.read(path, kit)
    song.blocks = song.blocks[:8]
    ss = plan(kit, strokes(kit, song))
    assert _beats_off_the_lead(kit, ss) == []
    # no arm crossed over the other onto the ride while the right hand plays a drum
    at: dict[float, dict[str, str]] = {}
    for s in ss:
        if s.limb in ("RH", "LH"):
            at.setdefault(round(s.time, 6), {})[s.limb] = s.hitpoint
    crossed = [(t, h) for t, h in at.items() if h.get("LH", "").startswith("ride")
               and "RH" in h and not h["RH"].startswith(("ride", "crash"))]
    assert crossed == []
