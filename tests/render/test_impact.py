"""At a stroke's time, the drawn stick tip is on the hitpoint (needs drumtutor.core.motion)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def performance():
    perf_mod = pytest.importorskip("drumtutor.core.motion.performance")
    from drumtutor.core.song.files import load_song

    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    return perf_mod.Performance.build(kit, song)


@pytest.mark.parametrize("role", ["snare", "hihat"])
def test_stick_tip_on_the_hitpoint_at_impact(performance, gl_ctx, role):
    from drumtutor.core.render.loading import load_drummer
    from drumtutor.core.render.view import KitView

    fig = load_drummer()
    if fig is None:
        pytest.skip("no default drummer")
    stroke = next(s for s in performance.strokes if s.role == role and s.limb in ("RH", "LH"))
    pose = performance.scene_pose(stroke.time)
    tip = pose.stick_tips["right" if stroke.limb == "RH" else "left"]
    kit = performance.kit
    w, h = 320, 180
    v = KitView(w, h, ctx=gl_ctx)
    v.set_kit(kit)
    v.set_drummer(fig)
    cam = v.preset("drummer", pose)
    v.render(cam, pose)
    v.release()
    target = kit.hitpoint_world(stroke.hitpoint)
    p_tip, p_hit = cam.project([tip, target], w, h)
    # Within a few pixels of the hitpoint in the picture (about 2 cm at this size).
    assert np.linalg.norm(p_tip - p_hit) < 5, (stroke, tip, target)
