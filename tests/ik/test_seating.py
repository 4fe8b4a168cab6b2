"""Seating: pelvis on the stool, feet on the pedals, knees up and forward, limits kept."""
from __future__ import annotations

import numpy as np
import pytest

from drumtutor.core.ik.skeleton import Skeleton
from drumtutor.core.motion.sitting import seat

# Pedal points (toe tips) in the kit frame: the default kit's kick / hi-hat pedal hitpoints
# as the kit file has them now (close to the stool), and a roomier set-up.
CLOSE = (np.array([-0.12, 0.06, 0.42]), np.array([0.34, 0.06, 0.36]))
ROOMY = (np.array([-0.15, 0.08, 0.62]), np.array([0.30, 0.08, 0.55]))


def _drummer_skeletons():
    from drumtutor.core.hanim.drummer import load_default_drummer
    from drumtutor.core.ik.synthetic import humanoid

    h = load_default_drummer()
    return {"drummer": Skeleton.from_humanoid(h),
            "drummer-thesis": Skeleton.from_humanoid(h, "thesis"),
            "synthetic-79": humanoid(full=True)}


SKELETONS = _drummer_skeletons()


@pytest.mark.parametrize("name", sorted(SKELETONS))
@pytest.mark.parametrize("pedals", [CLOSE, ROOMY], ids=["close", "roomy"])
@pytest.mark.parametrize("stool", [0.50, 0.55, 0.62])
def test_feet_on_pedals_knees_up_and_forward(name, pedals, stool):
    skel = SKELETONS[name]
    kick, hihat = pedals
    sp = seat(skel, stool, kick, hihat)
    assert np.all(np.isfinite(sp.angles))
    assert skel.within_limits(sp.angles)
    pos, _ = skel.forward(sp.angles, sp.root)
    sites = skel.site_positions(sp.angles, sp.root)
    i = skel.index
    # Hips on the seat: at seat height plus the flesh below the hip joints.
    hips = 0.5 * (pos[i("l_hip")] + pos[i("r_hip")])
    assert stool < hips[1] < stool + 0.15
    for side, pedal in (("r", kick), ("l", hihat)):
        toe = sites[f"{side}_toe_tip"]
        heel = sites[f"{side}_heel"]
        assert np.linalg.norm(toe - pedal) < 0.01
        hip, knee, ankle = pos[i(f"{side}_hip")], pos[i(f"{side}_knee")], pos[i(f"{side}_ankle")]
        assert knee[1] > ankle[1] + 0.2  # knee up
        assert knee[2] > hip[2] + 0.2  # knee forward of the hip
        assert heel[2] < toe[2] - 0.1  # heel behind the pedal point
        assert heel[1] > -0.01  # not through the floor
        # Thighs roughly horizontal: the knee within 30 degrees of the hip's level.
        thigh = knee - hip
        assert abs(np.degrees(np.arcsin(thigh[1] / np.linalg.norm(thigh)))) < 30
        # The knee bends forward, never backwards (its flexion is +X in H-Anim's signs).
        assert sp.angles[i(f"{side}_knee"), 0] > 0.3


def test_roomy_pedals_put_the_heel_on_the_heel_plate():
    skel = SKELETONS["drummer"]
    sp = seat(skel, 0.55, *ROOMY)
    sites = skel.site_positions(sp.angles, sp.root)
    # The kick foot lies on its board: the heel down at floor level.
    heel_height = skel.site_positions()["r_heel"][1]
    assert abs(sites["r_heel"][1] - heel_height) < 0.02
    assert sp.foot_angle_error["r"] < np.radians(3)


def test_stool_position_moves_the_drummer():
    skel = SKELETONS["drummer"]
    shift = np.array([0.1, 0.0, -0.05])
    a = seat(skel, 0.55, *ROOMY)
    b = seat(skel, 0.55, ROOMY[0] + shift, ROOMY[1] + shift, stool_position=shift)
    assert np.allclose(b.root.position - a.root.position, shift)
    assert np.allclose(a.angles, b.angles, atol=1e-6)


def test_missing_pedal_rests_the_foot_on_the_floor():
    skel = SKELETONS["drummer"]
    sp = seat(skel, 0.55, ROOMY[0], None)
    sites = skel.site_positions(sp.angles, sp.root)
    assert abs(sites["l_toe_tip"][1] - skel.site_positions()["l_toe_tip"][1]) < 0.01
    assert skel.within_limits(sp.angles)


def test_bad_input_raises():
    skel = SKELETONS["drummer"]
    with pytest.raises(ValueError):
        seat(skel, -1.0, *ROOMY)
    with pytest.raises(ValueError):
        seat(skel, 0.55, np.array([np.nan, 0, 0]), ROOMY[1])
