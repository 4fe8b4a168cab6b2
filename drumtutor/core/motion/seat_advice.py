"""What to change where the drummer's legs cannot clear the kit.

``drumtutor.core.motion.seating.fit_seat`` seats the drummer as a drummer would (further
back on the seat, the feet turned on the pedals) and never moves the user's kit. Where even
the best of those leaves a thigh or a calf inside a drum or a stand (a snare at 0.65 m
over a 55 cm throne set 12 cm nearer puts both thighs 40-50 mm into its shell), the
program must say so, and say what to change: the smallest throne move back, throne drop
or raise of the part in the way that clears the legs, each found by seating the drummer
again on a changed copy of the kit -- the same judge as the seating itself.

``advise(kit, figure)`` returns a ``SeatAdvice``: the legs' worst collision and, when it is
deeper than ``TOLERANCE``, the remedies ("move the throne 12 cm back, or lower it 4 cm,
or raise the snare 8 cm").
"""
from __future__ import annotations

import copy
from dataclasses import dataclass, field

from drumtutor.core.kit import ops
from drumtutor.core.kit.model import Kit
from drumtutor.core.motion.rig import seated_pose
from drumtutor.core.motion.seating import LegJudge, leg_obstacles

TOLERANCE = 0.005  # m: the collision depth the motion checks allow (check-motion's 5 mm)
STEP = 0.01  # m: remedies in whole centimetres, as a drummer sets a throne
MAX_BACK = 0.30  # m: further back than this the hands no longer reach the kit
MAX_LOWER = 0.12
MIN_THRONE = 0.38  # m: the lowest throne sold
MAX_RAISE = 0.20


@dataclass
class SeatAdvice:
    depth: float  # m: the legs' deepest collision with the kit, seated as well as possible
    pair: str  # e.g. "r_thigh ~ snare/shell"
    remedies: list[str] = field(default_factory=list)
    # the same remedies in the status line's few words ("throne 10 cm back")
    short: list[str] = field(default_factory=list)

    @property
    def clear(self) -> bool:
        return self.depth <= TOLERANCE

    def line(self) -> str:
        """One line for ``check`` and ``check-motion``."""
        if self.clear:
            return "seated: the legs are clear of the kit"
        what = (f"seated, the legs cannot clear the kit: {self.pair} {self.depth * 1000:.0f} mm "
                "inside")
        if not self.remedies:
            return what + "; no throne or part move up to 30 cm clears it"
        return what + "; " + ", or ".join(self.remedies)

    def status(self) -> str:
        """The app's status line: within 80 columns, so the remedy is not cut off (the
        whole ``line`` lost it at 80x24)."""
        if self.clear:
            return self.line()
        leg, _, shape = self.pair.partition(" ~ ")
        what = f"seat: {leg} {self.depth * 1000:.0f} mm in {shape}"
        return what + ("; " + ", or ".join(self.short) if self.short else
                       "; no throne or part move up to 30 cm clears it")


def advise(kit: Kit, figure) -> SeatAdvice:
    """The legs' collision on ``kit`` seated as ``figure`` sits, and what clears it."""
    depth, pair = _legs_depth(kit, figure)
    advice = SeatAdvice(depth, pair)
    if advice.clear:
        return advice
    part = pair.split(" ~ ")[-1].split("/")[0]
    back = _smallest(lambda d: _throne_moved(kit, dz=-d), MAX_BACK, figure)
    if back is not None:
        advice.remedies.append(f"move the throne {_cm(back)} back")
        advice.short.append(f"throne {_cm(back)} back")
    lower_max = min(MAX_LOWER, kit.throne_height - MIN_THRONE)
    lower = _smallest(lambda d: _throne_moved(kit, dy=-d), lower_max, figure)
    if lower is not None:
        advice.remedies.append(f"lower the throne {_cm(lower)}")
        advice.short.append(f"throne {_cm(lower)} lower")
    top = _top_part(kit, part)
    if top is not None:
        raise_ = _smallest(lambda d: _part_raised(kit, top, d), MAX_RAISE, figure)
        if raise_ is not None:
            advice.remedies.append(f"raise the {part} {_cm(raise_)}")
            advice.short.append(f"{part} {_cm(raise_)} up")
    return advice


def _cm(m: float) -> str:
    return f"{round(m * 100):d} cm"


def _legs_depth(kit: Kit, figure) -> tuple[float, str]:
    """The deepest collision (m, positive inside) of the legs with ``kit`` in the pose
    ``fit_seat`` chooses, and its pair's name."""
    sp = seated_pose(kit, figure)  # as the drummer's rig sits
    shapes = leg_obstacles(kit)
    if not shapes:
        return 0.0, ""
    return LegJudge(figure.skel, shapes).deepest(sp)


def _smallest(changed, limit: float, figure) -> float | None:
    """The smallest change (whole STEPs up to ``limit``) whose kit seats the legs clear:
    a coarse pass in 4-step strides, then the steps before the first clear one."""
    stride = 4
    coarse = list(range(stride, round(limit / STEP) + 1, stride))
    if not coarse or coarse[-1] * STEP < limit - 1e-9:
        coarse.append(round(limit / STEP))
    prev = 0
    for n in coarse:
        if n <= 0:
            continue
        if _legs_depth(changed(n * STEP), figure)[0] <= TOLERANCE:
            for k in range(prev + 1, n):
                if _legs_depth(changed(k * STEP), figure)[0] <= TOLERANCE:
                    return k * STEP
            return n * STEP
        prev = n
    return None


def _throne_moved(kit: Kit, dz: float = 0.0, dy: float = 0.0) -> Kit:
    k = copy.deepcopy(kit)
    x, y, z = k.throne_position
    k.throne_position = (x, y, z + dz)
    k.throne_height = k.throne_height + dy
    return k


def _top_part(kit: Kit, part_id: str) -> str | None:
    """The part whose height a drummer sets for ``part_id``: the part itself when it
    holds hitpoints (a snare on its stand), else None (a stand's leg is not raised)."""
    part = kit.find(part_id)
    if part is None or not part.hitpoints:
        return None
    return part.id


def _part_raised(kit: Kit, part_id: str, dy: float) -> Kit:
    k = copy.deepcopy(kit)
    ops.move_part(k, part_id, "y", dy)
    return k
