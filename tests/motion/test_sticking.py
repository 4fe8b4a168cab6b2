"""A sticking a student can practise (issue 9, decision 0008): the same when slowed down,
changed only where a faster tempo makes it unplayable, changed only near an edit, mirrored
with the kit, reach-aware and the same for the timeline and the 3D drummer."""
from __future__ import annotations

import copy
import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from drumtutor.core.edit.document import Document, SetNote, SetTempo
from drumtutor.core.kit import ops
from drumtutor.core.kit.files import load_kit, save_kit
from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.plan import planned_strokes, stroke_key
from drumtutor.core.motion.planner import unreachable_strokes
from drumtutor.core.song.files import load_song, save_song
from drumtutor.core.song.model import Block, Note, Song
from drumtutor.core.song.rules import song_violations

ROOT = Path(__file__).resolve().parents[2]
DEMOS = sorted((ROOT / "songs").glob("*.toml"))
MIRROR = str.maketrans({"R": "L", "L": "R"})


def limbs(ss) -> list[str | None]:
    return [s.limb for s in ss]


def bar_hands(ss, block: int) -> str:
    """The hands of one block's stick strokes, grouped by beat: "RLRL RLRL ..."."""
    beats: dict[int, str] = {}
    for s in ss:
        if s.block == block and s.limb in ("RH", "LH"):
            beats[s.step // 8] = beats.get(s.step // 8, "") + s.limb[0]
    return " ".join(beats[b] for b in sorted(beats))


@pytest.mark.parametrize("path", DEMOS, ids=[p.stem for p in DEMOS])
def test_slowing_down_keeps_the_sticking(path):
    song, kit = load_song(path)
    full = planned_strokes(kit, song)
    for share in (0.5, 0.75):
        slow = planned_strokes(kit, song, song.tempo * share)
        assert [stroke_key(s) for s in slow] == [stroke_key(s) for s in full]
        assert limbs(slow) == limbs(full), f"{path.stem} at {share:.0%} of its tempo"


def test_tom_fill_is_singles_at_every_practice_tempo():
    song, kit = load_song(ROOT / "songs" / "tom-fill.toml")
    for tempo in (40, 50, 60, 80, 110):
        assert bar_hands(planned_strokes(kit, song, tempo), 1) == "RLRL RLRL RLRL RLRL", tempo
    # A song written that slow is planned as at PLAN_TEMPO_FLOOR: a fill is still singles.
    slow_song = copy.deepcopy(song)
    slow_song.tempo = 40.0
    assert bar_hands(planned_strokes(kit, slow_song), 1) == "RLRL RLRL RLRL RLRL"


@pytest.mark.parametrize("path", DEMOS, ids=[p.stem for p in DEMOS])
def test_faster_changes_only_what_becomes_unplayable(path):
    song, kit = load_song(path)
    base = {stroke_key(s): s.limb for s in planned_strokes(kit, song)}
    fast = planned_strokes(kit, song, 200)
    assert unreachable_strokes(kit, fast) == []
    # The song's own sticking at 200 BPM: what it cannot play is all that may change.
    kept = [replace(s, limb=base[stroke_key(s)]) for s in fast]
    changed = [i for i, (a, b) in enumerate(zip(fast, kept)) if a.limb != b.limb]
    if changed:
        assert unreachable_strokes(kit, kept), f"{path.stem}: changed a playable sticking"


def test_funk_at_200_keeps_the_hands_roles():
    song, kit = load_song(ROOT / "songs" / "funk-16ths.toml")
    fast = planned_strokes(kit, song, 200)
    assert limbs(fast) == limbs(planned_strokes(kit, song))
    hat = {s.limb for s in fast if s.hitpoint.startswith("hihat/")}
    assert hat == {"RH"}


def low_hihat(kit):
    kit = copy.deepcopy(kit)
    ops.move_part(kit, "hihat", "y", -0.16)  # as far down as the stand goes (16 cm)
    return kit


@pytest.mark.parametrize("path", DEMOS, ids=[p.stem for p in DEMOS])
def test_a_low_hihat_does_not_swap_the_hands_on_the_backbeat(path):
    song, kit = load_song(path)
    ss = planned_strokes(low_hihat(kit), song)
    by_tick: dict[int, dict[str, str]] = {}
    for s in ss:
        if s.limb in ("RH", "LH"):
            by_tick.setdefault(s.tick, {})[s.hitpoint.split("/")[0]] = s.limb
    for tick, hits in by_tick.items():
        if "hihat" in hits and "snare" in hits:
            assert (hits["hihat"], hits["snare"]) == ("RH", "LH"), (path.stem, tick)


def groove_with_ghosts(kit, tempo):
    """16th hats, backbeats, and a ghost note a third of a step before the next 1/32:
    2/3 of a 1/32 step after each backbeat (48-62 ms at 80-104 BPM)."""
    doc = Document(copy.deepcopy(kit), Song(blocks=[Block()]))
    doc.apply(SetTempo(tempo))
    for s in range(0, 32, 2):
        doc.apply(SetNote(0, "hihat/bow", s, 80))
    for s in (8, 24):
        doc.apply(SetNote(0, "snare/head", s, 110))
        doc.apply(SetNote(0, "snare/head", s + 1, 30, -1))
    for s in (0, 16):
        doc.apply(SetNote(0, "kick/pedal", s, 100))
    return doc.kit, doc.song


@pytest.mark.parametrize("tempo", [81, 96, 104])
def test_a_ghost_right_after_the_backbeat_is_a_left_hand_double(default_kit, tempo):
    kit, song = groove_with_ghosts(default_kit, tempo)
    ss = planned_strokes(kit, song)
    snare = [s for s in ss if s.hitpoint == "snare/head"]
    assert 0.048 <= snare[1].time - snare[0].time <= 0.062
    assert {s.limb for s in snare} == {"LH"}
    assert {s.limb for s in ss if s.hitpoint == "hihat/bow"} == {"RH"}
    assert unreachable_strokes(kit, ss) == []


def test_no_triple_at_double_speed(default_kit):
    # Three strokes 52 ms apart on the snare: one hand plays two of them, not three.
    doc = Document(copy.deepcopy(default_kit), Song(blocks=[Block()]))
    doc.apply(SetTempo(96))
    for step, off in ((8, 0), (9, -1), (10, 1)):
        doc.apply(SetNote(0, "snare/head", step, 90, off))
    ss = planned_strokes(doc.kit, doc.song)
    assert unreachable_strokes(doc.kit, ss) == []
    assert sorted(s.limb for s in ss) in (["LH", "LH", "RH"], ["LH", "RH", "RH"])


def song_of_bars(song: Song, times: int = 3) -> Song:
    """The demo's blocks played ``times`` over, as one longer song to edit."""
    out = copy.deepcopy(song)
    out.blocks = [copy.deepcopy(b) for _ in range(times) for b in song.blocks]
    return out


def placed(kit, song):
    starts = [0]
    for b in song.blocks:
        starts.append(starts[-1] + b.length)
    return {(s.block, s.step, s.offset, s.hitpoint, getattr(s, "grace", 0)):
            (starts[s.block] + s.step, s.limb) for s in planned_strokes(kit, song)}, starts


@pytest.mark.parametrize("path", DEMOS, ids=[p.stem for p in DEMOS])
def test_an_edit_changes_the_sticking_only_near_it(path):
    song0, kit = load_song(path)
    song = song_of_bars(song0)
    bar = song.meter.bar_steps
    base, starts = placed(kit, song)
    sticks = [r.id for r in kit.hitpoints() if r.hitpoint.kind in ("tip", "shoulder")]
    edits = 0
    for bi, block in enumerate(song.blocks):
        notes = sorted(block.notes)
        # Every fourth note deleted or made a ghost; a note added on every stick row at
        # steps spread over the block.
        cands = [("del", k) for k in notes[::4]] + [("vel", k) for k in notes[2::4]]
        cands += [("add", (h, (7 * j + 3 * bi) % block.length))
                  for j, h in enumerate(sticks)]
        for what, key in cands:
            edited = copy.deepcopy(song)
            b = edited.blocks[bi]
            if what == "del":
                del b.notes[key]
            elif what == "vel":
                b.notes[key] = Note(max(1, b.notes[key].velocity // 4))
            else:
                if key in b.notes:
                    continue
                b.notes[key] = Note(100)
            if song_violations(kit, edited):
                continue
            edits += 1
            at = starts[bi] + key[1]
            new, _ = placed(kit, edited)
            far = [(k, base[k][1], new[k][1]) for k in base
                   if k in new and abs(base[k][0] - at) > bar and new[k][1] != base[k][1]]
            assert not far, f"{path.stem}: {what} {key} in block {bi + 1} changed {far[:3]}"
    assert edits >= 20


@pytest.mark.parametrize("path", DEMOS, ids=[p.stem for p in DEMOS])
def test_mirrored_kit_mirrors_every_limb_feet_included(path):
    song, kit = load_song(path)
    lefty = ops.mirror_kit(kit)
    a = [s.limb for s in planned_strokes(kit, song)]
    b = [s.limb for s in planned_strokes(lefty, song)]
    assert b == [x.translate(MIRROR) for x in a]
    assert {"RF", "LF"} & set(a)


def second_crash_on_the_left(kit):
    """A second crash out on the left, where only the left arm reaches it (on the re-seated
    default kit of decision 0009; farther out neither arm reaches it)."""
    kit = copy.deepcopy(kit)
    stand = ops.add_part(kit, kit.root.id, "cymbal-boom-stand")
    ops.add_part(kit, stand.id, "crash", "crash2")
    ops.set_position(kit, stand.id, "x", 0.65)
    ops.set_position(kit, stand.id, "z", 0.85)
    return kit


def test_timeline_and_drummer_agree_on_a_kit_with_a_second_crash(tmp_path, default_kit):
    kit = second_crash_on_the_left(default_kit)
    song, _ = load_song(ROOT / "songs" / "rock-beat.toml", kit)
    for b in song.blocks:
        b.notes.pop(("hihat/bow", 0), None)
        b.notes[("crash2/edge", 0)] = Note(110)
    ss = planned_strokes(kit, song)
    # Without the drummer's reach the geometry alone would send the right hand there.
    blind = planned_strokes(kit, song, reach=None)
    assert {s.limb for s in blind if s.hitpoint == "crash2/edge"} != {"LH"}
    assert {s.limb for s in ss if s.hitpoint == "crash2/edge"} == {"LH"}
    perf = Performance.build(kit, song)
    assert limbs(perf.strokes) == limbs(ss)
    # The command line plans the same.
    save_kit(kit, tmp_path / "two-crashes.toml")
    kit_file = load_kit(tmp_path / "two-crashes.toml")
    save_song(song, tmp_path / "song.toml", kit_file)
    out = subprocess.run([sys.executable, "-m", "drumtutor.cli", "timeline",
                          str(tmp_path / "song.toml"), "--json"], capture_output=True,
                         text=True, cwd=ROOT, timeout=120, check=False)
    assert out.returncode == 0, out.stderr
    assert [s["limb"] for s in json.loads(out.stdout)["strokes"]] == limbs(ss)


# ---- the user's own sticking (issue 11 item 5) ----------------------------------------------

PARADIDDLE = "RLRR LRLL"


def paradiddle_song(kit, tempo=100):
    """Two bars of 16th-note paradiddles on the snare, every hand set, kick on the beat."""
    song = Song(blocks=[Block(), Block()])
    song.tempo = float(tempo)
    hands = PARADIDDLE.replace(" ", "") * 2
    for b in song.blocks:
        for i, h in enumerate(hands):
            b.notes[("snare/head", 2 * i)] = Note(100 if i % 4 == 0 else 70, hand=h)
        for s in (0, 8, 16, 24):
            b.notes[("kick/pedal", s)] = Note(100)
    assert song_violations(kit, song) == []
    return song


def hands_on(ss, hid: str) -> str:
    return "".join(s.limb[0] for s in ss if s.hitpoint == hid)


@pytest.mark.parametrize("planner", ["natural", "thesis"])
def test_a_paradiddle_with_set_hands_is_played_as_written(default_kit, planner):
    song = paradiddle_song(default_kit)
    want = PARADIDDLE.replace(" ", "") * 4
    assert hands_on(planned_strokes(default_kit, song, planner=planner), "snare/head") == want
    # Slower and faster too: a set hand is never re-planned.
    for tempo in (50, 160):
        got = hands_on(planned_strokes(default_kit, song, tempo, planner=planner), "snare/head")
        assert got == want, tempo
    # Left to itself the planner plays singles: the set hands are what makes the rudiment.
    free = copy.deepcopy(song)
    for b in free.blocks:
        for k, n in b.notes.items():
            b.notes[k] = Note(n.velocity)
    assert hands_on(planned_strokes(default_kit, free), "snare/head") != want


def test_the_drummer_and_the_command_line_play_the_set_paradiddle(tmp_path, default_kit):
    song = paradiddle_song(default_kit)
    want = PARADIDDLE.replace(" ", "") * 4
    perf = Performance.build(default_kit, song)
    assert hands_on(perf.strokes, "snare/head") == want
    kit_path = tmp_path / "kit.toml"
    save_kit(copy.deepcopy(default_kit), kit_path)
    save_song(song, tmp_path / "paradiddle.toml", load_kit(kit_path))
    out = subprocess.run([sys.executable, "-m", "drumtutor.cli", "timeline",
                          str(tmp_path / "paradiddle.toml"), "--json"], capture_output=True,
                         text=True, cwd=ROOT, timeout=120, check=False)
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)["strokes"]
    snare = [s for s in doc if s["hitpoint"] == "snare/head"]
    assert "".join(s["limb"][0] for s in snare) == want
    assert all(s["set"] for s in snare)
    assert not any(s["set"] for s in doc if s["hitpoint"] == "kick/pedal")
    assert {"time", "hitpoint", "role", "limb", "velocity", "kind", "block", "step",
            "offset"} <= set(doc[0])
    text = subprocess.run([sys.executable, "-m", "drumtutor.cli", "timeline",
                           str(tmp_path / "paradiddle.toml")], capture_output=True,
                          text=True, cwd=ROOT, timeout=120, check=False).stdout
    assert "RH*" in text and "LH*" in text


@pytest.mark.parametrize("planner", ["natural", "thesis"])
def test_the_rest_is_planned_around_a_set_hand(default_kit, planner):
    # A rock groove with one backbeat set to the right hand: the left keeps that hi-hat
    # stroke, everything else stays as the planner had it.
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    before = planned_strokes(kit, song, planner=planner)
    edited = copy.deepcopy(song)
    edited.blocks[0].notes[("snare/head", 8)] = Note(110, hand="R")
    after = planned_strokes(kit, edited, planner=planner)
    at8 = {s.hitpoint: s.limb for s in after if s.block == 0 and s.step == 8}
    assert at8["snare/head"] == "RH" and at8["hihat/bow"] == "LH"
    assert all(s.set_hand is None or s.limb == s.set_hand for s in after)
    others = [(a.limb, b.limb) for a, b in zip(before, after) if a.block > 0]
    assert all(x == y for x, y in others)


@pytest.mark.parametrize("planner", ["natural", "thesis"])
def test_grace_notes_go_to_the_other_hand(default_kit, planner):
    song = Song(blocks=[Block()])
    song.tempo = 100.0
    notes = song.blocks[0].notes
    for s in (0, 4, 12, 16, 20, 28):
        notes[("hihat/bow", s)] = Note(80)
    notes[("snare/head", 8)] = Note(110, grace="flam")
    notes[("snare/head", 24)] = Note(110, grace="drag")
    notes[("tom1/head", 30)] = Note(110, grace="flam", hand="R")
    assert song_violations(default_kit, song) == []
    ss = planned_strokes(default_kit, song, planner=planner)
    mains = {(s.tick, s.hitpoint): s.limb for s in ss if s.grace == 0}
    graces = [s for s in ss if s.grace]
    assert len(graces) == 4
    for g in graces:
        assert g.limb in ("RH", "LH") and g.limb != mains[(g.tick, g.hitpoint)]
    assert mains[(30 * 3, "tom1/head")] == "RH"
    if planner == "natural":
        assert unreachable_strokes(default_kit, ss) == []


def test_the_apps_sticking_row_is_the_drummers_plan(default_kit):
    import threading

    from drumtutor.tui.derive import Deriver, Job

    kit = second_crash_on_the_left(default_kit)
    song, _ = load_song(ROOT / "songs" / "rock-beat.toml", kit)
    for b in song.blocks:
        b.notes.pop(("hihat/bow", 0), None)
        b.notes[("crash2/edge", 0)] = Note(110)
    got: dict = {}
    done = threading.Event()

    def performance(rev, perf):
        got["perf"] = perf
        done.set()

    d = Deriver(lambda rev, ss: got.setdefault("sticking", ss), performance,
                lambda rev, exc: (got.setdefault("error", exc), done.set()), debounce_s=0.0)
    try:
        d.submit(Job(1, kit, song))
        assert done.wait(120)
    finally:
        d.stop()
    assert "error" not in got
    assert limbs(got["sticking"]) == limbs(got["perf"].strokes)
    assert {s.limb for s in got["sticking"] if s.hitpoint == "crash2/edge"} == {"LH"}


def test_random_songs_keep_every_set_hand(default_kit):
    """Any song the rules accept, with set hands, flams and drags anywhere, at any tempo:
    every stick stroke gets a hand, the set ones theirs, in both planners."""
    import random

    rng = random.Random(11)
    hids = [r.id for r in default_kit.hitpoints()]
    songs = 0
    while songs < 25:
        song = Song(blocks=[Block()])
        song.tempo = float(rng.choice([60, 100, 140, 200]))
        for _ in range(rng.randrange(5, 16)):
            song.blocks[0].notes[(rng.choice(hids), rng.randrange(32))] = Note(
                rng.randrange(1, 129), offset=rng.choice([0, 0, 1, -1]),
                hand=rng.choice([None, None, "R", "L"]),
                grace=rng.choice([None, None, "flam", "drag"]))
        if song_violations(default_kit, song):
            continue
        songs += 1
        for planner in ("natural", "thesis"):
            for tempo in (None, 40, 200):
                for s in planned_strokes(default_kit, song, tempo, planner=planner):
                    if s.kind in ("tip", "shoulder"):
                        assert s.limb in ("RH", "LH") and s.limb == (s.set_hand or s.limb)


def test_the_mirrored_kit_from_the_command_line_kicks_with_the_left_foot(tmp_path):
    # As issue 9 found it: `drumtutor mirror kits/default.toml`, then the rock beat's
    # timeline on it. The single kick pedal is the left foot's; the right foot (on the
    # hi-hat pedal) never takes a kick.
    def cli(*args):
        r = subprocess.run([sys.executable, "-m", "drumtutor.cli", *map(str, args)], cwd=ROOT,
                           capture_output=True, text=True, timeout=120, check=False)
        assert r.returncode == 0, r.stderr
        return r.stdout

    lefty = tmp_path / "lefty.toml"
    cli("mirror", ROOT / "kits" / "default.toml", "-o", lefty)
    song, _ = load_song(ROOT / "songs" / "rock-beat.toml")
    save_song(song, tmp_path / "rock.toml", load_kit(lefty))
    doc = json.loads(cli("timeline", tmp_path / "rock.toml", "--json"))["strokes"]
    kicks = [s for s in doc if s["hitpoint"] == "kick/pedal"]
    assert 20 in {s["step"] for s in kicks}
    assert {s["limb"] for s in kicks} == {"LF"}
