"""Seeded kits for the motion gate (material the motion was not tuned to): the default kit set up the way many
drummers set theirs up -- snare, throne, hi-hat and ride heights and distances, one or two
crashes on either side, one to three rack toms, one or two floor toms, now and then a
splash, a china or a cowbell, a left-handed mirror -- every change made through the kit
model's own operations (``drumtutor.core.kit.ops``: clamped to each part's move limits), so
each kit is one a user could have built in the editor.

A kit is kept only when it passes what ``drumtutor check`` and the editor ask of a kit: it
reads back from its own TOML (``kit_to_toml`` -> ``parse_kit``) without a problem, no two
parts overlap (``placement.overlaps``) and every stick hitpoint is within the seated
drummer's reach (``placement.reachable``). What the drummer's *body* meets (a thigh in a
low snare) is not filtered: that is what the gate is there to show. A draw that fails is
drawn again from the next sub-seed; ``GateKit.attempts`` says how many it took.
"""
from __future__ import annotations

import copy
import math
import random
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache

from drumtutor.core.base import paths
from drumtutor.core.base.errors import Problems
from drumtutor.core.kit import ops, placement
from drumtutor.core.kit.catalog import STICK_KINDS
from drumtutor.core.kit.files import kit_to_toml, load_kit, parse_kit
from drumtutor.core.kit.model import Kit

SNARE_HEAD_Y = (0.55, 0.80)  # m, the snare head's centre above the floor
THRONE_HEIGHT = (0.45, 0.65)  # m
THRONE_Z = (-0.24, 0.0)  # m, the throne's centre (default -0.12): nearer and further
HIHAT_Y = (0.70, 1.05)  # m, asked; the stand's range gives 0.73..1.03 (see hihat_height)
RIDE_PLACES = ("near", "far", "high", "low")
CRASH_LAYOUTS = (("left",), ("right",), ("left", "right"), ("left", "left"),
                 ("right", "right"))
# The ride stand (x, z) and the ride's lift (y) for each place; with a third rack tom.
RIDE = {"near": (-0.48, 0.58, 0.0), "far": (-0.66, 0.70, 0.05), "high": (-0.56, 0.58, 0.22),
        "low": (-0.60, 0.56, -0.10)}
RIDE_BESIDE_TOM = {"near": (-0.62, 0.44, 0.0), "far": (-0.68, 0.54, 0.05),
                   "high": (-0.64, 0.50, 0.20), "low": (-0.64, 0.48, -0.10)}
LEFTY_SHARE = 0.25
EXTRA_SHARE = 0.2  # each of splash, china, cowbell
MAX_ATTEMPTS = 40
OVERLAP_SLACK = 0.010  # m


class KitGenerationError(RuntimeError):
    """No acceptable kit in MAX_ATTEMPTS draws (never seen; raised rather than looping)."""


@dataclass
class GateKit:
    kit: Kit
    seed: int
    attempts: int
    # What was drawn (for the reader and the coverage tests).
    snare_head_y: float = 0.0
    throne_height: float = 0.0
    throne_z: float = 0.0
    hihat_y: float = 0.0
    ride: str = ""
    crashes: tuple[str, ...] = ()
    rack_toms: int = 0
    floor_toms: int = 0
    extras: tuple[str, ...] = ()
    lefty: bool = False
    notes: list[str] = field(default_factory=list)

    def describe(self) -> str:
        return (f"kit seed {self.seed}: snare {self.snare_head_y:.3f} m, throne "
                f"{self.throne_height:.3f} m at z {self.throne_z:+.3f}, hi-hat "
                f"{self.hihat_y:.3f} m, ride {self.ride}, crashes {'+'.join(self.crashes)}, "
                f"{self.rack_toms} rack / {self.floor_toms} floor toms"
                + (f", {', '.join(self.extras)}" if self.extras else "")
                + (", left-handed (mirrored: the sides above swap)" if self.lefty else ""))


@lru_cache(maxsize=1)
def _default() -> Kit:
    return load_kit(paths.DEFAULT_KIT)


def default_kit() -> Kit:
    """A fresh copy of the shipped default kit (its path kept: its sounds are there)."""
    return copy.deepcopy(_default())


def _head_y(kit: Kit, hid: str) -> float:
    return float(kit.hitpoint_world(hid)[1])


def _raise_to(kit: Kit, part_id: str, hid: str, target: float) -> float:
    """Moves ``part_id`` up or down (within its range) so ``hid`` is at ``target`` m."""
    ops.move_part(kit, part_id, "y", target - _head_y(kit, hid))
    return _head_y(kit, hid)


