"""The planned strokes of a song: the timeline's strokes with each one's limb chosen by the
hand planner. The one entry point ``timeline``, ``check-motion``, the app's sticking row
and the drummer's performance all call, so they cannot disagree about who plays what.

Two rules make the sticking something a student can practise (decision 0008):

* **Planned at the song's own tempo** (or at ``PLAN_TEMPO_FLOOR`` for slower songs) and
  kept when the song is played slower: slowing down to practise never changes the
  sticking. Faster than that, the same plan is kept except where it becomes unplayable.
* **Reach-aware everywhere**: which hand can reach which hitpoint comes from the drummer's
  own IK at this kit (``reach_table``), cached per kit geometry, so the text timeline and
  the app's sticking row give the hands the 3D drummer plays with.
"""
from __future__ import annotations

import threading
from collections import OrderedDict
from dataclasses import replace

import numpy as np

from drumtutor.core.kit.model import Kit
from drumtutor.core.motion.planner import DEFAULT_PLANNER, plan
from drumtutor.core.song.model import Song
from drumtutor.core.timeline.strokes import Stroke, strokes
from drumtutor.core.timeline.strokes import bar_seconds as _longest_bar

# Below this tempo a song is planned as if at this one: the planner's comfort limits are in
# seconds, and a 16th-note fill at 40 BPM is still a fill (singles), not four slow strokes
# per hand. 60 BPM is where the demo fills are planned as a drummer plays them.
PLAN_TEMPO_FLOOR = 60.0
AUTO = "auto"  # ``reach=AUTO``: the drummer's reach at this kit, from the cache

_REACH_CACHE: OrderedDict = OrderedDict()
_REACH_LOCK = threading.Lock()
_REACH_CACHE_SIZE = 8


def plan_tempo(song: Song) -> float:
    """The tempo the song's sticking is planned at."""
    return max(float(song.tempo), PLAN_TEMPO_FLOOR)


def bar_seconds(song: Song, tempo: float) -> float:
    """The planner's "a bar" (idle this long, a hand goes back to rest): the song's longest
    bar at ``tempo``, each block by its own meter and tempo (the timeline's)."""
    return _longest_bar(song, tempo)


def stroke_key(s: Stroke) -> tuple:
    """A stroke's identity across tempos (its time changes, its place in the song does not)."""
    return (s.tick, s.hitpoint, getattr(s, "grace", 0))


def planned_strokes(kit: Kit, song: Song, tempo: float | None = None, block: int | None = None,
                    loops: int = 1, planner: str | None = None,
                    reach: dict[tuple[str, str], bool] | str | None = AUTO,
                    figure=None) -> list[Stroke]:
    """``strokes`` at ``tempo`` with each one's limb chosen by the hand planner (the song's
    own planner, or ``planner`` when given, or the default).

    The sticking is the one planned at ``plan_tempo(song)``; played slower it is the same,
    played faster only what that tempo makes unplayable changes. ``reach``: a table
    (hand, hitpoint) -> reachable, ``AUTO`` (the drummer at this kit, cached: ``figure``,
    drumtutor.core.motion.figure, or the default one) or None (no reach limits: only for tests of
    the planner alone)."""
    tempo = float(tempo or song.tempo)
    name = planner or song.planner or DEFAULT_PLANNER
    if isinstance(reach, str):
        if reach != AUTO:
            raise ValueError(f"reach must be a table, {AUTO!r} or None, not {reach!r}")
        # The thesis planner does not look at reach: no drummer to seat for it.
        reach = None if name == "thesis" else reach_table(kit, figure)
    base = plan_tempo(song)
    ss = strokes(kit, song, tempo, block, loops)
    if abs(tempo - base) < 1e-9:
        return plan(kit, ss, name, bar_seconds=bar_seconds(song, tempo), reach=reach)
    ref = plan(kit, strokes(kit, song, base, block, loops), name,
               bar_seconds=bar_seconds(song, base), reach=reach)
    limbs = {stroke_key(s): s.limb for s in ref}
    if tempo < base:
        # Slower is always playable with the same hands: every interval only grows.
        return [replace(s, limb=limbs.get(stroke_key(s))) for s in ss]
    prefer = {i: limbs[stroke_key(s)] for i, s in enumerate(ss)
              if limbs.get(stroke_key(s)) is not None}
    return plan(kit, ss, name, bar_seconds=bar_seconds(song, tempo), reach=reach,
                prefer=prefer)


# ---- reach --------------------------------------------------------------------------------


def kit_geometry_key(kit: Kit) -> tuple:
    """Everything the drummer's reach at a kit depends on (where the throne, every part and
    every hitpoint are; what each part is), and nothing it does not (names of sounds,
    priorities): equal keys, equal reach."""
    m = kit.world_matrices()
    parts = tuple((p.id, p.type, p.size, tuple(np.round(m[p.id], 4).ravel()))
                  for p in kit.parts())
    hits = tuple((r.id, r.hitpoint.kind, r.hitpoint.anchor, tuple(np.round(r.hitpoint.position, 4)))
                 for r in kit.hitpoints())
    return (tuple(np.round(kit.throne_position, 4)), round(kit.throne_height, 4), parts, hits)


def reach_table(kit: Kit, figure=None, planner=None) -> dict[tuple[str, str], bool]:
    """(hand, hitpoint) -> whether the drummer (``figure``, drumtutor.core.motion.figure; None: the
    default one) seated at ``kit`` reaches it, from its IK impact poses
    (``ArmPlanner.reach``, as the performance plans). Costs a drummer set-up and ~40 IK
    solves for a kit geometry not seen before (a few tenths of a second), nothing after.
    ``planner``: an ``ArmPlanner`` of this figure seated at this kit, to solve with when
    the table is not cached (its impacts are then kept for its own later use)."""
    # The figure is kept in the cached value, so its id is not reused while cached.
    key = (None if figure is None else id(figure), kit_geometry_key(kit))
    with _REACH_LOCK:
        if key in _REACH_CACHE:
            _REACH_CACHE.move_to_end(key)
            return _REACH_CACHE[key][1]
    def compute():
        if planner is not None:
            return planner.reach()
        from drumtutor.core.motion.arms import ArmPlanner  # the IK: only when a plan needs it
        from drumtutor.core.motion.rig import DrummerRig

        return ArmPlanner(DrummerRig.for_kit(kit, figure), kit).reach()

    from drumtutor.core.motion import cached  # on disk between runs, by the kit's geometry

    table = cached.reach_table(kit, figure, key[1], compute)
    with _REACH_LOCK:
        _REACH_CACHE[key] = (figure, table)
        while len(_REACH_CACHE) > _REACH_CACHE_SIZE:
            _REACH_CACHE.popitem(last=False)
    return table
