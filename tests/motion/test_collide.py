"""The collision model (drumtutor.core.motion.collide): exact distances on hand-placed shapes, the
pairs that touch by design left out, and what it finds on the default drummer at the
default kit."""
from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.kit.files import load_kit
from drumtutor.core.motion import collide as C
from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.rig import DrummerRig
from drumtutor.core.song.files import load_song

ROOT = Path(__file__).resolve().parents[2]


@lru_cache(maxsize=1)
def default_setup():
    kit = load_kit(ROOT / "kits" / "default.toml")
    rig = DrummerRig.for_kit(kit)
    return kit, rig, C.CollisionModel.build(rig, kit)


def _cyl_sd_numpy(x, c, n, radius, half):
    d = x - c
    ax = d @ n
    radial = np.linalg.norm(d - np.outer(ax, n), axis=1)
    dr, dy = radial - radius, np.abs(ax) - half
    return np.minimum(np.maximum(dr, dy), 0.0) + np.hypot(np.maximum(dr, 0), np.maximum(dy, 0))


def test_segment_distance_matches_dense_sampling():
    rng = np.random.default_rng(3)
    for _ in range(200):
        p, q, r, s = rng.normal(size=(4, 3)) * 0.3
        u = np.linspace(0.0, 1.0, 801)
        a = p + np.outer(u, q - p)
        b = r + np.outer(u, s - r)
        brute = np.min(np.linalg.norm(a[:, None] - b[None], axis=2))
        got = C.segment_distance(*p, *q, *r, *s)
        assert brute - 2e-3 <= got <= brute + 1e-9


def test_segment_cylinder_distance_matches_dense_sampling():
    rng = np.random.default_rng(5)
    for _ in range(300):
        c = rng.normal(size=3) * 0.1
        n = rng.normal(size=3)
        n /= np.linalg.norm(n)
        radius, half = rng.uniform(0.05, 0.3), rng.uniform(0.002, 0.15)
        p, q = c + rng.normal(size=(2, 3)) * 0.3
        x = p + np.outer(np.linspace(0.0, 1.0, 4001), q - p)
        brute = _cyl_sd_numpy(x, c, n, radius, half).min()
        got = C.segment_cylinder_sd(*p, *q, *c, *n, radius, half)
        assert abs(got - brute) < 1.5e-3, (got, brute)


def _model_with(shapes):
    _, rig, _ = default_setup()
    return C.CollisionModel.from_shapes(rig, C.body_capsules(rig), shapes), rig


def test_hand_placed_shapes_give_their_known_penetrations():
    """A rod laid along the right forearm 3 cm from its axis overlaps it by the two radii
    less 3 cm; a drum whose head is 1 cm inside the forearm's capsule overlaps by 1 cm."""
    _, rig, _ = default_setup()
    model0 = C.CollisionModel.build(rig, load_kit(ROOT / "kits" / "default.toml"))
    ea, eb = model0.endpoints(rig.seated[None])
    fore = next(i for i, b in enumerate(model0.body) if b.name == "r_forearm")
    a, b = ea[0, fore], eb[0, fore]
    axis = (b - a) / np.linalg.norm(b - a)
    side = np.cross(axis, [0.0, 1.0, 0.0])
    side /= np.linalg.norm(side)
    rod = C.KitShape("test/rod", "test", C.CAPSULE, a + 0.03 * side, b + 0.03 * side, 0.02)
    # A drum lying under the forearm's middle, its head 1 cm inside the capsule.
    mid = 0.5 * (a + b)
    low = mid - np.array([0.0, C.FOREARM_RADIUS - 0.01, 0.0])
    drum = C.KitShape("test/drum", "drum", C.CYLINDER, low - np.array([0.0, 0.05, 0.0]),
                      np.array([0.0, 1.0, 0.0]), 0.05, 0.05)
    far = C.KitShape("test/far", "far", C.CAPSULE, a + 5.0, b + 5.0, 0.02)
    model, _ = _model_with([rod, drum, far])
    pen = model.penetrations(rig.seated[None])[0]
    got = {name: pen[k] for k, name in enumerate(model.pair_names)}
    assert got["r_forearm ~ test/rod"] == pytest.approx(C.FOREARM_RADIUS + 0.02 - 0.03, abs=1e-6)
    # The forearm is not horizontal: the drum's top meets it where it is lowest over it.
    assert 0.0095 < got["r_forearm ~ test/drum"] < 0.03
    assert got["r_forearm ~ test/far"] == pytest.approx(-C.CULL)


def test_a_stick_tip_resting_on_a_head_is_contact_not_collision():
    """At a snare stroke's impact the tip is on the head: without the contact exclusion the
    stick's own radius shows as a penetration; with it, nothing does."""
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    perf = Performance.build(kit, song)
    model = C.CollisionModel.build(perf.rig, kit)
    s = next(s for s in perf.strokes if s.hitpoint == "snare/head")
    side = "r" if s.limb == "RH" else "l"
    pair = model.pair_index(f"{side}_stick ~ snare/shell")
    times = np.array([s.time])
    poses = perf.angles_many(times)
    bare = model.penetrations(poses)[0, pair]
    part, trim = model.contacts(perf.strokes, times)
    held = model.penetrations(poses, part, trim)[0, pair]
    assert bare == pytest.approx(C.STICK_RADIUS + 0.003, abs=0.004)
    assert held <= 0.0


