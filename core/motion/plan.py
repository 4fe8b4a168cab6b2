"""The planned strokes of a song: the timeline's strokes with each one's limb chosen by the
hand planner. The one entry point ``timeline``, ``check-motion``, the app's sticking row
and the drummer's performance all call, so they cannot disagree about who plays what."""
from __future__ import annotations

from core.kit.model import Kit
from core.motion.planner import DEFAULT_PLANNER, plan
from core.song.model import TICKS_PER_STEP, Song
from core.timeline import Stroke, strokes, tick_seconds


def planned_strokes(kit: Kit, song: Song, tempo: float | None = None, block: int | None = None,
                    loops: int = 1, planner: str | None = None,
                    reach: dict[tuple[str, str], bool] | None = None) -> list[Stroke]:
    """``strokes`` with each one's limb chosen by the hand planner (the song's own planner,
    or ``planner`` when given, or the default)."""
    tempo = float(tempo or song.tempo)
    bar = song.meter.bar_steps * TICKS_PER_STEP * tick_seconds(tempo)
    return plan(kit, strokes(kit, song, tempo, block, loops),
                planner or song.planner or DEFAULT_PLANNER, bar_seconds=bar, reach=reach)
