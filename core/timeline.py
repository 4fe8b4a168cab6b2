"""The timeline: a pure function of (kit, song, tempo) giving every stroke with its exact
time. Live playback, offline render, snapshots, video and tests all read the same strokes,
so sound and picture cannot disagree about when a stroke lands.

Time is counted in ticks (a third of a 1/32 step, SPEC §4) and converted to seconds once:
``time = tick × 60 / (tempo × 24)``.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass

from core import limits
from core.kit.model import Kit
from core.song.model import STEPS_PER_QUARTER, TICKS_PER_STEP, Song

TICKS_PER_QUARTER = STEPS_PER_QUARTER * TICKS_PER_STEP  # 24


@dataclass(frozen=True)
class Stroke:
    time: float  # seconds from the start of the song (or of the looped block)
    hitpoint: str  # e.g. "snare/head"
    role: str  # the part's role: kick, snare, hihat, ride ...
    limb: str | None  # RH, LH, RF, LF; None until a planner assigns one
    velocity: int  # 1..128
    kind: str  # tip | shoulder | left-foot | right-foot
    tick: int  # absolute tick (1/3 of a 1/32 step)
    block: int  # index of the block the note is in
    step: int  # 1/32 step inside that block
    offset: int  # -1, 0, +1 third

    def to_json(self) -> dict:
        return asdict(self)


def tick_seconds(tempo: float) -> float:
    return 60.0 / (tempo * TICKS_PER_QUARTER)


def block_order(song: Song, block: int | None = None, loops: int = 1) -> list[int]:
    """The block indices in playing order: the whole song, or one block ``loops`` times."""
    limits.check_count(loops, limits.MAX_LOOPS, "loops", where="loops")
    if block is None:
        return list(range(len(song.blocks))) * max(1, loops)
    if not 0 <= block < len(song.blocks):
        raise IndexError(f"the song has no block {block + 1}")
    return [block] * max(1, loops)


def strokes(kit: Kit, song: Song, tempo: float | None = None, block: int | None = None,
            loops: int = 1) -> list[Stroke]:
    """Every stroke, in time order (ties by hitpoint id). ``tempo`` overrides the song's
    (slow-down for practice); ``block``/``loops`` play one block repeatedly."""
    tempo = float(tempo or song.tempo)
    ts = tick_seconds(tempo)
    refs = {r.id: r for r in kit.hitpoints()}
    out: list[Stroke] = []
    start = 0
    order = block_order(song, block, loops)
    # Refused before any work: a long loop of a big song would take minutes and gigabytes.
    limits.check_count(sum(len(song.blocks[bi].notes) for bi in order), limits.MAX_STROKES,
                       "strokes to play", where="loops")
    limits.check_seconds(sum(song.blocks[bi].length for bi in order) * TICKS_PER_STEP * ts,
                         limits.MAX_PLAY_SECONDS, "the performance", where="loops")
    for bi in order:
        b = song.blocks[bi]
        for (hid, step), note in b.notes.items():
            ref = refs.get(hid)
            if ref is None:  # rows are synced with the kit; a stale note makes no sound
                continue
            tick = (start + step) * TICKS_PER_STEP + note.offset
            out.append(Stroke(tick * ts, hid, ref.part.role, None, note.velocity,
                              ref.hitpoint.kind, tick, bi, step, note.offset))
        start += b.length
    out.sort(key=lambda s: (s.tick, s.hitpoint))
    return out


def length_seconds(song: Song, tempo: float | None = None, block: int | None = None,
                   loops: int = 1) -> float:
    steps = sum(song.blocks[i].length for i in block_order(song, block, loops))
    return steps * TICKS_PER_STEP * tick_seconds(float(tempo or song.tempo))


def planned_strokes(kit: Kit, song: Song, tempo: float | None = None, block: int | None = None,
                    loops: int = 1, planner: str | None = None,
                    reach: dict[tuple[str, str], bool] | None = None) -> list[Stroke]:
    """``strokes`` with each one's limb chosen by the hand planner (the song's own planner,
    or ``planner`` when given, or the default)."""
    from core.motion.planner import DEFAULT_PLANNER, plan

    tempo = float(tempo or song.tempo)
    bar = song.meter.bar_steps * TICKS_PER_STEP * tick_seconds(tempo)
    return plan(kit, strokes(kit, song, tempo, block, loops),
                planner or song.planner or DEFAULT_PLANNER, bar_seconds=bar, reach=reach)


def build(kit: Kit, song: Song, tempo: float | None = None, planner: str | None = None,
          block: int | None = None, loops: int = 1):
    """The full timeline: strokes with limbs plus the pose at any time
    (``core.motion.performance.Performance``: ``angles_at(t)``, ``scene_pose(t)``)."""
    from core.motion.performance import Performance

    return Performance.build(kit, song, tempo, planner, block, loops)