def test_pairs_that_touch_by_design_are_left_out():
    _, _, model = default_setup()
    names = set(model.pair_names)
    for left_out in ("r_hand ~ r_stick", "r_forearm ~ r_hand", "r_upperarm ~ r_forearm",
                     "pelvis ~ throne/seat", "r_thigh ~ throne/seat", "r_calf ~ kick/pedal",
                     "l_calf ~ hihatstand/pedal", "r_upperarm ~ torso_r1", "r_thigh ~ r_calf"):
        a, b = left_out.split(" ~ ")
        assert left_out not in names and f"{b} ~ {a}" not in names
    for kept in ("r_stick ~ l_stick", "l_stick ~ l_thigh", "r_stick ~ snare/shell",
                 "l_forearm ~ torso_l1", "r_stick ~ r_forearm", "r_hand ~ throne/seat",
                 "r_thigh ~ snare/shell", "r_stick ~ head"):
        a, b = kept.split(" ~ ")
        assert kept in names or f"{b} ~ {a}" in names


def test_every_kit_part_has_a_shape():
    kit, _, model = default_setup()
    assert set(model.kit_parts) == {p.id for p in kit.parts()} | {"_throne"}
    snare = next(s for s in model.kit if s.name == "snare/shell")
    assert snare.kind == C.CYLINDER
    assert snare.radius == pytest.approx(14 * 0.0254 / 2 + 0.006)
    # The snare leans 8 degrees toward the drummer: its axis is tilted as much.
    assert math.degrees(math.acos(snare.b[1])) == pytest.approx(8.0, abs=0.01)
    crash = next(s for s in model.kit if s.name == "crash1/cymbal")
    assert crash.half < 0.01  # a thin disc


def test_at_rest_the_arms_and_sticks_are_clear_of_the_kit():
    _, rig, model = default_setup()
    pen = model.penetrations(rig.seated[None])[0]
    arms = model.pairs_where(body_kinds=C.ARM_PARTS, kit_roles="*")
    assert len(arms) > 100
    worst = int(arms[np.argmax(pen[arms])])
    assert pen[worst] <= 0.0, model.pair_names[worst]


def test_at_rest_nothing_of_the_drummer_is_in_the_kit():
    _, rig, model = default_setup()
    pen = model.penetrations(rig.seated[None])[0]
    kit_pairs = np.flatnonzero(model.pair_kind == 0)
    worst = int(kit_pairs[np.argmax(pen[kit_pairs])])
    assert pen[worst] <= 0.005, f"{model.pair_names[worst]}: {pen[worst] * 1000:.0f} mm"


def test_the_thigh_under_the_snare_is_measured_as_it_is():
    """The model's figure for the thigh against the snare shell equals a dense sampling of the
    thigh's axis against the shell's cylinder, computed here from the kit and the rig."""
    kit, rig, model = default_setup()
    pen = model.penetrations(rig.seated[None])[0]
    pos, rot = rig.forward(rig.seated)
    m = kit.world_matrix("snare")
    snare = kit.part("snare")
    n = m[:3, :3] @ np.array([0.0, 1.0, 0.0])
    centre = m[:3, 3] - n * snare.depth / 2
    for side in ("r", "l"):
        cap = next(b for b in model.body if b.name == f"{side}_thigh")
        start = pos[cap.joint_a] + rot[cap.joint_a] @ cap.offset_a  # just below the hip
        knee = pos[rig.skel.index(f"{side}_knee")]
        x = start + np.outer(np.linspace(0, 1, 2001), knee - start)
        sd = _cyl_sd_numpy(x, centre, n, snare.diameter / 2 + 0.006, snare.depth / 2 + 0.003)
        expected = cap.radius - sd.min()
        got = pen[model.pair_index(f"{side}_thigh ~ snare/shell")]
        assert got == pytest.approx(expected, abs=1e-3)
        assert got < 0.0  # the seating clears the shell (issue 9 item 2; it was 8 cm in)


def _swap_sides(name: str) -> str:
    def one(part: str) -> str:
        if part[:2] in ("r_", "l_"):
            return {"r_": "l_", "l_": "r_"}[part[:2]] + part[2:]
        for a, b in (("torso_l", "torso_r"), ("torso_r", "torso_l")):
            if part.startswith(a):
                return b + part[len(a):]
        return part
    a, b = name.split(" ~ ")
    return f"{one(a)} ~ {one(b)}"


CULL_NEAR = 0.08  # m: pairs nearer than this at rest are compared


def test_the_mirrored_kit_gives_the_mirrored_figures():
    """At rest on the left-handed mirror of the kit every pair measures what its mirror
    image measures on the default kit: the model's sides are the drummer's."""
    from drumtutor.core.kit.ops import mirror_kit

    kit, rig, model = default_setup()
    lefty = mirror_kit(kit)
    rig_l = DrummerRig.for_kit(lefty)
    model_l = C.CollisionModel.build(rig_l, lefty)
    pen = model.penetrations(rig.seated[None])[0]
    pen_l = model_l.penetrations(rig_l.seated[None])[0]
    got = dict(zip(model_l.pair_names, pen_l))
    compared = 0
    for name, v in zip(model.pair_names, pen):
        if v <= -CULL_NEAR or "/leg" in name:
            continue  # well clear; tripods are drawn the same way round on either kit
        other = _swap_sides(name)
        a, b = other.split(" ~ ")
        mirrored = got.get(other, got.get(f"{b} ~ {a}"))
        assert mirrored is not None, other
        assert mirrored == pytest.approx(v, abs=0.002), (name, v, other, mirrored)
        compared += 1
    assert compared > 10