def _stand_at(kit: Kit, stand_type: str, x: float, z: float, turn_deg: float = 0.0) -> str:
    stand = ops.add_part(kit, "root", stand_type)
    ops.set_position(kit, stand.id, "x", x)
    ops.set_position(kit, stand.id, "z", z)
    ops.set_rotation(kit, stand.id, "y", math.radians(turn_deg))
    return stand.id


def _add_crash(kit: Kit, rng: random.Random, side: str, n: int) -> None:
    """A crash on a boom stand on the drummer's ``side`` (+X is the left); a second one on
    a side goes further out. The boom holds the cymbal 30 cm in front of its base (toward
    the drummer), so a crash on the right stands behind the kick and reaches over it."""
    sx = 1.0 if side == "left" else -1.0
    if side == "left":
        x, z = rng.uniform(0.34, 0.44) + 0.26 * n, rng.uniform(0.82, 0.92) - 0.10 * n
    else:
        x, z = -rng.uniform(0.44, 0.50) - 0.28 * n, rng.uniform(0.95, 1.04) - 0.12 * n
    # turned a little toward the seat (+ about Y brings a left boom in, - a right one)
    stand = _stand_at(kit, "cymbal-boom-stand", x, z, sx * rng.uniform(0.0, 20.0))
    crash = ops.add_part(kit, stand, "crash", size=(rng.choice((16, 17, 18, 19)), 0))
    ops.set_position(kit, crash.id, "y", rng.uniform(-0.10, 0.15))
    ops.set_rotation(kit, crash.id, "z", math.radians(sx * rng.uniform(5.0, 15.0)))


def _draw(seed: int, sub: int) -> GateKit:
    rng = random.Random(f"drumtutor-gate-kit:{seed}:{sub}")
    kit = default_kit()
    g = GateKit(kit, seed, sub + 1)
    # Sizes first: the drums' heights are set after, on the drums as sized.
    ops.change_body(kit, "snare", size=rng.choice(kit.part("snare").spec.sizes))
    # Throne: height and distance from the kit.
    kit.throne_height = round(rng.uniform(*THRONE_HEIGHT), 3)
    kit.throne_position = (0.0, 0.0, round(rng.uniform(*THRONE_Z), 3))
    # Snare: height, a little left/right and nearer/further, tilt.
    ops.move_part(kit, "snarestand", "x", rng.uniform(-0.04, 0.04))
    ops.move_part(kit, "snarestand", "z", rng.uniform(-0.06, 0.04))
    ops.set_rotation(kit, "snare", "x", math.radians(rng.uniform(-12.0, 0.0)))
    g.snare_head_y = _raise_to(kit, "snare", "snare/head", rng.uniform(*SNARE_HEAD_Y))
    # Hi-hat height (the stand's range bounds it).
    g.hihat_y = _raise_to(kit, "hihat", "hihat/bow", rng.uniform(*HIHAT_Y))
    ops.move_part(kit, "hihatstand", "x", rng.uniform(-0.04, 0.06))
    ops.move_part(kit, "hihatstand", "z", rng.uniform(-0.06, 0.06))
    # Crashes: the default's (on the left) goes; the layout's are placed afresh.
    ops.remove_part(kit, "boomstand1")
    g.crashes = rng.choice(CRASH_LAYOUTS)
    seen: dict[str, int] = {}
    for side in g.crashes:
        _add_crash(kit, rng, side, seen.get(side, 0))
        seen[side] = seen.get(side, 0) + 1
    # Rack toms: one to three.
    g.rack_toms = rng.choice((1, 2, 3))
    if g.rack_toms == 1:
        ops.remove_part(kit, rng.choice(("tom1", "tom2")))
    for tom in ("tom1", "tom2"):
        if kit.find(tom) is not None:
            ops.rotate_part(kit, tom, "x", math.radians(rng.uniform(-8.0, 8.0)))
            ops.move_part(kit, tom, "y", rng.uniform(-0.04, 0.06))
    if g.rack_toms == 3:  # a third on a stand of its own, right of the others, over the floor tom
        stand = _stand_at(kit, "snare-stand", rng.uniform(-0.52, -0.48), rng.uniform(0.58, 0.62),
                          -30.0)
        tom = ops.add_part(kit, stand, "rack-tom", size=(10, 8))
        ops.set_rotation(kit, tom.id, "x", math.radians(-20.0))
        ops.set_position(kit, tom.id, "y", rng.uniform(0.06, 0.12))
    # Ride: near, far, high or low (further out where a third tom stands in its place).
    g.ride = rng.choice(RIDE_PLACES)
    places = RIDE_BESIDE_TOM if g.rack_toms == 3 else RIDE
    rx, rz, dy = places[g.ride]
    ops.set_position(kit, "cymbalstand1", "x", rx + rng.uniform(-0.03, 0.03))
    ops.set_position(kit, "cymbalstand1", "z", rz + rng.uniform(-0.03, 0.03))
    ops.set_position(kit, "ride", "y", dy + rng.uniform(-0.03, 0.03))
    ops.change_body(kit, "ride", size=rng.choice(kit.part("ride").spec.sizes))
    # Floor toms: one or two.
    ops.change_body(kit, "floortom1", size=rng.choice(((14, 14), (16, 16), (18, 16))))
    ops.move_part(kit, "legs1", "x", rng.uniform(-0.06, 0.04))
    ops.move_part(kit, "legs1", "z", rng.uniform(-0.06, 0.06))
    ops.move_part(kit, "floortom1", "y", rng.uniform(-0.08, 0.08))
    g.floor_toms = rng.choice((1, 2))
    if g.floor_toms == 2:  # the first comes nearer the snare, the second goes behind it
        ops.move_part(kit, "legs1", "z", 0.06)
        legs = _stand_at(kit, "floortom-legs", rng.uniform(-0.72, -0.66), rng.uniform(0.0, 0.08))
        ft = ops.add_part(kit, legs, "floor-tom", size=(16, 16))
        ops.set_position(kit, ft.id, "y", rng.uniform(-0.06, 0.06))
    # Now and then a splash (on an arm on the kick), a china (its own stand, far right),
    # a cowbell (on the kick).
    extras = []
    if rng.random() < EXTRA_SHARE:
        arm = ops.add_part(kit, "kick", "cymbal-arm")
        ops.add_part(kit, arm.id, "splash")
        extras.append("splash")
    if rng.random() < EXTRA_SHARE:
        stand = _stand_at(kit, "cymbal-stand", rng.uniform(-0.80, -0.70), rng.uniform(0.30, 0.45))
        china = ops.add_part(kit, stand, "china")
        ops.set_position(kit, china.id, "y", rng.uniform(-0.05, 0.10))
        extras.append("china")
    if rng.random() < EXTRA_SHARE:
        mount = ops.add_part(kit, "cymbalstand1", "cowbell-mount")
        ops.add_part(kit, mount.id, "cowbell")
        extras.append("cowbell")
    g.extras = tuple(extras)
    g.snare_head_y = _head_y(kit, "snare/head")
    g.hihat_y = _head_y(kit, "hihat/bow")
    g.lefty = rng.random() < LEFTY_SHARE
    if g.lefty:
        kit = ops.mirror_kit(kit)  # what `drumtutor mirror` writes
        kit.path = _default().path  # the sounds are the default kit's
        g.kit = kit
    g.throne_height = kit.throne_height
    g.throne_z = kit.throne_position[2]
    kit.name = f"gate-kit-{seed}"
    kit.info = g.describe()
    return g


