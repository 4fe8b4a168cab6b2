"""Catalog rules as the kit editor enforces them."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumtutor.core.kit import ops
from drumtutor.core.kit.catalog import default_catalog
from drumtutor.core.kit.model import Hitpoint, Kit
from drumtutor.core.kit.ops import KitEditError


def test_catalog_has_every_part_type_of_the_spec():
    cat = default_catalog()
    roles = {t.role for t in cat.types.values()}
    assert {"kick", "snare", "rack-tom", "floor-tom", "hihat", "ride", "crash", "splash",
            "china", "cowbell"} <= roles
    for name in ("tom-holder-double", "cymbal-stand", "cymbal-boom-stand", "cymbal-arm",
                 "snare-stand", "hihat-stand", "floortom-legs", "double-pedal"):
        assert name in cat.types
    rack = cat.types["rack-tom"]
    assert min(s[0] for s in rack.sizes) == 8 and max(s[0] for s in rack.sizes) == 14
    floor = cat.types["floor-tom"]
    assert min(s[0] for s in floor.sizes) == 14 and max(s[0] for s in floor.sizes) == 18
    # Real sizes: a 14" snare is 0.3556 m across.
    assert cat.types["snare"].diameter == pytest.approx(14 * 0.0254)
    # The hi-hat carries the left-foot pedal; the kick a right-foot one.
    assert {h.kind for h in cat.types["hihat"].hitpoints} >= {"left-foot", "tip"}
    assert [h.kind for h in cat.types["kick"].hitpoints] == ["right-foot"]
    # Stands and holders get no hitpoints.
    for t in cat.types.values():
        if t.family in ("stand", "holder"):
            assert not t.hitpoints


def test_allowed_add_snaps_to_mount_point():
    kit = Kit()
    ops.add_part(kit, "root", "cymbal-stand")
    crash = ops.add_part(kit, "cymbalstand1", "crash")
    assert crash.id == "crash1"
    w = kit.world_matrix(crash)
    # The cymbal's centre sits at the end of the stand's tube (1.05 m up).
    assert w[:3, 3] == pytest.approx([0.0, 1.05, 0.0])
    assert crash.priority == default_catalog().types["crash"].priority
    assert [h.name for h in crash.hitpoints] == ["edge"]


def test_refused_add_says_why():
    kit = Kit()
    ops.add_part(kit, "root", "kick")
    with pytest.raises(KitEditError, match="cannot be added to kick"):
        ops.add_part(kit, "kick", "snare")


def test_root_takes_only_floor_parts():
    kit = Kit()
    for t in ("kick", "cymbal-stand", "hihat-stand", "snare-stand", "floortom-legs"):
        ops.add_part(kit, "root", t)
    for t in ("snare", "rack-tom", "crash", "hihat", "tom-holder-double"):
        with pytest.raises(KitEditError, match="kit's floor"):
            ops.add_part(kit, "root", t)


def test_count_limit_double_holder_takes_two_toms():
    kit = Kit()
    ops.add_part(kit, "root", "kick")
    ops.add_part(kit, "kick", "tom-holder-double")
    a = ops.add_part(kit, "tomholder1", "rack-tom")
    b = ops.add_part(kit, "tomholder1", "rack-tom")
    assert (a.id, b.id) == ("tom1", "tom2")
    assert a.mount != b.mount  # each on its own arm
    assert not np.allclose(kit.world_matrix(a)[:3, 3], kit.world_matrix(b)[:3, 3])
    with pytest.raises(KitEditError, match="maximum"):
        ops.add_part(kit, "tomholder1", "rack-tom")


def test_cymbal_arm_takes_one_cymbal_of_any_type():
    kit = Kit()
    ops.add_part(kit, "root", "kick")
    ops.add_part(kit, "kick", "cymbal-arm")
    ops.add_part(kit, "cymbalarm1", "splash")
    with pytest.raises(KitEditError, match="at most 1"):
        ops.add_part(kit, "cymbalarm1", "crash")
    assert ops.allowed_children(kit, "cymbalarm1") == []


def test_cymbal_takes_nothing():
    kit = Kit()
    ops.add_part(kit, "root", "cymbal-stand")
    ops.add_part(kit, "cymbalstand1", "ride")
    with pytest.raises(KitEditError, match="it takes: nothing"):
        ops.add_part(kit, "ride", "splash")


def test_moves_are_clamped_to_the_type_range(default_kit):
    v, clamped = ops.move_part(default_kit, "snare", "y", 5.0)
    assert clamped and v == pytest.approx(default_catalog().types["snare"].move["y"][1])
    v, clamped = ops.move_part(default_kit, "snare", "y", -0.01)
    assert not clamped
    v, clamped = ops.set_rotation(default_kit, "tom1", "x", math.radians(-80))
    assert clamped and v == pytest.approx(math.radians(-40))


def test_locked_axes_refuse_with_reason(default_kit):
    with pytest.raises(KitEditError, match="cannot move along y"):
        ops.move_part(default_kit, "kick", "y", 0.1)  # the kick stands on the floor
    with pytest.raises(KitEditError, match="cannot rotate about x"):
        ops.rotate_part(default_kit, "snarestand", "x", 0.1)


def test_moving_a_part_moves_its_subtree(default_kit):
    before = default_kit.hitpoint_world("tom1/head")
    ops.move_part(default_kit, "kick", "x", 0.2)
    after = default_kit.hitpoint_world("tom1/head")
    assert after - before == pytest.approx([0.2, 0.0, 0.0])


def test_body_change_only_within_its_group(default_kit):
    ops.change_body(default_kit, "crash1", "china")
    assert default_kit.part("crash1").type == "china"
    with pytest.raises(KitEditError, match="only become another of its kind"):
        ops.change_body(default_kit, "tom1", "snare")
    with pytest.raises(KitEditError, match="comes in"):
        ops.change_body(default_kit, "tom1", size=(11, 9))
    # A bigger tom: the rim-near hitpoint moves out with the shell.
    before = default_kit.part("tom2").hitpoints[0].position
    ops.change_body(default_kit, "tom2", size=(14, 11))
    after = default_kit.part("tom2").hitpoints[0].position
    assert abs(after[2]) > abs(before[2])


def test_ride_to_crash_gets_crash_hitpoints(default_kit):
    ops.change_body(default_kit, "ride", "crash")
    assert [h.name for h in default_kit.part("ride").hitpoints] == ["edge"]


def test_ids_are_stable_and_readable(default_kit):
    assert {"kick", "snare", "tom1", "tom2", "floortom1", "hihat", "ride", "crash1"} <= (
        default_kit.ids())
    assert {"snare/head", "snare/rim", "hihat/pedal", "hihat/bow", "hihat/edge", "ride/bow",
            "ride/bell", "crash1/edge", "kick/pedal"} <= set(default_kit.hitpoint_ids())
    ops.add_part(default_kit, "root", "cymbal-stand")
    assert ops.add_part(default_kit, "cymbalstand2", "crash").id == "crash2"
    ops.add_part(default_kit, "root", "snare-stand")
    assert ops.add_part(default_kit, "snarestand2", "snare").id == "snare2"


def test_rename_refuses_bad_or_taken_ids(default_kit):
    with pytest.raises(KitEditError, match="already used"):
        ops.rename_part(default_kit, "tom1", "tom2")
    with pytest.raises(KitEditError, match="invalid id"):
        ops.rename_part(default_kit, "tom1", "Tom 1")
    ops.rename_part(default_kit, "tom1", "hightom")
    assert "hightom/head" in default_kit.hitpoint_ids()


def test_priority_range(default_kit):
    ops.set_priority(default_kit, "hihat", -3)
    with pytest.raises(KitEditError, match="-3"):
        ops.set_priority(default_kit, "hihat", 4)


def test_hitpoints_and_levels_edit(default_kit):
    hp = Hitpoint("edge", "shoulder", (0.0, 0.0, -0.15))
    ops.add_hitpoint(default_kit, "tom1", hp)
    assert "tom1/edge" in default_kit.hitpoint_ids()
    with pytest.raises(KitEditError, match="already has"):
        ops.add_hitpoint(default_kit, "tom1", Hitpoint("edge", "tip", (0, 0, 0)))
    with pytest.raises(KitEditError, match="hardware"):
        ops.add_hitpoint(default_kit, "snarestand", Hitpoint("x", "tip", (0, 0, 0)))
    with pytest.raises(KitEditError, match="velocity range"):
        ops.edit_level(default_kit, "snare/head", 0, vmin=60, vmax=20)
    ops.edit_level(default_kit, "snare/head", 0, vmax=40)
    assert default_kit.part("snare").hitpoint("head").levels[0].vmax == 40
    ops.remove_level(default_kit, "snare/head", 2)
    assert len(default_kit.part("snare").hitpoint("head").levels) == 2
    ops.remove_hitpoint(default_kit, "tom1/edge")
    assert "tom1/edge" not in default_kit.hitpoint_ids()


def test_remove_subtree(default_kit):
    ops.remove_part(default_kit, "kick")
    assert not {"tom1", "tom2", "tomholder1", "kick"} & default_kit.ids()
    with pytest.raises(KitEditError):
        ops.remove_part(default_kit, "root")


def test_mirror_for_a_left_handed_player(default_kit):
    lefty = ops.mirror_kit(default_kit)
    for hid in default_kit.hitpoint_ids():
        a, b = default_kit.hitpoint_world(hid), lefty.hitpoint_world(hid)
        assert b == pytest.approx([-a[0], a[1], a[2]], abs=1e-9), hid
    assert lefty.part("hihat").priority == -default_kit.part("hihat").priority
    assert lefty.part("ride").priority == -3
    kinds = {r.id: r.hitpoint.kind for r in lefty.hitpoints()}
    assert kinds["hihat/pedal"] == "right-foot" and kinds["kick/pedal"] == "left-foot"
    # The tom on the drummer's left arm of the holder is now on the right arm.
    assert lefty.part("tom1").mount != default_kit.part("tom1").mount
    # Mirroring twice gives the original back.
    again = ops.mirror_kit(lefty)
    for hid in default_kit.hitpoint_ids():
        assert again.hitpoint_world(hid) == pytest.approx(default_kit.hitpoint_world(hid))


def test_default_kit_is_realistic(default_kit):
    w = {h: default_kit.hitpoint_world(h) for h in default_kit.hitpoint_ids()}
    assert 0.70 <= w["snare/head"][1] <= 0.80  # a few cm above the thighs (decision 0009)
    assert 0.85 <= w["hihat/bow"][1] <= 0.95 and w["hihat/bow"][0] > w["snare/head"][0] + 0.2
    assert 1.00 <= w["ride/bow"][1] <= 1.15 and w["ride/bow"][0] < -0.3
    assert 1.20 <= w["crash1/edge"][1] <= 1.40
    assert 0.75 <= w["tom1/head"][1] <= 0.85
    assert w["kick/pedal"][0] < 0 < w["hihat/pedal"][0]  # right foot, left foot
