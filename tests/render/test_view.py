"""Real frames from llvmpipe, checked pixel by pixel."""
from __future__ import annotations

import numpy as np
import pytest

from drumtutor.core.kit import ops
from drumtutor.core.motion.pose import ScenePose
from drumtutor.core.render import materials as mat
from drumtutor.core.render.camera import PRESETS
from drumtutor.core.render.meshes import translate

from .conftest import H, W, pixel

MARKER_RGB = np.array(mat.MARKER.color) * 255
FOOT_RGB = np.array(mat.MARKER_FOOT.color) * 255


def test_frame_shape_and_kit_coverage(view):
    cam = view.preset("front")
    frame = view.render(cam)
    assert frame.shape == (H, W, 3) and frame.dtype == np.uint8
    view.renderer.layers["kit"].visible = False
    empty = view.renderer.render(cam)
    changed = np.abs(frame.astype(int) - empty.astype(int)).sum(axis=2) > 30
    # The kit covers a good part of the picture, but not all of it: the room shows.
    assert 0.06 < changed.mean() < 0.8


def test_top_row_first_matches_projection(view, kit):
    """A marker projected into the upper half shows in the upper half of the array."""
    view.show_markers = True
    cam = view.preset("front")
    frame = view.render(cam)
    p = cam.project([kit.hitpoint_world("crash1/edge")], W, H)[0]
    assert p[1] < H / 2
    assert np.abs(pixel(frame, p) - MARKER_RGB).max() < 40


def test_cymbal_is_bronze(view, kit):
    cam = view.preset("top")
    frame = view.render(cam)
    m = kit.world_matrix("ride")
    r = kit.part("ride").diameter / 2
    pts = [(m @ np.array([r * 0.7 * np.cos(a), 0.0, r * 0.7 * np.sin(a), 1.0]))[:3]
           for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)]
    bronze = 0
    for xy in cam.project(pts, W, H):
        rr, g, b = (int(c) for c in pixel(frame, xy))
        if rr > g > b and rr - b > 60:
            bronze += 1
    assert bronze >= 6


def _silhouette_centroid(view, cam, part_id, pose=None):
    pose = pose or ScenePose(show_drummer=False)
    with_part = view.render(cam, pose)
    hidden = ScenePose(show_drummer=False, part_transforms={
        **pose.part_transforms, part_id: translate((0.0, -50.0, 0.0))})
    without = view.render(cam, hidden)
    mask = np.abs(with_part.astype(int) - without.astype(int)).sum(axis=2) > 30
    ys, xs = np.nonzero(mask)
    assert len(xs) > 20
    return np.array([xs.mean(), ys.mean()])


def test_part_moves_in_the_image_when_moved_in_the_kit(view, kit):
    cam = view.preset("top")
    before = _silhouette_centroid(view, cam, "floortom1")
    expected = cam.project([kit.world_matrix("floortom1")[:3, 3]], W, H)[0]
    ops.move_part(kit, "legs1", "x", -0.25)   # the stand carries the drum along
    view.set_kit(kit)
    after = _silhouette_centroid(view, cam, "floortom1")
    moved_to = cam.project([kit.world_matrix("floortom1")[:3, 3]], W, H)[0]
    # From above, the drummer's right (-X) is the picture's right: x in pixels grows,
    # by as much as the projection of the drum's centre says.
    shift, predicted = after - before, moved_to - expected
    assert shift[0] > 8
    assert np.abs(shift - predicted).max() < 3


def test_part_transform_moves_only_that_part(view):
    cam = view.preset("left")
    base = _silhouette_centroid(view, cam, "snare")
    lifted = _silhouette_centroid(view, cam, "snare",
                                  ScenePose(show_drummer=False,
                                            part_transforms={"snare": translate((0, 0.2, 0))}))
    assert lifted[1] < base[1] - 5


def test_hitpoint_markers_visible_in_kit_mode(view, kit):
    cam = view.preset("drummer")
    plain = view.render(cam)
    view.show_markers = True
    marked = view.render(cam)
    points = cam.project([kit.hitpoint_world(h) for h in kit.hitpoint_ids()], W, H)
    for hid, xy in zip(kit.hitpoint_ids(), points, strict=True):
        got = pixel(marked, xy).astype(float)
        near = min(np.abs(got - MARKER_RGB).max(), np.abs(got - FOOT_RGB).max())
        assert near < 40, f"{hid} at {xy}: {got}"
        assert min(np.abs(pixel(plain, xy) - MARKER_RGB).max(),
                   np.abs(pixel(plain, xy) - FOOT_RGB).max()) > 40


