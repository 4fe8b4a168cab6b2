"""Posing the drummer: segment matrices from joint rotations, drawn on the GPU."""
from __future__ import annotations

import numpy as np
import pytest

from drumtutor.core.hanim.model import Humanoid, Joint, Mesh, Segment
from drumtutor.core.motion.pose import ScenePose
from drumtutor.core.render import meshes as M
from drumtutor.core.render.drummer_scene import DrummerScene
from drumtutor.core.render.rest_pose import seated_rest_pose


def _figure() -> Humanoid:
    """A tiny two-joint figure: a torso box and a right arm box hanging from a shoulder."""
    root = Joint("HumanoidRoot", center=np.array([0.0, 0.9, 0.0]))
    shoulder = Joint("r_shoulder", center=np.array([-0.2, 1.4, 0.0]), parent=root)
    root.children.append(shoulder)
    torso_box = M.box((0.3, 0.6, 0.2), (0.0, 1.2, 0.0))
    arm_box = M.box((0.08, 0.5, 0.08), (-0.2, 1.15, 0.0))
    torso = Segment("sacrum", meshes=[Mesh(torso_box.positions, torso_box.normals,
                                           torso_box.triangles.astype(np.int32),
                                           diffuse=(0.2, 0.6, 0.3))], joint=root)
    arm = Segment("r_upperarm", meshes=[Mesh(arm_box.positions, arm_box.normals,
                                             arm_box.triangles.astype(np.int32),
                                             diffuse=(0.9, 0.7, 0.5))], joint=shoulder)
    root.segments.append(torso)
    shoulder.segments.append(arm)
    return Humanoid(name="tiny", roots=[root], joints=[root, shoulder], segments=[torso, arm])


def test_zero_pose_draws_meshes_as_stored():
    scene = DrummerScene(_figure())
    for m in scene.segment_matrices(ScenePose()):
        assert np.allclose(m, np.eye(4))


def test_rotation_turns_about_the_joint_centre():
    fig = _figure()
    scene = DrummerScene(fig)
    pose = ScenePose(joint_rotations={"r_shoulder": M.rot_x(-np.pi / 2)})
    mats = dict(zip(scene.segment_names, scene.segment_matrices(pose), strict=True))
    centre = np.r_[fig.joint("r_shoulder").center, 1.0]
    hand = np.array([-0.2, 0.9, 0.0, 1.0])          # bottom of the arm, zero pose
    assert np.allclose(mats["r_upperarm"] @ centre, centre)   # the joint stays put
    assert np.allclose((mats["r_upperarm"] @ hand)[:3], [-0.2, 1.4, 0.5])  # arm forward (+Z)
    assert np.allclose(mats["sacrum"], np.eye(4))


def test_root_places_the_figure_and_children_follow():
    scene = DrummerScene(_figure())
    root = M.translate((1.0, 0.0, 2.0))
    pose = ScenePose(root=root, joint_rotations={"HumanoidRoot": M.rot_y(np.pi)})
    mats = scene.segment_matrices(pose)
    p = np.array([-0.2, 0.9, 0.0, 1.0])
    # Turned half round about the root centre (x -> -x), then moved by (1, 0, 2).
    assert np.allclose((mats[1] @ p)[:3], [1.2, 0.9, 2.0])


def test_segment_matrices_override_fk():
    scene = DrummerScene(_figure())
    m = M.translate((0.0, 5.0, 0.0))
    mats = scene.segment_matrices(ScenePose(segment_matrices={"r_upperarm": m}))
    assert np.allclose(mats[1], m) and np.allclose(mats[0], np.eye(4))


def test_posed_arm_moves_in_the_frame(gl_ctx, kit):
    from drumtutor.core.render.view import KitView

    v = KitView(160, 90, ctx=gl_ctx)
    v.set_kit(kit)
    v.set_drummer(_figure())
    cam = v.preset("left")
    down = v.render(cam, ScenePose())
    up = v.render(cam, ScenePose(joint_rotations={"r_shoulder": M.rot_x(np.pi)}))
    v.release()
    diff = np.abs(down.astype(int) - up.astype(int)).sum(axis=2) > 30
    assert diff.sum() > 30


