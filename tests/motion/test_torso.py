"""The trunk turns toward what the arm alone reaches badly (drumtutor.core.motion.torso): a ride far
out and up is played with the torso turned to it and the elbow bent; the default kit's
grooves turn a little toward the ride, floor tom and crash only, where that plays clean; the turn is smooth and ahead of the stroke; the collision
model's trunk and head turn with it; check-motion reports it."""
from __future__ import annotations

import copy
import json
import math
import subprocess
import sys
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.kit import ops
from drumtutor.core.kit.files import load_kit, save_kit
from drumtutor.core.motion.check import check_performance
from drumtutor.core.motion.collide import CollisionModel
from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.rig import DrummerRig
from drumtutor.core.motion.torso import LEAD, NATURAL_MAX, TorsoTrack, spine_joints
from drumtutor.core.song.files import load_song

ROOT = Path(__file__).resolve().parents[2]


@cache
def _kit(name: str):
    kit = copy.deepcopy(load_kit(ROOT / "kits" / "default.toml"))
    if name == "ride-far-right-high":  # as tests/motion/test_quality.py edits it
        ops.move_part(kit, "cymbalstand1", "x", -0.25)
        ops.move_part(kit, "ride", "y", 0.30)
    return kit


@cache
def _perf(kit_name: str, song: str) -> Performance:
    kit = _kit(kit_name)
    s, _ = load_song(ROOT / "songs" / f"{song}.toml", kit)
    return Performance.build(kit, s)


def _elbow_flex_deg(perf: Performance, t: float) -> float:
    a = perf.angles_at(t)
    return -math.degrees(float(a[perf.rig.skel.index("r_elbow"), 0]))


def test_a_far_high_ride_is_played_with_the_torso_turned_and_the_elbow_bent():
    perf = _perf("ride-far-right-high", "jazz-ride")
    checks, summary = check_performance(perf)
    ride = [c for c in checks if c.hitpoint.startswith("ride/") and c.limb == "RH"]
    assert ride
    # Turned toward the ride, on the drummer's right (negative yaw), at every ride stroke.
    assert all(c.torso_yaw_deg < -10.0 for c in ride), [c.torso_yaw_deg for c in ride]
    # The elbow bent at the ride (upright it reached with the upper arm above the
    # shoulder: docs/decisions/0009).
    bent = [_elbow_flex_deg(perf, c.time) for c in ride]
    assert min(bent) > 40.0
    assert summary["max_torso_yaw_deg"] >= 10.0
    assert summary["max_penetration_mm"] <= 5.0, summary["max_penetration_pair"]
    assert summary["max_tip_error_m"] < 0.001
    assert summary["limit_violations"] == 0


SIDE_DRUMS = ("ride", "floortom", "crash")  # what a drummer turns toward on the default kit


@pytest.mark.parametrize("song", ["jazz-ride", "rock-beat", "funk-16ths", "tom-fill"])
def test_the_default_kit_turns_a_little_and_only_toward_ride_floor_tom_and_crash(song):
    """No gratuitous motion: hi-hat, snare and rack toms are played from the seated trunk;
    toward the ride, the floor tom and the crash (off to the side, reached without strain)
    the trunk turns a little (at most NATURAL_MAX), where the turned passage plays clean."""
    perf = _perf("default", song)
    times = np.arange(0.0, perf.length, 1.0 / 60.0)
    deg = perf.torso.degrees_at(times)
    assert float(np.abs(deg).max()) <= math.degrees(NATURAL_MAX) + 1e-6
    assert float(np.abs(deg[:, 1]).max()) == 0.0  # no lean: nothing low and far
    hands = [s for s in perf.strokes if s.limb in ("RH", "LH")]
    for s in hands:
        yaw = float(perf.torso.degrees_at([s.time])[0, 0])
        if abs(yaw) > 3.0:  # turned here: a side drum is being played or is near
            near = {x.hitpoint.split("/")[0].rstrip("0123456789") for x in hands
                    if abs(x.time - s.time) <= LEAD + 0.5}
            assert near & set(SIDE_DRUMS), (s.time, s.hitpoint, yaw, near)
    _, summary = check_performance(perf)
    assert summary["max_penetration_mm"] <= 5.0, summary["max_penetration_pair"]
    assert summary["max_tip_speed_mps"] <= 15.0
    if song == "jazz-ride":  # the ride pattern: turned toward the ride, on the right
        ride = [float(perf.torso.degrees_at([s.time])[0, 0]) for s in hands
                if s.hitpoint.startswith("ride/")]
        assert ride and max(ride) <= -5.0, ride
    if song == "funk-16ths":  # hi-hat, snare: upright
        assert float(np.abs(deg).max()) < 3.0


