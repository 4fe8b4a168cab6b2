"""The drummer's motion, checked the way check-motion reports it and the way a teacher
would look at it: sticks on the hitpoints at the stroke times, sane angles, joints in
range, no tangled arms, reachable strokes; heights, rebounds, rest, feet, head, drums."""
from __future__ import annotations

import copy
import json
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.edit.document import Document, SetNote, SetTempo
from drumtutor.core.kit.files import load_kit
from drumtutor.core.kit.ops import mirror_kit
from drumtutor.core.motion import drums
from drumtutor.core.motion.check import check_performance
from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.rig import DrummerRig
from drumtutor.core.song.files import load_song
from drumtutor.core.song.model import Block, Note, Song

ROOT = Path(__file__).resolve().parents[2]
SONGS = sorted((ROOT / "songs").glob("*.toml"))


@lru_cache(maxsize=2)
def kit_and_rig(lefty: bool):
    kit = load_kit(ROOT / "kits" / "default.toml")
    if lefty:
        kit = mirror_kit(kit)
    return kit, DrummerRig.for_kit(kit)


@pytest.mark.parametrize("lefty", [False, True], ids=["default-kit", "left-handed-mirror"])
@pytest.mark.parametrize("tempo", [60, 120, 200])
@pytest.mark.parametrize("song_path", SONGS, ids=[p.stem for p in SONGS])
def test_every_demo_is_played_cleanly(song_path, tempo, lefty):
    kit, rig = kit_and_rig(lefty)
    song, _ = load_song(song_path, kit)
    if song_path.stem == "tom-fill" and tempo == 60:
        # The fill's sticking puts the left hand on the floor tom (far right) a moment
        # before and after the right hand's crash (far left): the arms cross there, the
        # right over the left (drumtutor/core/motion/reroute.py); at 60 BPM the two still touch in
        # one frame.
        pytest.xfail("tom fill at 60 BPM: L back from the floor tom under R, one frame touching")
    perf = Performance.build(kit, song, tempo, rig=rig)
    checks, s = check_performance(perf)
    assert s["max_tip_error_m"] < 0.01
    assert s["max_toe_error_m"] < 0.01
    if s["tip_stroke_angle_deg"]:
        lo, hi = s["tip_stroke_angle_deg"]
        assert 5.0 <= lo and hi <= 30.0
    if s["edge_stroke_angle_deg"]:
        lo, hi = s["edge_stroke_angle_deg"]
        assert 5.0 <= lo and hi <= 30.0  # from above too (docs/decisions/0009)
    assert s["limit_violations"] == 0
    assert s["crossings"] == 0
    assert s["unreachable"] == 0
    assert all(c.limb for c in checks)


def test_check_motion_cli_json():
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check-motion",
                        str(ROOT / "songs" / "rock-beat.toml"), "--json", "--tempo", "150"],
                       capture_output=True, text=True, timeout=300, cwd=ROOT, check=False)
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    first = doc["strokes"][0]
    for key in ("tip_error_m", "stick_angle_deg", "limit_violations", "crossings",
                "unreachable", "limb", "time", "hitpoint"):
        assert key in first
    assert doc["summary"]["strokes"] == len(doc["strokes"]) > 40
    assert doc["summary"]["unreachable"] == 0
    table = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check-motion",
                            str(ROOT / "songs" / "waltz.toml")],
                           capture_output=True, text=True, timeout=300, cwd=ROOT, check=False)
    assert table.returncode == 0 and "max error" in table.stdout


# ---- the stroke path --------------------------------------------------------------------


def perf_of(notes, tempo=100, lefty=False):
    kit, rig = kit_and_rig(lefty)
    doc = Document(copy.deepcopy(kit), Song(blocks=[Block(), Block(), Block(), Block()]))
    doc.apply(SetTempo(tempo))
    for block, hid, step, vel in notes:
        doc.apply(SetNote(block, hid, step, vel))
    return Performance.build(doc.kit, doc.song, rig=rig)


def tip_height(perf, side, t, hid):
    """Signed height of the stick tip above the hitpoint's surface plane."""
    tip = perf.stick_tips(perf.angles_at(t))["right" if side == "RH" else "left"]
    p = perf.kit.hitpoint_world(hid)
    n = perf.kit.hitpoint_normal(hid)
    return float((tip - p) @ n)


def test_tip_lands_at_the_stroke_time_from_above():
    perf = perf_of([(0, "snare/head", 8, 100)])
    s = next(x for x in perf.strokes if x.hitpoint == "snare/head")
    assert abs(tip_height(perf, s.limb, s.time, "snare/head")) < 1e-3
    for dt in (0.01, 0.03, 0.06):
        assert tip_height(perf, s.limb, s.time - dt, "snare/head") > 0.0
        assert tip_height(perf, s.limb, s.time + dt, "snare/head") > 0.0


