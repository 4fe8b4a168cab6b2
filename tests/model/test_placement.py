"""A new part lands where it fits: a third and a fourth rack tom on the default kit, clear
of every other part (by the catalog's shapes and by the collision shapes of
drumtutor/core/motion/collide.py), within the drummer's reach, and played in a fill."""
from __future__ import annotations

import numpy as np
import pytest

from drumtutor.core.edit.document import AddPart, Document
from drumtutor.core.kit import ops, placement
from drumtutor.core.kit.files import load_kit, save_kit
from drumtutor.core.song.model import Block, Meter, Note, Song
from tests.conftest import ROOT

DEFAULT = ROOT / "kits" / "default.toml"


def four_toms():
    """The default kit with a 12" tom in a snare-basket stand and one on a clamp on the
    ride's stand, both added as a user adds them (each placed by the search)."""
    kit = load_kit(DEFAULT)
    stand = ops.add_part(kit, "root", "snare-stand", place=True)
    tom3 = ops.add_part(kit, stand.id, "rack-tom", place=True)
    clamp = ops.add_part(kit, "cymbalstand1", "tom-clamp", place=True)
    tom4 = ops.add_part(kit, clamp.id, "rack-tom", place=True)
    return kit, [tom3.id, tom4.id], [stand.id, clamp.id]


@pytest.fixture(scope="module")
def kit4():
    return four_toms()


def _collide_solids(kit, part_id):
    """drumtutor.core.motion.collide's shapes of a part, as placement solids (capsules as tubes)."""
    from drumtutor.core.motion.collide import CYLINDER, kit_shapes

    out = []
    for s in kit_shapes(kit):
        if s.part != part_id:
            continue
        if s.kind == CYLINDER:
            out.append(placement.Solid(s.part, s.a, s.b, s.radius, s.half))
        else:
            out.append(placement._tube(s.part, s.a, s.b, s.radius))
    return out


def test_third_and_fourth_rack_tom_overlap_nothing(kit4):
    kit, toms, carriers = kit4
    assert [kit.part(t).role for t in toms] == ["rack-tom", "rack-tom"]
    # The catalog's shapes: nothing new comes near anything (the default kit's own tight
    # spots -- tom1 over the snare's far rim -- are not ours to judge).
    new = set(toms) | set(carriers)
    assert [o for o in placement.overlaps(kit, 0.0) if new & {o[0], o[1]}] == []
    # The collision model the motion checks use: every shape of the new toms is clear of
    # every shape of every other part but its own carrier.
    from drumtutor.core.motion.collide import kit_shapes

    others = {s.part for s in kit_shapes(kit)} - new - {"_throne"}
    for tom in toms:
        mine = _collide_solids(kit, tom)
        assert mine
        for other in others:
            for a in mine:
                for b in _collide_solids(kit, other):
                    assert placement.gap(a, b) > 0.0, (tom, other)
    # Beside the others: about as high as tom1 and tom2, not on the floor.
    heads = [kit.hitpoint_world(f"{t}/head")[1] for t in ("tom1", "tom2", *toms)]
    assert max(heads) - min(heads) < 0.2


def test_the_drummer_reaches_the_new_toms(kit4):
    from drumtutor.core.motion.plan import reach_table

    kit, toms, _ = kit4
    table = reach_table(kit)
    for tom in toms:
        assert table[("RH", f"{tom}/head")] or table[("LH", f"{tom}/head")], tom
        assert placement.reachable(kit, f"{tom}/head")


def test_nothing_fits_is_a_clear_refusal_and_leaves_the_kit_as_it_was(kit4):
    import copy

    kit = copy.deepcopy(kit4[0])
    ids = kit.ids()
    # Both clamps are taken on the ride's stand: a second clamp is refused by the catalog;
    # a 14" tom on a clamp on the crash's boom stand finds no place clear and in reach.
    with pytest.raises(ops.KitEditError, match="already holds 1"):
        ops.add_part(kit, "cymbalstand1", "tom-clamp", place=True)
    clamp = ops.add_part(kit, "boomstand1", "tom-clamp", place=True)
    with pytest.raises(ops.KitEditError) as exc:
        ops.add_part(kit, clamp.id, "rack-tom", size=(14, 11), place=True)
    msg = str(exc.value)
    assert msg.startswith("no room for tom") and "move limits" in msg and "\n" not in msg
    assert kit.ids() == ids | {clamp.id}  # the tom is not there