def test_a_passage_that_plays_worse_turned_is_turned_half_then_not_at_all(monkeypatch):
    """The verification of drumtutor.core.motion.performance: a turned passage reported as going
    through the kit is tried at half the turn and then played upright; the others keep
    theirs."""
    import drumtutor.core.motion.performance as P
    from drumtutor.core.motion.torso import runs

    kit = _kit("default")
    s, _ = load_song(ROOT / "songs" / "tom-fill.toml", kit)
    full = Performance.build(kit, s)
    passages = runs(full.torso)
    assert len(passages) >= 2
    first = passages[0]
    seen = []
    real = P._passage_figures

    def reported(perf, arms, torso, times, passages):
        out = real(perf, arms, torso, times, passages)
        turned = float(np.abs(torso.at([0.5 * (first[0] + first[1])])[0]).max())
        seen.append(turned)
        # The first passage goes 10 mm through the kit whenever its trunk is turned.
        return [(0.010 if n == 0 and turned > 0.0 else d, v) for n, (d, v) in enumerate(out)]

    monkeypatch.setattr(P, "_passage_figures", reported)
    perf = Performance.build(kit, s)
    mid = 0.5 * (first[0] + first[1])
    assert float(np.abs(perf.torso.at([mid])[0])[0]) == 0.0  # played upright at last
    assert len([x for x in seen if x > 0.0]) == 2  # ... after full and half
    for t0, t1 in passages[1:]:  # the others as turned as before
        m = 0.5 * (t0 + t1)
        assert perf.torso.at([m])[0] == pytest.approx(full.torso.at([m])[0])


@pytest.mark.parametrize("kit_name, song", [("ride-far-right-high", "jazz-ride"),
                                            ("ride-far-right-high", "waltz"),
                                            ("default", "jazz-ride"), ("default", "rock-beat")])
def test_the_turn_is_smooth_and_comes_before_the_stroke(kit_name, song):
    perf = _perf(kit_name, song)
    fps = 120.0
    times = np.arange(0.0, perf.length, 1.0 / fps)
    j, _, _ = spine_joints(perf.rig)
    spine = perf.angles_many(times)[:, j]
    speed = np.degrees(np.abs(np.diff(spine, axis=0))).max(axis=(1, 2)) * fps
    assert float(speed.max()) < 120.0  # degrees per second and joint: a trunk, not a snap
    strokes = sorted(s.time for s in perf.strokes)
    turned = [t for t in strokes if abs(perf.torso.degrees_at([t])[0, 0]) > 5.0]
    assert turned
    # Complete ahead of a turned stroke that follows none nearer: the hands' targets lead.
    free = [t for t in turned if not any(t - 0.5 < u < t for u in strokes)]
    for t in free:
        before = perf.torso.degrees_at([t - LEAD])[0, 0]
        assert before == pytest.approx(perf.torso.degrees_at([t])[0, 0])
    if song == "jazz-ride":
        assert free


def test_the_collision_model_turns_the_trunk_and_head_with_the_spine():
    rig = DrummerRig.for_kit(_kit("default"))
    model = CollisionModel.build(rig, _kit("default"))
    j, ys, ls = spine_joints(rig)
    assert len(j) >= 1
    track = TorsoTrack(np.array([0.0]), np.array([math.radians(-20.0)]), np.zeros(1), j, ys, ls)
    turned = track.apply(rig, rig.seated[None].copy(), [0.0])
    _, eb0 = model.endpoints(rig.seated[None])
    _, eb1 = model.endpoints(turned)
    moved = [b.name for i, b in enumerate(model.body) if b.kind in ("torso", "neck", "head")
             # Turned to the drummer's right (-X): what lies in front of the spine swings
             # that way.
             and eb1[0, i, 0] - eb0[0, i, 0] < -0.005]
    assert "head" in moved and any(n.startswith("torso") for n in moved), moved


def test_check_motion_json_has_the_torso_as_new_keys(tmp_path):
    kit = _kit("ride-far-right-high")
    save_kit(kit, tmp_path / "ride-far.toml")
    for sounds in (ROOT / "kits").glob("*-sounds"):
        (tmp_path / sounds.name).symlink_to(sounds)
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check-motion", "--json", "--kit",
                        str(tmp_path / "ride-far.toml"), str(ROOT / "songs" / "jazz-ride.toml")],
                       check=False, capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert {"max_torso_yaw_deg", "max_torso_lean_deg", "min_thigh_clearance_mm",
            "max_penetration_mm"} <= set(out["summary"])
    first = out["strokes"][0]
    assert {"torso_yaw_deg", "torso_lean_deg", "thigh_clearance_mm", "tip_error_m"} <= set(first)
    assert out["summary"]["max_torso_yaw_deg"] > 10.0


@pytest.mark.parametrize("song", ["rock-beat", "tom-fill", "waltz"])
@pytest.mark.parametrize("tempo", [40.0, None])
def test_after_a_crash_the_hand_comes_down_from_the_face(song, tempo):
    """Issue 9 item 9: after a crash the hand stayed crossed in front of the face for over
    a second. Within half a second of every crash stroke the wrist is below the face."""
    kit = _kit("default")
    s, _ = load_song(ROOT / "songs" / f"{song}.toml", kit)
    perf = Performance.build(kit, s, tempo)
    sk = perf.rig.skel
    face = perf.rig.joint_world(perf.rig.seated, "skullbase")[1] - 0.12
    crashes = [x for x in perf.strokes if x.hitpoint.startswith("crash") and x.limb in ("RH", "LH")]
    assert crashes
    for c in crashes:
        wrist = sk.index(("r" if c.limb == "RH" else "l") + "_wrist")
        times = np.arange(c.time + 0.5, min(c.time + 2.0, perf.length), 1.0 / 60.0)
        if not len(times):
            continue
        heights = [perf.rig.forward(a)[0][wrist][1] for a in perf.angles_many(times)]
        assert max(heights) < face, (c.time, c.limb)