def test_stick_height_grows_with_velocity():
    # Two lone strokes a bar apart, one tap and one accent, on the same drum.
    perf = perf_of([(0, "snare/head", 0, 30), (1, "snare/head", 0, 125)])
    soft, loud = [x for x in perf.strokes if x.hitpoint == "snare/head"]

    def peak(s):
        ts = s.time - np.linspace(0.0, 0.15, 40)
        return max(tip_height(perf, s.limb, t, "snare/head") for t in ts)

    assert peak(loud) > peak(soft) + 0.08
    assert peak(soft) < 0.08  # a tap starts low


def test_rebound_goes_up_and_back_toward_the_drummer():
    perf = perf_of([(0, "tom1/head", 0, 100)])
    s = perf.strokes[0]
    side = "right" if s.limb == "RH" else "left"
    at = perf.stick_tips(perf.angles_at(s.time))[side]
    step = 60 / 100 / 8
    after = perf.stick_tips(perf.angles_at(s.time + step))[side]
    assert after[1] > at[1] + 0.02  # up
    assert after[2] < at[2] - 0.02  # toward the drummer (who sits at z = 0)


def test_path_is_an_arc_not_a_straight_line():
    # Floor tom then ride: both the right hand's (priorities +2, +3).
    perf = perf_of([(0, "floortom1/head", 0, 110), (0, "ride/bow", 16, 110)])
    assert perf.strokes[0].limb == perf.strokes[1].limb
    track = perf.arms[perf.strokes[0].limb]
    t0, t1 = perf.strokes[0].time, perf.strokes[1].time
    side = "right" if track.side == "RH" else "left"
    ts = np.linspace(t0, t1, 60)
    pts = np.array([perf.stick_tips(a)[side] for a in perf.angles_many(ts)])
    a, b = pts[0], pts[-1]
    chord = (b - a) / np.linalg.norm(b - a)
    off = np.linalg.norm((pts - a) - np.outer((pts - a) @ chord, chord), axis=1)
    assert off.max() > 0.05


def test_close_strokes_shorten_the_approach():
    slow = perf_of([(0, "snare/head", s, 100) for s in (0, 8, 16, 24)], tempo=60)
    fast = perf_of([(0, "snare/head", s, 100) for s in range(0, 32, 2)], tempo=200)

    def approach(perf):
        tr = perf.arms[perf.strokes[1].limb]
        k = int(np.searchsorted(tr.times, perf.strokes[1].time))
        return tr.times[k] - tr.times[k - 1]

    assert approach(fast) < approach(slow) / 2


def test_idle_hand_returns_to_rest_after_a_bar():
    perf = perf_of([(0, "floortom1/head", 0, 100)], tempo=120)
    s = perf.strokes[0]
    bar = 2.0
    side = "right" if s.limb == "RH" else "left"
    # At rest the stick is low over the hand's home drum (here the only one it played).
    rest_arm = perf.planner.rest(s.limb, s.hitpoint)
    full = perf.rig.seated.copy()
    full[perf.rig.arms[s.limb].chain.joints] = rest_arm
    rest = perf.stick_tips(full)[side]
    p = perf.planner.points[s.hitpoint]
    assert 0.02 < rest[1] - p[1] < 0.12 and np.linalg.norm(rest - p) < 0.15
    hover = perf.stick_tips(perf.angles_at(s.time + 0.9 * bar))[side]
    back = perf.stick_tips(perf.angles_at(s.time + 1.6 * bar))[side]
    assert np.linalg.norm(hover - rest) > 0.03  # not straight back after every stroke
    assert np.linalg.norm(back - rest) < 1e-6  # but not hovering for ever


def test_after_a_crash_the_hand_comes_home_at_once():
    steps = [(0, "hihat/bow", k, 90) for k in range(8)] + [(0, "crash1/edge", 8, 120)]
    perf = perf_of(steps, tempo=100)
    crash = next(s for s in perf.strokes if s.hitpoint == "crash1/edge")
    side = "right" if crash.limb == "RH" else "left"
    home = perf.planner.points["hihat/bow"]
    later = perf.stick_tips(perf.angles_at(crash.time + 0.8))[side]
    assert np.linalg.norm(later - home) < 0.15