def test_add_part_command_places_and_undo_restores(tmp_path):
    kit = load_kit(DEFAULT)
    doc = Document(kit, Song())
    doc.apply(AddPart("root", "snare-stand"))
    stand = next(p for p in doc.kit.root.children if p.id == "snarestand2")
    doc.apply(AddPart(stand.id, "rack-tom"))
    tom = doc.kit.part("tom3")
    moved = doc.kit.part(stand.id).position
    assert np.linalg.norm(moved) > 0.1  # the stand went where the tom fits
    assert [o for o in placement.overlaps(doc.kit, 0.0) if "tom3" in o[:2]] == []
    assert tom.hitpoints and placement.reachable(doc.kit, "tom3/head")
    doc.undo()
    assert doc.kit.find("tom3") is None and doc.kit.part(stand.id).position != moved
    doc.undo()
    assert doc.kit.find(stand.id) is None
    # Saved and loaded back the same place (positions within the move limits).
    doc.redo()
    doc.redo()
    out = tmp_path / "k.toml"
    save_kit(doc.kit, out, source_dir=ROOT / "kits" / "default-sounds")
    back = load_kit(out)
    assert np.allclose(back.world_matrix("tom3"), doc.kit.world_matrix("tom3"))


def fill_song() -> tuple[dict, dict]:
    """A groove bar and the kicks of the fill bar."""
    groove = {("kick/pedal", 0): Note(110), ("kick/pedal", 16): Note(105),
              ("snare/head", 8): Note(110), ("snare/head", 24): Note(110),
              **{("hihat/bow", s): Note(90) for s in range(0, 32, 4)}}
    fill = {("kick/pedal", 0): Note(110), ("kick/pedal", 16): Note(110)}
    return groove, fill


@pytest.mark.slow
def test_check_motion_on_a_fill_over_the_new_toms(kit4, tmp_path):
    from drumtutor.core.motion.check import check_performance
    from drumtutor.core.motion.performance import Performance

    kit, toms, _ = kit4
    groove, fill = fill_song()
    # Left to right, as the toms stand (by their x: the drummer's left is +x).
    order = sorted(["tom1", "tom2", *toms, "floortom1"],
                   key=lambda t: -kit.hitpoint_world(f"{t}/head")[0])
    for i, step in enumerate(range(0, 32, 2)):
        fill[(f"{order[i * len(order) // 16]}/head", step)] = Note(105)
    end = {("kick/pedal", 0): Note(110), ("crash1/edge", 0): Note(120)}
    song = Song(title="Five toms", tempo=100.0, meter=Meter(4, 4),
                blocks=[Block(32, notes=groove), Block(32, notes=fill), Block(32, notes=end)])
    perf = Performance.build(kit, song, song.tempo)
    checks, summary = check_performance(perf)
    assert summary["unreachable"] == 0
    played = {c.hitpoint for c in checks}
    assert {f"{t}/head" for t in toms} <= played
    # No collision deeper than 5 mm with the new toms or their stands. (The arms' paths
    # between far-apart drums still graze the old toms and the hi-hat: that is the arm
    # planner's, measured and reported, not the placement's.)
    ours = (*toms, *kit4[2])
    deep = [(c["pair"], c["max_mm"]) for c in summary["collisions"]
            if c["max_mm"] > 5.0 and any(f"~ {t}/" in c["pair"] for t in ours)]
    assert deep == []
    for c in summary["collisions"]:
        if c["max_mm"] > 5.0:
            print(f"arm path: {c['pair']} {c['max_mm']:.1f} mm at {c['time']:.2f} s")
