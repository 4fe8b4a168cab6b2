"""The quality matrix of issue 9 ("Done when"): every demo song at 40 BPM, at its own tempo
and at 200 BPM, on the default kit, its left-handed mirror and four kits edited by catalog
operations (ride far right and high; hi-hat 16 cm lower; snare 10 cm closer; a second
crash on the left), measured by check-motion (drumtutor.core.motion.check) at every frame:

* no collision deeper than 5 mm (drummer, sticks and kit, any pair),
* every tip stroke's hand above the surface it strikes,
* stick tip in the air at 15 m/s or slower,
* no joint-limit violation, no unreachable stroke.

To the "body" engineer (and whoever improves the drummer): a case that fails today carries
``xfail(strict=True)`` in KNOWN with the figures measured when it was marked. When your
change makes a case pass, pytest reports XPASS(strict) as a failure: delete its line from
KNOWN. Regenerate the table with ``.venv/bin/python tests/motion/test_quality.py`` (it
prints every case's figures and a fresh KNOWN). Never loosen the thresholds here.

Performances are built once per (kit, song, tempo) and cached in this module.
"""
from __future__ import annotations

import copy
import math
from functools import cache
from pathlib import Path

import pytest

from drumtutor.core.kit import ops
from drumtutor.core.kit.files import load_kit
from drumtutor.core.motion.check import THRESHOLDS, check_performance
from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.rig import DrummerRig
from drumtutor.core.song.files import load_song

ROOT = Path(__file__).resolve().parents[2]

SONGS = sorted(p.stem for p in (ROOT / "songs").glob("*.toml"))
TEMPOS = ("40", "100%", "200")
KITS = ("default", "mirror", "ride-far-right-high", "hihat-16cm-lower", "snare-10cm-closer",
        "second-crash-left")


def _moved(kit, part_id, axis, delta) -> None:
    _, clamped = ops.move_part(kit, part_id, axis, delta)
    assert not clamped, f"{part_id} {axis} {delta:+} m is outside the catalog's range"


@cache
def kit_named(name: str):
    base = load_kit(ROOT / "kits" / "default.toml")
    if name == "default":
        kit = base
    elif name == "mirror":
        kit = ops.mirror_kit(base)
    else:
        kit = copy.deepcopy(base)
        if name == "ride-far-right-high":  # the drummer's right is -X
            _moved(kit, "cymbalstand1", "x", -0.25)
            _moved(kit, "ride", "y", 0.30)
        elif name == "hihat-16cm-lower":
            _moved(kit, "hihat", "y", -0.16)
        elif name == "snare-10cm-closer":  # the drummer sits toward -Z
            _moved(kit, "snarestand", "z", -0.10)
        elif name == "second-crash-left":  # left of the first crash, a little lower
            stand = ops.add_part(kit, "root", "cymbal-boom-stand")
            ops.set_position(kit, stand.id, "x", 0.66)
            ops.set_position(kit, stand.id, "z", 0.80)
            ops.set_rotation(kit, stand.id, "y", math.radians(25.0))  # boom toward the seat
            crash = ops.add_part(kit, stand.id, "crash", size=(18, 0))
            _moved(kit, crash.id, "y", 0.02)
        else:
            raise KeyError(name)
    return kit, DrummerRig.for_kit(kit)


@cache
def measured(song: str, tempo: str, kit_name: str) -> dict:
    """check-motion's summary of one case."""
    kit, rig = kit_named(kit_name)
    s, _ = load_song(ROOT / "songs" / f"{song}.toml", kit)
    bpm = s.tempo if tempo == "100%" else float(tempo)
    perf = Performance.build(kit, s, bpm, rig=rig)
    _, summary = check_performance(perf)
    return summary


def problems(s: dict) -> list[str]:
    """What the case does wrong, with the figures: empty when it is clean."""
    out = []
    if s["max_penetration_mm"] > THRESHOLDS["collision_mm"]:
        out.append(f"collision {s['max_penetration_mm']:.0f} mm ({s['max_penetration_pair']})")
    if s["tip_strokes_hand_below"]:
        out.append(f"{s['tip_strokes_hand_below']} tip strokes with the hand not above the "
                   f"surface (lowest {s['min_tip_hand_height_m'] * 1000:.0f} mm)")
    if s["max_tip_speed_mps"] is not None and s["max_tip_speed_mps"] > THRESHOLDS["tip_speed_mps"]:
        out.append(f"tip {s['max_tip_speed_mps']:.1f} m/s in the air")
    if s["limit_violations"]:
        out.append(f"{s['limit_violations']} limit violations")
    if s["unreachable"]:
        out.append(f"{s['unreachable']} unreachable")
    return out


def case_id(song: str, tempo: str, kit: str) -> str:
    return f"{song}-{tempo.replace('%', 'pc')}-{kit}"


# Measured when marked (see the module docstring); the reason is what was wrong then.
KNOWN: dict[str, str] = {}  # every case clean since 2026-12-22


def _cases():
    for kit in KITS:
        for song in SONGS:
            for tempo in TEMPOS:
                cid = case_id(song, tempo, kit)
                marks = [pytest.mark.xfail(strict=True, reason=KNOWN[cid])] if cid in KNOWN else []
                yield pytest.param(song, tempo, kit, id=cid, marks=marks)


@pytest.mark.parametrize("song, tempo, kit", list(_cases()))
def test_quality(song, tempo, kit):
    found = problems(measured(song, tempo, kit))
    assert not found, "; ".join(found)


if __name__ == "__main__":
    known = {}
    for kit in KITS:
        for song in SONGS:
            for tempo in TEMPOS:
                found = problems(measured(song, tempo, kit))
                cid = case_id(song, tempo, kit)
                print(f"{cid:<40} {'; '.join(found) or 'clean'}", flush=True)
                if found:
                    known[cid] = "; ".join(found)
    print("\nKNOWN: dict[str, str] = {")
    for cid, why in known.items():
        print(f"    {cid!r}: {why!r},")
    print("}")