def test_rest_pose_sits_on_the_throne(kit):
    fig = _figure()
    pose = seated_rest_pose(fig, kit)
    scene = DrummerScene(fig)
    root_world = scene.joint_world(pose)[0] @ np.r_[fig.root.center, 1.0]
    assert root_world[1] == pytest.approx(kit.throne_height + 0.09 + 0.9 - 0.9, abs=0.3)


def test_real_humanoid_file_draws(gl_ctx, kit):
    from pathlib import Path

    path = Path(__file__).resolve().parents[2].parent / "shared" / "testdata" / "hanim" \
        / "dork-proto.wrl"
    if not path.exists():
        pytest.skip("../shared/testdata is absent")
    from drumtutor.core.hanim.loader import load_humanoid
    from drumtutor.core.render.view import KitView

    fig = load_humanoid(path)
    v = KitView(160, 90, ctx=gl_ctx)
    v.set_kit(kit)
    v.set_drummer(fig)
    pose = seated_rest_pose(fig, kit)
    with_fig = v.render(v.preset("left", pose), pose)
    pose.show_drummer = False
    without = v.render(v.preset("left", ScenePose(show_drummer=True)), pose)
    v.release()
    assert (np.abs(with_fig.astype(int) - without.astype(int)).sum(axis=2) > 30).mean() > 0.02


def test_default_drummer_framed_with_hands_and_drums(gl_ctx, kit):
    from drumtutor.core.render.camera import PRESETS
    from drumtutor.core.render.loading import load_drummer
    from drumtutor.core.render.view import KitView

    fig = load_drummer()
    if fig is None:
        pytest.skip("no default drummer yet")
    pose = seated_rest_pose(fig, kit)
    assert set(pose.stick_tips) == {"left", "right"}
    # At rest both tips hover just over the snare head.
    snare = kit.hitpoint_world("snare/head")
    for tip in pose.stick_tips.values():
        assert np.linalg.norm(tip - snare) < 0.12 and tip[1] > snare[1]
    v = KitView(160, 90, ctx=gl_ctx)
    v.set_kit(kit)
    v.set_drummer(fig)
    for name in PRESETS:
        cam = v.preset(name, pose)
        pts = list(pose.stick_tips.values()) + [
            kit.world_matrix(p)[:3, 3] for p in kit.parts() if p.spec.family == "drum"]
        xy = cam.project(pts, 160, 90)
        assert np.all((xy >= 0) & (xy < [160, 90])), name
    v.release()


def test_stick_tip_of_the_pose_is_where_the_stick_is_drawn(gl_ctx, kit):
    """The pose's stick tips, projected, land on drawn stick pixels (wood, not drum)."""
    from drumtutor.core.render.loading import load_drummer
    from drumtutor.core.render.rest_pose import stick_tips
    from drumtutor.core.render.view import KitView

    fig = load_drummer()
    if fig is None:
        pytest.skip("no default drummer yet")
    pose = seated_rest_pose(fig, kit)
    # Sample 3 cm up the stick from the tip (the tip itself is a single pixel's end).
    scene = DrummerScene(fig)
    jw = scene.joint_world(pose)
    w, h = 320, 180
    v = KitView(w, h, ctx=gl_ctx)
    v.set_kit(kit)
    v.set_drummer(fig)
    cam = v.preset("drummer", pose)
    frame = v.render(cam, pose)
    v.release()
    assert stick_tips(fig, pose).keys() == pose.stick_tips.keys()
    for side in ("l", "r"):
        tip, butt = fig.site(f"{side}_stick_tip"), fig.site(f"{side}_stick_butt")
        m = jw[scene.joint_names.index(tip.joint.name if tip.joint else tip.segment.joint.name)]
        a = (m @ np.r_[tip.position, 1.0])[:3]
        b = (m @ np.r_[butt.position, 1.0])[:3]
        assert np.allclose(a, pose.stick_tips["left" if side == "l" else "right"])
        p = a + 0.03 * (b - a) / np.linalg.norm(b - a)
        x, y = cam.project([p], w, h)[0]
        patch = frame[int(y) - 1:int(y) + 2, int(x) - 1:int(x) + 2].reshape(-1, 3).astype(int)
        # Wood: clearly warm (red > blue by a margin) and not the white drum head below.
        assert any(r - bl > 50 and g > bl for r, g, bl in patch), (side, patch)
