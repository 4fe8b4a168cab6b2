"""The scorer on synthetic takes with known offsets, misses and extras."""
from __future__ import annotations

import copy
import statistics
from dataclasses import replace

import pytest

from drumtutor.core.listen import score as score_mod
from drumtutor.core.listen.padmap import translation
from drumtutor.core.listen.score import Hit, histogram_lines, score, summary_line
from drumtutor.core.timeline.strokes import strokes


@pytest.fixture
def take(rock_song):
    song, kit = rock_song
    ss = strokes(kit, song)
    assert len(ss) > 20
    return kit, ss


def perfect(ss, shift=0.0):
    return [Hit(s.time + shift, s.hitpoint, s.velocity) for s in ss]


def test_all_early_by_20ms_scores_exactly(take):
    _, ss = take
    r = score(ss, perfect(ss, -0.020))
    assert all(g.hit is not None for g in r.graded) and r.extra == []
    assert all(g.error == pytest.approx(-0.020, abs=1e-9) for g in r.graded)
    s = r.to_json()["summary"]
    assert s["notes"] == len(ss) and s["matched"] == len(ss) and s["missed"] == 0
    assert s["mean_ms"] == -20.0 and s["median_ms"] == -20.0
    assert s["sd_ms"] == 0.0 and s["mad_ms"] == 0.0
    assert s["within_25ms"] == 1.0
    assert {g.verdict for g in r.graded} == {"on time"}


def test_30ms_late_is_late_and_not_within_25(take):
    _, ss = take
    r = score(ss, perfect(ss, 0.030))
    assert {g.verdict for g in r.graded} == {"late"}
    assert r.to_json()["summary"]["within_25ms"] == 0.0


def test_one_missed_one_extra(take):
    _, ss = take
    hits = perfect(ss)
    gone = hits.pop(5)
    stray = Hit(ss[-1].time + 0.5, "snare/head", 60)  # after the song, near no note
    hits.append(stray)
    r = score(ss, hits)
    missed = [g for g in r.graded if g.hit is None]
    assert len(missed) == 1 and missed[0].note.time == gone.time
    assert missed[0].note.hitpoint == gone.hitpoint and missed[0].verdict == "missed"
    assert r.extra == [stray]
    s = r.to_json()["summary"]
    assert (s["matched"], s["missed"], s["extra"]) == (len(ss) - 1, 1, 1)
    assert s["within_25ms"] == pytest.approx((len(ss) - 1) / len(ss), abs=1e-4)


def test_a_hit_on_another_hitpoint_is_a_miss_and_an_extra(take):
    _, ss = take
    hits = perfect(ss)
    i = next(k for k, s in enumerate(ss) if s.hitpoint == "snare/head")
    hits[i] = replace(hits[i], hitpoint="tom1/head")
    r = score(ss, hits)
    assert r.graded[i].hit is None
    assert [h.hitpoint for h in r.extra] == ["tom1/head"]


def test_close_notes_are_not_stolen_by_the_nearest(take):
    # Notes at 1.0 and 1.1 s, hits at 1.06 and 1.17 s: the first hit is nearer the second
    # note, but a greedy "nearest note" would then leave the first note missed and the
    # second hit extra; the best matching plays both notes (60 and 70 ms late).
    base = take[1][0]
    a = replace(base, time=1.0, hitpoint="snare/head")
    b = replace(base, time=1.1, hitpoint="snare/head")
    hits = [Hit(1.06, "snare/head", 90), Hit(1.17, "snare/head", 90)]
    r = score([a, b], hits, window=0.1)
    assert [round(g.error, 6) for g in r.graded] == [0.06, 0.07]
    assert r.extra == []


def test_swapped_hits_between_two_close_notes_keep_time_order(take):
    # Two notes 40 ms apart, both hits arrive in between: each note gets the hit on its
    # side, never crossed.
    base = take[1][0]
    a = replace(base, time=2.00, hitpoint="hihat/bow")
    b = replace(base, time=2.04, hitpoint="hihat/bow")
    hits = [Hit(2.025, "hihat/bow", 80), Hit(2.015, "hihat/bow", 70)]  # out of order
    r = score([b, a], hits)
    by_time = {g.note.time: g for g in r.graded}
    assert by_time[2.00].hit.time == 2.015 and by_time[2.04].hit.time == 2.025


def test_window_bounds_a_match(take):
    base = take[1][0]
    n = replace(base, time=1.0, hitpoint="snare/head")
    assert score([n], [Hit(1.09, "snare/head", 90)], window=0.1).graded[0].hit is not None
    r = score([n], [Hit(1.09, "snare/head", 90)], window=0.05)
    assert r.graded[0].hit is None and len(r.extra) == 1
    with pytest.raises(ValueError, match="window"):
        score([n], [], window=0)


