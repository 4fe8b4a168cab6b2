"""The drummer adapts the sitting to the kit (drumtutor.core.motion.seating): legs clear of stand
legs, shells and hardware; the kit, throne included, never moved; a clear default left as
it was."""
from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.kit import ops
from drumtutor.core.kit.files import load_kit, save_kit
from drumtutor.core.motion.collide import LEG_PARTS, CollisionModel
from drumtutor.core.motion.rig import PEDAL_TRAVEL, DrummerRig, _pedal_points
from drumtutor.core.motion.sitting import seat

ROOT = Path(__file__).resolve().parents[2]


def _kit(snare_z: float = 0.0, snare_y: float = 0.0):
    kit = copy.deepcopy(load_kit(ROOT / "kits" / "default.toml"))
    if snare_z:
        ops.move_part(kit, "snarestand", "z", snare_z)
    if snare_y:
        ops.move_part(kit, "snare", "y", snare_y)
    return kit


def _leg_clearance(rig: DrummerRig, kit, press: float = 0.2) -> float:
    """Least distance (m) of thighs and calves to the kit (not the throne they sit on nor
    the pedals they rest on), foot up and pressed."""
    model = CollisionModel.build(rig, kit)
    sel = [p for p, (i, j) in enumerate(model.pairs)
           if model.pair_kind[p] == 0 and model.body[i].kind in LEG_PARTS]
    pressed = rig.seated.copy()
    for s in ("l", "r"):
        pressed[rig.skel.index(f"{s}_ankle"), 0] += press
    pen = model.penetrations(np.stack([rig.seated, pressed]))
    return -float(pen[:, sel].max())


def test_a_clear_default_seat_is_kept_exactly():
    kit = _kit()
    rig = DrummerRig.for_kit(kit)
    feet = {f: p + np.array([0.0, PEDAL_TRAVEL, 0.0]) for f, p in _pedal_points(kit).items()}
    base = seat(rig.skel, kit.throne_height, feet["RF"], feet["LF"],
                np.asarray(kit.throne_position, float))
    legs = [rig.skel.index(f"{s}_{n}") for s in "lr" for n in ("hip", "knee", "ankle")]
    np.testing.assert_array_equal(rig.root.position, base.root.position)
    np.testing.assert_array_equal(rig.seated[legs], base.angles[legs])


def test_snare_closer_the_legs_clear_its_stand_and_the_kit_stays():
    kit = _kit(snare_z=-0.10)
    before = {k: v.copy() for k, v in kit.world_matrices().items()}
    throne = (tuple(kit.throne_position), kit.throne_height)
    feet = {f: p.copy() for f, p in _pedal_points(kit).items()}
    default_rig = DrummerRig.for_kit(_kit())
    rig = DrummerRig.for_kit(kit)
    assert _leg_clearance(rig, kit) > 0.0
    # The default seating on this kit puts the right calf through a leg of the snare stand.
    assert _leg_clearance(default_rig, kit) < 0.0
    after = kit.world_matrices()
    assert all(np.array_equal(before[k], after[k]) for k in before)
    assert (tuple(kit.throne_position), kit.throne_height) == throne
    # The feet are still on their pedals.
    for f, side in (("RF", "r"), ("LF", "l")):
        toe = rig.skel.site_positions(rig.seated, rig.root)[f"{side}_toe_tip"]
        assert np.linalg.norm(toe - (feet[f] + [0.0, PEDAL_TRAVEL, 0.0])) < 0.003


@pytest.mark.parametrize("snare_y", [-0.12, -0.10])
def test_a_snare_near_65cm_clears_the_thighs(snare_y):
    """SPEC's 'for orientation' height: the drummer sits back on the throne (thighs
    sloping down more, knees lower and further back) so the snare clears the thighs."""
    kit = _kit(snare_y=snare_y)
    m = kit.world_matrices()
    head = kit.hitpoint_world("snare/head", m)
    assert 0.64 < head[1] < 0.68
    rig = DrummerRig.for_kit(kit)
    assert _leg_clearance(rig, kit) > 0.0
    assert _leg_clearance(DrummerRig.for_kit(_kit()), kit) < -0.01  # as seated before


@pytest.mark.slow
def test_check_motion_on_a_65cm_snare_reports_the_thighs_clear(tmp_path):
    kit = _kit(snare_y=-0.12)
    save_kit(kit, tmp_path / "low-snare.toml")
    for wav in (ROOT / "kits").glob("*-sounds"):
        (tmp_path / wav.name).symlink_to(wav)
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check-motion", "--json", "--kit",
                        str(tmp_path / "low-snare.toml"), str(ROOT / "songs" / "jazz-ride.toml")],
                       check=False, capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)["summary"]
    assert summary["min_thigh_clearance_mm"] > 0.0
    assert summary["max_penetration_mm"] <= 5.0, summary["max_penetration_pair"]