def test_selected_part_is_highlighted(view):
    cam = view.preset("front")
    plain = view.render(cam)
    view.selected = "kick"
    lit = view.render(cam)
    diff = np.abs(lit.astype(int) - plain.astype(int)).sum(axis=2) > 30
    assert diff.mean() > 0.02


def test_camera_presets_differ(view):
    frames = {name: view.render(view.preset(name)).astype(int) for name in PRESETS}
    names = list(frames)
    for i, a in enumerate(names):
        for b in names[i + 1:]:
            assert np.abs(frames[a] - frames[b]).mean() > 8, (a, b)


def test_default_framing_shows_all_drums(view, kit):
    for name in PRESETS:
        cam = view.preset(name)
        for part in kit.parts():
            if part.spec.family in ("drum", "cymbal"):
                x, y = cam.project([kit.world_matrix(part)[:3, 3]], W, H)[0]
                assert 0 <= x < W and 0 <= y < H, (name, part.id)


def test_orbit_zoom_pan_change_the_view(view):
    cam = view.preset("front")
    a = view.render(cam).astype(int)
    for move in (lambda c: c.orbit(0.4, 0.0), lambda c: c.zoom(1.5),
                 lambda c: c.pan(0.2, 0.0)):
        c = cam.copy()
        move(c)
        assert np.abs(view.render(c).astype(int) - a).mean() > 3


def test_msaa_target_renders(gl_ctx, kit):
    from drumtutor.core.render.view import KitView

    v = KitView(W, H, samples=4, ctx=gl_ctx)
    v.set_kit(kit)
    frame = v.render(v.preset("front"))
    v.release()
    assert frame.shape == (H, W, 3) and frame.std() > 10


def test_triangle_budget(view):
    assert 5_000 < view.triangle_count < 30_000


@pytest.mark.parametrize("name", ["nope", ""])
def test_unknown_camera(view, name):
    with pytest.raises(ValueError):
        view.preset(name)


def test_every_catalog_type_is_drawn(gl_ctx, kit):
    """Each part type of the catalog gets meshes, and such a kit renders."""
    from drumtutor.core.render.kit_scene import build_kit_geometry
    from drumtutor.core.render.view import KitView

    arm = ops.add_part(kit, "kick", "cymbal-arm")
    ops.add_part(kit, arm.id, "splash")
    mount = ops.add_part(kit, "kick", "cowbell-mount")
    ops.add_part(kit, mount.id, "cowbell")
    ops.add_part(kit, "kick", "double-pedal")
    stand = ops.add_part(kit, "root", "cymbal-stand")
    ops.add_part(kit, stand.id, "china")
    clamp = ops.add_part(kit, stand.id, "tom-clamp")  # a tom clamp beside the cymbal
    ops.add_part(kit, clamp.id, "rack-tom")
    single = ops.add_part(kit, "kick", "tom-holder-single")
    ops.add_part(kit, single.id, "rack-tom")
    assert {p.type for p in kit.parts()} == set(kit.catalog.types)
    geo = build_kit_geometry(kit)
    for part in kit.parts():
        assert sum(m.triangle_count for m, _ in geo.pieces[part.id]) > 0, part.type
    v = KitView(W, H, ctx=gl_ctx)
    v.set_kit(kit)
    assert v.render(v.preset("front")).std() > 10
    v.release()


def test_mirrored_and_empty_kits_render(gl_ctx, kit):
    from drumtutor.core.kit.model import Kit
    from drumtutor.core.render.view import KitView

    v = KitView(W, H, ctx=gl_ctx)
    v.set_kit(ops.mirror_kit(kit))
    a = v.render(v.preset("top"))
    v.set_kit(kit)
    b = v.render(v.preset("top"))
    # Mirrored in X: the left-handed kit looks like the picture flipped left-right.
    assert np.abs(a.astype(int) - b[:, ::-1].astype(int)).mean() < \
        np.abs(a.astype(int) - b.astype(int)).mean()
    v.set_kit(Kit())
    assert v.render(v.preset("drummer")).shape == (H, W, 3)
    v.release()