def test_another_kit_with_the_same_roles(take, default_kit):
    kit, ss = take
    other = copy.deepcopy(default_kit)
    for p in other.parts():  # same parts, other names
        p.id = "my-" + p.id
    tr = translation(kit, other)
    assert tr["snare/head"] == "my-snare/head" and tr["tom2/head"] == "my-tom2/head"
    hits = [Hit(s.time - 0.005, tr[s.hitpoint], s.velocity) for s in ss]
    r = score(ss, hits, translate=tr)
    assert all(g.hit is not None and g.error == pytest.approx(-0.005) for g in r.graded)
    # without the translation nothing matches
    assert score(ss, hits).to_json()["summary"]["matched"] == 0


def test_per_hand_and_hitpoint_and_consistency(take):
    _, ss = take
    limbs = ["RH" if i % 2 else "LH" for i in range(len(ss))]
    ss = [replace(s, limb=limb) if s.kind not in ("right-foot", "left-foot") else s
          for s, limb in zip(ss, limbs, strict=True)]
    offsets = [(-0.010, 0.004, 0.012, -0.030)[i % 4] for i in range(len(ss))]
    hits = [Hit(s.time + o, s.hitpoint, s.velocity - 10) for s, o in zip(ss, offsets,
                                                                       strict=True)]
    r = score(ss, hits)
    doc = r.to_json()
    for hand in ("RH", "LH", "RF"):
        errs = [o * 1000 for s, o in zip(ss, offsets, strict=True)
                if score_mod.limb_of(s) == hand]
        h = doc["hands"][hand]
        assert h["notes"] == len(errs)
        assert h["mean_ms"] == pytest.approx(statistics.fmean(errs), abs=1e-3)
        assert h["sd_ms"] == pytest.approx(statistics.pstdev(errs), abs=1e-3)
        med = statistics.median(errs)
        assert h["mad_ms"] == pytest.approx(statistics.median(abs(e - med) for e in errs),
                                            abs=1e-3)
        assert h["velocity_diff_mean"] == -10
    assert sum(v["notes"] for v in doc["hitpoints"].values()) == len(ss)
    assert doc["summary"]["within_25ms"] == pytest.approx(
        sum(abs(o) <= 0.025 for o in offsets) / len(ss), abs=1e-4)
    lines = histogram_lines(r)
    assert lines[0].strip().startswith("-100 ms") and lines[0].rstrip().endswith("+100 ms")
    assert [ln.split()[0] for ln in lines[1:]] == ["RH", "LH", "RF"]
    assert "missed" in summary_line(r.overall())


def test_a_dense_run_cut_in_pieces_still_matches_everything(take, monkeypatch):
    base = take[1][0]
    # evenly spaced: every gap is the widest, yet the cuts stay shallow (no deep recursion)
    ns = [replace(base, time=i * 0.0625, hitpoint="hihat/bow") for i in range(3000)]
    hits = [Hit(n.time + 0.012, n.hitpoint, 80) for n in ns]
    monkeypatch.setattr(score_mod, "MAX_CELLS", 500)
    r = score(ns, hits)
    assert all(g.error == pytest.approx(0.012) for g in r.graded)
    assert any("pieces" in n for n in r.notes)


def _brute(e, h, w):
    """(matches, total |error|) of the best order-keeping matching, by trying them all."""
    best = (0, 0.0)

    def go(i, j, n, cost):
        nonlocal best
        if (n, -cost) > (best[0], -best[1]):
            best = (n, cost)
        for a in range(i, len(e)):
            for b in range(j, len(h)):
                if abs(h[b] - e[a]) <= w:
                    go(a + 1, b + 1, n + 1, cost + abs(h[b] - e[a]))
    go(0, 0, 0, 0.0)
    return best


def test_matching_is_optimal_against_brute_force(take):
    import random

    rnd = random.Random(21)
    base = take[1][0]
    for _ in range(150):
        e = sorted(rnd.uniform(0, 0.6) for _ in range(rnd.randint(0, 5)))
        h = sorted(rnd.uniform(-0.1, 0.7) for _ in range(rnd.randint(0, 5)))
        r = score([replace(base, time=t, hitpoint="snare/head") for t in e],
                  [Hit(t, "snare/head", 90) for t in h], window=0.1)
        got = [g for g in r.graded if g.hit is not None]
        n, cost = _brute(e, h, 0.1)
        assert len(got) == n
        assert sum(abs(g.error) for g in got) == pytest.approx(cost, abs=1e-9)
        hit_times = [g.hit.time for g in sorted(got, key=lambda g: g.note.time)]
        assert hit_times == sorted(hit_times)  # never crossed
