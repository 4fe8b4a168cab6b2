"""Each Groove MIDI Dataset performance, played as a take against its own import: every
main note matched, and where the importer placed every hit, the per-note errors are the
performance's offsets from the imported grid (the import report's, ±1 ms).

Grace notes are left out of the exact check: the importer writes a flam's grace at a fixed
lead before its main note (and on the main note's hitpoint), not where it was played. Where
the importer dropped hits (a second hit in one 1/32 step on a row), a note may be matched
to the dropped hit instead of the kept one: the scorer cannot know which the import kept.
Files over 6 KB (half the set, ~25 s) run with ``-m slow``."""
from __future__ import annotations

import pytest

from drumtutor.core.formats import midi
from drumtutor.core.listen.score import score
from drumtutor.core.listen.take import read_take
from drumtutor.core.timeline.strokes import strokes
from tests.conftest import TESTDATA

GMD = sorted((TESTDATA / "gmd").glob("*.mid")) if (TESTDATA / "gmd").is_dir() else []
SMALL = 6000


@pytest.mark.skipif(not GMD, reason=f"no Groove MIDI Dataset files in {TESTDATA / 'gmd'}")
@pytest.mark.parametrize("path", [
    pytest.param(p, id=p.stem[4:40], marks=[pytest.mark.slow] if p.stat().st_size > SMALL
                 else []) for p in GMD])
def test_a_performance_scores_as_its_own_offsets(path, default_kit):
    song, report = midi.read(path, default_kit)
    take = read_take(path, default_kit)
    assert take.lead_in_s == 0 and take.tempo == song.tempo
    ss = strokes(default_kit, song, take.tempo)
    result = score(ss, take.hits)
    main = [g for g in result.graded if g.note.grace == 0]
    assert all(g.hit is not None for g in main), [g.note for g in main if g.hit is None][:3]
    # every hit is a note's or an extra: none lost
    assert sum(g.hit is not None for g in result.graded) + len(result.extra) == len(take.hits)
    if report.reported == 0:
        got = sorted(abs(g.error) * 1000 for g in main)
        want = sorted(report.errors_ms)
        assert len(got) == len(want)
        assert max(abs(a - b) for a, b in zip(got, want, strict=True)) <= 1.0