def test_feet_press_their_pedals_with_the_ankle():
    perf = perf_of([(0, "kick/pedal", 8, 120), (0, "hihat/pedal", 16, 90)])
    kick = next(s for s in perf.strokes if s.hitpoint == "kick/pedal")
    assert kick.limb == "RF"
    j = perf.rig.skel.index("r_ankle")
    before = perf.angles_at(kick.time - 0.08)[j, 0]
    at = perf.angles_at(kick.time)[j, 0]
    assert before < at - 0.1  # toe lifted (dorsiflexion) just before, pressed at the time
    knee = perf.rig.skel.index("r_knee")
    assert perf.angles_at(kick.time - 0.08)[knee] == pytest.approx(perf.angles_at(kick.time)[knee])


def test_head_looks_toward_the_hands_with_a_lag():
    left = perf_of([(0, "hihat/bow", s, 100) for s in range(0, 32, 4)], tempo=100)
    right = perf_of([(0, "floortom1/head", s, 100) for s in range(0, 32, 4)], tempo=100)
    neck = left.rig.head_joints[0]
    t = 1.5
    assert left.angles_at(t)[neck, 1] > right.angles_at(t)[neck, 1] + 0.05  # + is to the left
    # Lag: a moment after the first stroke the head has not yet turned all the way.
    assert abs(left.angles_at(0.05)[neck, 1]) < abs(left.angles_at(t)[neck, 1])


def test_cymbals_swing_by_the_thesis_formulas():
    perf = perf_of([(0, "crash1/edge", 0, 128), (2, "crash1/edge", 0, 40)])
    hard = drums.part_angles(perf.kit, perf.strokes, 0.05 * 3)["crash1"][0]
    t_soft = perf.strokes[-1].time
    soft = drums.part_angles(perf.kit, perf.strokes, t_soft + 0.05 * 3)["crash1"][0]
    a = 140.0
    expect = ((80 - 3) / 5) * np.cos(np.radians((a - 77) * 18)) * a / 80
    assert hard == pytest.approx(expect)
    assert abs(hard) > abs(soft)
    assert "crash1" not in drums.part_angles(perf.kit, perf.strokes, 4.05)  # died away


def test_a_kick_stroke_moves_the_toms_mounted_on_it():
    perf = perf_of([(0, "kick/pedal", 0, 128)])
    moved = perf.part_transforms(0.05)
    assert "kick" in moved and "tom1" in moved and "tom2" in moved
    assert "snare" not in moved and "ride" not in moved


def test_scene_pose_feeds_the_renderer():
    perf = perf_of([(0, "ride/bow", 0, 100)])
    pose = perf.scene_pose(perf.strokes[0].time)
    assert set(pose.stick_tips) == {"left", "right"}
    assert pose.joint_rotations["r_elbow"].shape == (3, 3)
    assert "ride" in pose.part_transforms or pose.time == 0.0


def test_planner_from_the_song_file(tmp_path):
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    song.planner = "thesis"
    perf = Performance.build(kit, song, rig=kit_and_rig(False)[1])
    hats = [s.limb for s in perf.strokes if s.hitpoint == "hihat/bow"]
    assert "LH" in hats  # the thesis alternates the hi-hat; the natural planner would not


def test_hihat_opens_and_closes_with_the_foot():
    # An open hi-hat on step 4, closed again by the stick on step 8; a pedal chick on 16.
    perf = perf_of([(0, "hihat/edge", 4, 100), (0, "hihat/bow", 8, 90),
                    (0, "hihat/pedal", 16, 90)], tempo=100)
    step = 60 / 100 / 8
    _, closed_before = perf.hihat_opening(1 * step)
    _, open_at = perf.hihat_opening(4 * step)
    _, closed_at = perf.hihat_opening(8 * step)
    _, lifted = perf.hihat_opening(16 * step - 0.06)
    _, chick = perf.hihat_opening(16 * step)
    assert closed_before == pytest.approx(0.0) and closed_at == pytest.approx(0.0)
    assert open_at > 0.9 and lifted > 0.3 and chick == pytest.approx(0.0)
    top = perf.part_transforms(4 * step)["hihat:top"]
    assert top[1, 3] > 0.01  # the top cymbal is lifted off the bottom one


@pytest.mark.slow
@pytest.mark.parametrize("lefty", [False, True], ids=["default-kit", "left-handed-mirror"])
def test_every_demo_at_every_tempo(lefty):
    """The wide sweep (make slow-test): every demo from 40 to 200 BPM in steps of 20."""
    kit, rig = kit_and_rig(lefty)
    for song_path in SONGS:
        song, _ = load_song(song_path, kit)
        for tempo in range(40, 201, 20):
            _, s = check_performance(Performance.build(kit, song, tempo, rig=rig))
            where = f"{song_path.stem} at {tempo} BPM"
            assert s["max_tip_error_m"] < 0.01, where
            assert s["limit_violations"] == 0 and s["crossings"] == 0, where
            assert s["unreachable"] == 0, where