def problems(kit: Kit) -> list[str]:
    """Why ``kit`` is not one the gate plays on: its TOML does not read back, parts
    overlap, a stick hitpoint is out of reach. Empty when it is fine."""
    out = []
    found = Problems("<generated kit>")
    back = parse_kit(tomllib.loads(kit_to_toml(kit)), found)
    out += [str(p) for p in found.items]
    if not found.items and kit_to_toml(back) != kit_to_toml(kit):
        out.append("the kit does not read back as written")
    # The kit model's solids are coarse: the default kit's own toms touch each other and
    # the snare (by 6 and 52 mm). A pair may overlap as much as it does there, plus
    # OVERLAP_SLACK; any other pair not at all.
    base = _default_overlaps()
    out += [f"{a} overlaps {b} by {-gap * 1000:.0f} mm" for a, b, gap in placement.overlaps(kit)
            if -gap > base.get(frozenset((a, b)), 0.0) + OVERLAP_SLACK]
    out += [f"{r.id} is out of reach" for r in kit.hitpoints()
            if r.hitpoint.kind in STICK_KINDS and not placement.reachable(kit, r.id)]
    return out


@lru_cache(maxsize=1)
def _default_overlaps() -> dict[frozenset, float]:
    return {frozenset((a, b)): -gap for a, b, gap in placement.overlaps(_default())}


def generate_kit(seed: int) -> GateKit:
    """The kit of ``seed``: the same kit for the same seed, on any machine."""
    for sub in range(MAX_ATTEMPTS):
        try:
            g = _draw(seed, sub)
        except ops.KitEditError:
            continue  # a draw the kit model refuses (a part where none may go): draw again
        if not problems(g.kit):
            return g
    raise KitGenerationError(f"no acceptable kit for seed {seed} in {MAX_ATTEMPTS} draws")
