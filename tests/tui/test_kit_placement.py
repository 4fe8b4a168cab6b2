"""Issue 11: a third rack tom added in the kit editor lands beside the other two, not
inside them; one that cannot fit anywhere is refused with the reason."""
from __future__ import annotations

from drumtutor.core.kit import placement
from drumtutor.core.kit.model import ROOT_ID
from tests.tui.conftest import SIZE, make_app
from tests.tui.test_kit_editor import _add_child


async def test_a_third_rack_tom_lands_beside_the_others(rock):
    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        old = app.doc.kit.ids()
        await _add_child(pilot, app, ROOT_ID, "snare-stand")
        (stand,) = app.doc.kit.ids() - old
        await _add_child(pilot, app, stand, "rack-tom")
        kit = app.doc.kit
        (tom,) = kit.ids() - old - {stand}
        assert kit.part(tom).role == "rack-tom" and "added " + tom in app.message
        assert [o for o in placement.overlaps(kit, 0.0) if tom in o[:2] or stand in o[:2]] == []
        assert placement.reachable(kit, f"{tom}/head")
        # Beside tom1 and tom2: at their height, not inside them or on the floor.
        heights = [kit.hitpoint_world(f"{t}/head")[1] for t in ("tom1", "tom2", tom)]
        assert max(heights) - min(heights) < 0.2
        # The fourth on a clamp on the ride's stand; a fifth on a clamp on the crash's
        # boom stand has no room: refused in one line, the kit as it was.
        await _add_child(pilot, app, "cymbalstand1", "tom-clamp")
        (clamp,) = app.doc.kit.ids() - old - {stand, tom}
        await _add_child(pilot, app, clamp, "rack-tom")
        kit = app.doc.kit
        (tom4,) = kit.ids() - old - {stand, tom, clamp}
        assert [o for o in placement.overlaps(kit, 0.0) if tom4 in o[:2]] == []
        await _add_child(pilot, app, "boomstand1", "tom-clamp")
        (clamp2,) = app.doc.kit.ids() - old - {stand, tom, clamp, tom4}
        await _add_child(pilot, app, clamp2, "rack-tom")
        assert app.doc.kit.ids() == old | {stand, tom, clamp, tom4, clamp2}
        assert app.message.startswith("no room for tom5 within its move limits")
        reason = app.message.rsplit("): ", 1)[1]  # what kept the best place from fitting
        assert (reason.endswith(" is in the way")
                or reason.startswith("it would stand in the sticks' way to ")
                or reason in ("its hitpoints are out of reach of the seat",
                              "the sticks cannot get at it past the parts around it")), reason
        assert app.query_one("#status").has_class("error")
