"""The app with ``--drummer FILE.wrl``: the view draws that figure and the performance is
its own (Pilot)."""
from __future__ import annotations

import copy
from pathlib import Path

import pytest

from tests.tui.conftest import wait_until

ROOT = Path(__file__).resolve().parents[2]
NANCY = ROOT.parent / "shared" / "testdata" / "hanim" / "nancy_h-anim.wrl"
SIZE = (120, 36)


async def test_app_plays_with_another_figure(rock):
    if not NANCY.is_file():
        pytest.skip("nancy absent")
    from drumtutor.core.edit.document import Document
    from drumtutor.core.motion.figure import load_figure
    from drumtutor.tui.app import DrumtutorApp

    fig = load_figure(NANCY)
    kit, song = rock
    app = DrumtutorApp(Document(copy.deepcopy(kit), copy.deepcopy(song)), None, "halfblock",
                       figure=fig)
    async with app.run_test(size=SIZE) as pilot:
        view = app.view
        await wait_until(pilot, lambda: app.performance is not None and view.frames >= 1)
        assert view.error is None
        assert app.performance.rig.figure is fig
        assert app.strokes is app.performance.strokes
        # The view's kit has the throne where this figure sits; the document's is untouched.
        drawn = view.drawn_kit(app.doc.kit)
        assert drawn.throne_height == pytest.approx(fig.throne(app.doc.kit)[0])
        assert app.doc.kit.throne_height == kit.throne_height
