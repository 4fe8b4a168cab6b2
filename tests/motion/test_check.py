"""check-motion's measurements (drumtutor.core.motion.check, drumtutor.cli.check_motion): collisions at
every frame with their pair and time, the hand over the surface, tip and joint speeds,
thigh clearance, and ``--strict``."""
from __future__ import annotations

import json
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.kit import ops
from drumtutor.core.motion.check import CHECK_FPS, breaches, check_performance
from drumtutor.core.motion.performance import Performance
from drumtutor.core.song.files import load_song

ROOT = Path(__file__).resolve().parents[2]
OLD_STROKE_KEYS = {"time", "hitpoint", "kind", "limb", "velocity", "tip_error_m",
                   "stick_angle_deg", "limit_violations", "crossings", "unreachable"}
NEW_STROKE_KEYS = {"collision_mm", "collision_pair", "collision_time", "hand_height_m",
                   "tip_speed_mps", "joint_speed_dps", "joint", "thigh_clearance_mm"}
OLD_SUMMARY_KEYS = {"strokes", "hand_strokes", "max_tip_error_m", "max_toe_error_m",
                    "min_stick_angle_deg", "max_stick_angle_deg", "tip_stroke_angle_deg",
                    "edge_stroke_angle_deg", "limit_violations", "crossings", "unreachable"}
NEW_SUMMARY_KEYS = {"max_penetration_mm", "max_penetration_pair", "max_penetration_time",
                    "collisions", "min_tip_hand_height_m", "tip_strokes_hand_below",
                    "max_tip_speed_mps", "max_joint_speed_dps", "max_joint_speed_joint",
                    "min_thigh_clearance_mm", "min_thigh_clearance_pair", "fps", "frames",
                    "breaches"}


@lru_cache(maxsize=1)
def tom_fill():
    song, kit = load_song(ROOT / "songs" / "tom-fill.toml")
    perf = Performance.build(kit, song)
    return perf, check_performance(perf)


def test_a_drum_moved_into_the_sticks_path_is_found_at_its_strokes():
    """Raise the floor tom 5 cm (as far as its legs go) after the motion was planned for
    it: every stroke on it now ends inside the shell, and check-motion says so at that
    stroke, with the pair and a time within a frame of the impact."""
    song, kit = load_song(ROOT / "songs" / "tom-fill.toml")
    perf = Performance.build(kit, song)
    ops.move_part(kit, "floortom1", "y", 0.05)
    # At twice the default rate: the legs let the drum rise 3 cm, and a quick stroke that
    # rebounds high can dip into it and out again between two 60 fps frames.
    checks, summary = check_performance(perf, 2.0 * CHECK_FPS)
    floor = [c for c in checks if c.hitpoint == "floortom1/head"]
    assert floor
    pairs = {p["pair"]: p for p in summary["collisions"]}
    for c in floor:
        assert c.collision_mm > 8.0  # this stroke's limb is deep in something
        hit = pairs[f"{c.limb[0].lower()}_stick ~ floortom1/shell"]
        assert hit["max_mm"] > 8.0
        assert hit["first_over"] - 1.0 / CHECK_FPS <= c.time <= hit["last_over"] + 1.0 / CHECK_FPS
    assert summary["breaches"] and summary["breaches"][0].startswith("collision")


