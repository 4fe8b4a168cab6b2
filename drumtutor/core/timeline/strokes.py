"""The timeline: a pure function of (kit, song, tempo) giving every stroke with its exact
time. Live playback, offline render, snapshots, video and tests all read the same strokes,
so sound and picture cannot disagree about when a stroke lands.

Time is counted in ticks (a third of a 1/32 step, SPEC §4) and converted to seconds once,
by the song's tempo map (``drumtutor.core.timeline.tempomap``): ``time = tick × 60 / (tempo × 24)`` inside
each block, at that block's tempo. Each stroke carries its place in its block's meter
(``accent``), so the planner and the metronome follow each block's own meter.
"""
from __future__ import annotations

import functools
from dataclasses import asdict, dataclass, replace

from drumtutor.core.base import limits
from drumtutor.core.kit.model import Kit
from drumtutor.core.song.model import (
    GRACE_LEADS,
    GRACE_VELOCITY,
    TICKS_PER_STEP,
    Meter,
    Note,
    Song,
)
from drumtutor.core.timeline.tempomap import (  # noqa: F401 (TICKS_PER_QUARTER, tick_seconds: re-exported)
    TICKS_PER_QUARTER,
    TempoMap,
    played_tempos,
    tick_seconds,
)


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
    set_hand: str | None = None  # "RH" / "LH" when the user set the note's hand
    grace: int = 0  # 0: a note of the grid; 1, 2: its grace notes, counted back from it
    hihat: str | None = None  # "open" / "half" / "closed" when the note says so
    accent: int = 0  # in its block's meter: 2 on the bar's first step, 1 on a beat, else 0
    # The beat it falls in, by its block's meter: its first tick (absolute, as ``tick``)
    # and its length in ticks (0: unknown). In 7/8 (2+2+3) beats differ in length.
    beat_tick: int = 0
    beat_ticks: int = 0

    def to_json(self) -> dict:
        return asdict(self)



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
    (slow-down for practice: the song's tempo, every block's own tempo scaled by the same
    ratio, see ``drumtutor.core.timeline.tempomap``); ``block``/``loops`` play one block repeatedly. A flam or
    drag adds its grace strokes a fixed time before the main note (same tick, earlier
    ``time``)."""
    refs = {r.id: r for r in kit.hitpoints()}
    out: list[Stroke] = []
    start = 0
    order = block_order(song, block, loops)
    tmap = TempoMap.of_song(song, tempo, order)
    # Refused before any work: a long loop of a big song would take minutes and gigabytes.
    limits.check_count(sum(len(song.blocks[bi].notes) for bi in order), limits.MAX_STROKES,
                       "strokes to play", where="loops")
    limits.check_seconds(tmap.length_s, limits.MAX_PLAY_SECONDS, "the performance",
                         where="loops")
    for bi in order:
        b = song.blocks[bi]
        meter = song.meter_of(bi)
        for (hid, step), note in b.notes.items():
            ref = refs.get(hid)
            if ref is None:  # rows are synced with the kit; a stale note makes no sound
                continue
            tick = (start + step) * TICKS_PER_STEP + note.offset
            accent, b0, blen = _place(meter, step)
            main = Stroke(tmap.seconds(tick), hid, ref.part.role, None, note.velocity,
                          ref.hitpoint.kind, tick, bi, step, note.offset,
                          SET_HANDS.get(note.hand), 0, note.hihat,
                          accent if note.offset == 0 else 0,
                          (start + b0) * TICKS_PER_STEP, blen * TICKS_PER_STEP)
            out.append(main)
            out.extend(_grace_strokes(main, note))
        start += b.length
    out.sort(key=lambda s: (s.time, s.hitpoint, -s.grace))
    return out


SET_HANDS = {"R": "RH", "L": "LH"}


@functools.lru_cache(maxsize=4096)
def _place(meter: Meter, step: int) -> tuple[int, int, int]:
    """(accent, first step of its beat, the beat's length) of ``step`` in ``meter``: the
    same few answers for every bar, so kept."""
    b0, blen = meter.beat_span(step)
    return meter.accent(step), b0, blen


def _grace_strokes(main: Stroke, note: Note) -> list[Stroke]:
    if not note.grace:
        return []
    leads = GRACE_LEADS[note.grace]
    velocity = max(1, round(note.velocity * GRACE_VELOCITY))
    # leads are listed earliest first; grace 1 is the one nearest the main note
    # (a grace note before the very first note of a song is squeezed to time 0)
    return [replace(main, time=max(0.0, main.time - lead), velocity=velocity, set_hand=None,
                    grace=len(leads) - i, accent=0)
            for i, lead in enumerate(leads)]


def length_seconds(song: Song, tempo: float | None = None, block: int | None = None,
                   loops: int = 1) -> float:
    return TempoMap.of_song(song, tempo, block_order(song, block, loops)).length_s


def bar_seconds(song: Song, tempo: float | None = None) -> float:
    """The longest bar of the song in seconds, played at ``tempo``: each block's meter at
    its tempo (how long a limb idles before going back to rest)."""
    tempos = played_tempos(song, tempo)
    return max(song.meter_of(i).bar_steps * TICKS_PER_STEP * tick_seconds(t)
               for i, t in enumerate(tempos))