def test_pedals_go_down_with_the_foot_a_moment_late():
    perf = perf_of([(0, "kick/pedal", 8, 120)])
    kick = next(s for s in perf.strokes if s.hitpoint == "kick/pedal")
    assert perf.pedal_press(kick.time - 0.3)["RF"] == pytest.approx(0.0)
    # The foot is down at the stroke's time; the board follows it just after.
    assert perf.pedal_press(kick.time)["RF"] < 1.0
    assert perf.pedal_press(kick.time + 0.015)["RF"] == pytest.approx(1.0, abs=1e-6)
    moved = perf.part_transforms(kick.time + 0.015)
    board = moved["kick:board"]
    assert not np.allclose(board, np.eye(4))
    assert np.allclose(moved["kick:beater"], np.eye(4))  # the beater on the head
    # The hi-hat foot keeps its pedal down (closed) when it is not playing.
    assert perf.pedal_press(kick.time)["LF"] == pytest.approx(1.0)


def test_mirrored_hihat_stays_closed_under_closed_notes():
    """Issue 9 item 7: on the left-handed mirror the hi-hat foot used to lift its pedal
    slowly over the whole gap before a pedal stroke, so the hi-hat opened under closed
    notes (up to 1.5 cm) and slammed shut. The foot holds still until its lift."""
    kit, rig = kit_and_rig(True)
    song, _ = load_song(ROOT / "songs" / "rock-beat.toml", kit)
    perf = Performance.build(kit, song, rig=rig)
    closed = [s.time for s in perf.strokes if s.hitpoint == "hihat/bow"]
    assert closed
    for t in closed:
        _, opening = perf.hihat_opening(t)
        assert opening < 0.05, t


def _downstrokes(perf, hand):
    """(impact time, seconds from the upswing key to the impact) of ``hand``'s strokes."""
    tr = perf.arms[hand]
    out = []
    for t, _, _ in tr.impacts:
        k = int(np.flatnonzero(np.isclose(tr.times, t))[0])
        out.append((t, t - float(tr.times[k - 1])))
    return out


def test_a_block_with_its_own_tempo_times_its_strokes_by_it():
    """Quarter notes on the snare at 120 BPM, then a block at 60 BPM: the slow block's
    downstrokes are its own sixteenths (capped at the longest downstroke), as the same
    quarters are in a song at 60 BPM; the first block's stay those of 120 BPM."""
    from drumtutor.core.motion.arms import MAX_DOWN

    kit, rig = kit_and_rig(False)
    quarters = {("snare/head", s): Note(100) for s in (0, 8, 16, 24)}
    song = Song(tempo=120.0, blocks=[Block(notes=dict(quarters)),
                                     Block(notes=dict(quarters), tempo=60.0)])
    perf = Performance.build(kit, song, rig=rig)
    hand = max(perf.arms, key=lambda h: len(perf.arms[h].impacts))
    downs = _downstrokes(perf, hand)
    fast = [d for t, d in downs if t < 2.0]
    slow = [d for t, d in downs if t >= 2.0]
    assert fast and slow
    assert fast == pytest.approx([2 * 60 / 120 / 8] * len(fast))  # a 1/16 at 120 BPM
    assert slow == pytest.approx([min(2 * 60 / 60 / 8, MAX_DOWN)] * len(slow))
    # The same as the whole song at 60 BPM.
    alone = Performance.build(kit, Song(tempo=60.0, blocks=[Block(notes=dict(quarters))]),
                              rig=rig)
    assert [d for _, d in _downstrokes(alone, hand)][1:] == pytest.approx(slow[1:])


def test_the_hand_under_a_crossing_is_not_pulled_back_behind_the_body():
    """The tom fill on the default kit, where the arms cross after the crash: the left
    elbow hangs along the leaning trunk (~9 cm behind the shoulder in the kit's frame: the
    trunk's own 18° lean) and is not pulled 20 cm behind it (23.8 cm at 4.43 s before the
    trunk turned toward the crash; 18.6 cm since)."""
    from drumtutor.core.motion.collide import forward_many

    kit, rig = kit_and_rig(False)
    song, _ = load_song(ROOT / "songs" / "tom-fill.toml", kit)
    perf = Performance.build(kit, song, rig=rig)
    t = np.arange(0.0, perf.length, 1.0 / 60.0)
    pos, _ = forward_many(rig, perf.angles_many(t))
    sk = rig.skel
    behind = pos[:, sk.index("l_shoulder"), 2] - pos[:, sk.index("l_elbow"), 2]
    assert 0.05 < float(np.median(behind)) < 0.11
    assert float(behind.max()) < 0.20, (float(behind.max()), float(t[int(behind.argmax())]))