def test_tip_speed_is_the_fastest_flight_into_the_stroke():
    perf, (checks, _) = tom_fill()
    hand = [(i, c) for i, c in enumerate(checks) if c.limb == "RH"]
    (_, prev), (_, c) = hand[len(hand) // 2 - 1], hand[len(hand) // 2]
    times = np.arange(0.0, perf.length + 0.5 / CHECK_FPS, 1.0 / CHECK_FPS)
    start, end = times[:-1], times[1:]
    # The frame intervals that end after the previous impact and by this one, less the
    # one the previous impact lies inside (the bounce, not flight).
    into = (end > prev.time + 1e-9) & (end <= c.time + 1e-9)
    into &= ~((start + 1e-9 <= prev.time) & (prev.time < end - 1e-9))
    k = np.flatnonzero(into)
    tips = np.array([perf.rig.stick(a, "RH")[1] for a in perf.angles_many(times)])
    v = np.linalg.norm(tips[k + 1] - tips[k], axis=1) * CHECK_FPS
    assert c.tip_speed_mps == pytest.approx(v.max(), rel=1e-6)
    assert c.joint_speed_dps > 0 and c.joint.startswith("r_")


def test_hand_height_is_taken_over_the_struck_surface():
    perf, (checks, _) = tom_fill()
    m = perf.kit.world_matrices()
    for c in checks:
        if c.limb not in ("RH", "LH"):
            assert c.hand_height_m is None
            continue
        p = perf.kit.hitpoint_world(c.hitpoint, m)
        n = perf.kit.hitpoint_normal(c.hitpoint, m)
        wrist = perf.rig.joint_world(perf.angles_at(c.time), f"{c.limb[0].lower()}_wrist")
        # The lower of wrist and fist: never above the wrist, and a fist below it.
        assert c.hand_height_m <= (wrist - p) @ n + 1e-9
        assert c.hand_height_m >= (wrist - p) @ n - 0.12


def test_thigh_clearance_is_reported_per_stroke_and_in_sum():
    _, (checks, summary) = tom_fill()
    assert summary["min_thigh_clearance_mm"] == pytest.approx(
        min(c.thigh_clearance_mm for c in checks), abs=0.01)
    assert "thigh" in summary["min_thigh_clearance_pair"]


@pytest.mark.parametrize("change, breached", [
    ({}, False),
    ({"max_penetration_mm": 5.1}, True),
    ({"tip_strokes_hand_below": 1}, True),
    ({"max_tip_speed_mps": 15.1}, True),
    ({"limit_violations": 1}, True),
    ({"unreachable": 1}, True),
])
def test_strict_thresholds(change, breached):
    ok = {"max_penetration_mm": 4.9, "max_penetration_pair": "a ~ b",
          "max_penetration_time": 1.0, "tip_strokes_hand_below": 0,
          "min_tip_hand_height_m": -0.01, "min_tip_hand_height_at": [1.0, "snare/head", "LH"],
          "max_tip_speed_mps": 14.9, "max_tip_speed_into": [1.0, "snare/head", "LH"],
          "limit_violations": 0, "unreachable": 0}
    assert bool(breaches({**ok, **change})) is breached


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "drumtutor.cli", "check-motion", *args],
                          capture_output=True, text=True, timeout=300, cwd=ROOT, check=False)


def test_cli_json_keeps_its_keys_and_adds_the_new_ones_and_strict_fails_on_a_breach():
    song = str(ROOT / "songs" / "waltz.toml")
    plain = _cli(song, "--json")
    assert plain.returncode == 0, plain.stderr
    doc = json.loads(plain.stdout)
    for s in doc["strokes"]:
        assert OLD_STROKE_KEYS | NEW_STROKE_KEYS <= set(s)
    assert OLD_SUMMARY_KEYS | NEW_SUMMARY_KEYS <= set(doc["summary"])
    assert doc["summary"]["fps"] == CHECK_FPS
    # The posture pass (drumtutor.core.motion.posture) at its own rate, per hand stroke.
    post = doc["summary"]["posture"]
    assert post["fps"] == 240.0 and post["hand_strokes"] > 0
    hand = [s for s in doc["strokes"] if s["limb"] in ("RH", "LH")]
    assert len(hand) == post["hand_strokes"]
    assert post["clean"] == sum(s["clean"] for s in hand)
    for rule, n in post["by_rule"].items():
        assert n == sum(rule in s["rules"] for s in hand)
    strict = _cli(song, "--json", "--strict")
    assert strict.returncode == (1 if doc["summary"]["breaches"] else 0)
    assert json.loads(strict.stdout)["summary"] == doc["summary"]
    table = _cli(song, "--strict")
    assert table.returncode == strict.returncode
    last = table.stdout.strip().splitlines()[-1]
    assert last == ("no breaches" if not doc["summary"]["breaches"]
                    else "breaches: " + "; ".join(doc["summary"]["breaches"]))
