"""No EGL / no GL: a one-line message and the text schematic, never a crash."""
from __future__ import annotations

import pytest

from drumtutor.core.render import context
from drumtutor.core.render.context import RenderUnavailable
from drumtutor.core.render.schematic import schematic
from drumtutor.core.render.viewport import Viewport


def _no_egl():
    raise OSError("libEGL.so.1: cannot open shared object file: No such file or directory")


def test_missing_egl_raises_one_line_with_packages(monkeypatch):
    monkeypatch.setattr(context, "create_gl_context", _no_egl)
    with pytest.raises(RenderUnavailable) as info:
        context.open_context()
    msg = str(info.value)
    assert "\n" not in msg
    assert "apt-get install libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri" in msg


def test_viewport_falls_back_to_schematic(monkeypatch, kit):
    monkeypatch.setattr(context, "create_gl_context", _no_egl)
    vp = Viewport(160, 90, cols=60, rows=20)
    assert not vp.available and "libegl1" in vp.message
    vp.set_kit(kit)
    from drumtutor.core.motion.pose import ScenePose

    tips = {"left": kit.hitpoint_world("snare/head"), "right": kit.hitpoint_world("ride/bow")}
    frame = vp.draw(ScenePose(stick_tips=tips))
    assert frame.image is None
    assert len(frame.text) == 20 and all(len(line) == 60 for line in frame.text)
    drawing = "\n".join(frame.text[:-1])     # the last line is the legend
    assert "kick" in drawing and "floortom1" in drawing
    assert "L" in drawing and "R" in drawing


def test_viewport_renders_images_when_gl_works(kit, gl_ctx):
    vp = Viewport(160, 90)
    assert vp.available
    vp.set_kit(kit)
    frame = vp.draw(None)
    assert frame.text is None and frame.image.shape == (90, 160, 3)


def test_schematic_places_parts_where_they_stand(kit):
    lines = schematic(kit, 80, 30)
    assert len(lines) == 30 and {len(line) for line in lines} == {80}

    def find(label):
        for row, line in enumerate(lines):
            col = line.find(label)
            if col >= 0:
                return row, col
        raise AssertionError(f"{label} not drawn:\n" + "\n".join(lines))

    hihat, floortom, throne = find("hihat"), find("floortom"), find("T")
    # The hi-hat stands on the drummer's left (+X): screen left; the floor tom on the right.
    assert hihat[1] < floortom[1]
    # The throne is nearest the drummer: the bottom of the drawing.
    assert throne[0] > hihat[0]


def test_schematic_marks_stick_tips(kit):
    tip = kit.hitpoint_world("snare/head")
    with_tip = schematic(kit, 60, 24, {"right": tip})
    assert any("R" in line for line in with_tip[:-1])
    assert not any("R" in line for line in schematic(kit, 60, 24)[:-1])
