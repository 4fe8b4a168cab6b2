"""Notes at grid ticks -> a song: bar-long blocks, the playability rules, and a report of
every note that could not be placed (so none is lost silently).

Shared by the importers: each turns its file into ``Placing`` notes (an integer tick,
24 per quarter, a hitpoint and what the note says) and hands them here.
"""
from __future__ import annotations

import bisect
import itertools
from collections import Counter
from dataclasses import dataclass, field

from drumtutor.core.base.limits import MAX_BLOCKS
from drumtutor.core.song.model import TICKS_PER_STEP, Block, Meter, Note, Song
from drumtutor.core.song.rules import check_note

TICKS_PER_QUARTER = 24
# Every bar becomes a block, and a song holds MAX_BLOCKS (a file past it was imported into
# a song that `check` then refused): refused at import instead, saying how to go on.
MAX_BARS = MAX_BLOCKS


class TooLong(ValueError):
    pass


@dataclass
class Placing:
    tick: int  # absolute tick, 24 per quarter note
    hitpoint: str
    velocity: int
    hihat: str | None = None
    grace: str | None = None
    seconds: float = 0.0  # where it was in the source, for the report
    what: str = ""  # how the report names it (the source's own name for the sound)
    sources: int = 1  # input notes it stands for (a flam: 2, a drag: 3)
    hand: str | None = None  # "R" / "L" when the source sets the hand


@dataclass
class Issue:
    seconds: float
    where: str  # "bar 3 beat 2"
    what: str
    reason: str
    notes: int = 1  # input notes it stands for

    def line(self) -> str:
        return f"{self.seconds:8.3f} s  {self.where:<16} {self.what}: {self.reason}"


@dataclass
class Report:
    source: str
    notes_in: int = 0
    placed: int = 0  # input notes placed, grace notes included
    flams: int = 0
    drags: int = 0
    issues: list[Issue] = field(default_factory=list)
    errors_ms: list[float] = field(default_factory=list)
    substitutions: Counter = field(default_factory=Counter)
    remarks: list[str] = field(default_factory=list)
    blocks: int = 0
    distinct_blocks: int = 0

    @property
    def reported(self) -> int:
        return sum(i.notes for i in self.issues)

    def quantisation(self) -> tuple[float, float]:
        """(median, worst) distance in ms from a note's played time to its grid place."""
        if not self.errors_ms:
            return 0.0, 0.0
        e = sorted(self.errors_ms)
        mid = len(e) // 2
        med = e[mid] if len(e) % 2 else (e[mid - 1] + e[mid]) / 2
        return med, e[-1]

    def lines(self, verbose: bool = False, limit: int = 6) -> list[str]:
        med, worst = self.quantisation()
        out = [(f"{self.source}: {self.notes_in} notes: {self.placed} placed "
                f"({self.flams} flams, {self.drags} drags), {self.reported} reported"),
               ("quantisation to the 1/32 grid (with triplet thirds where the meter has them): "
                f"median {med:.1f} ms, worst {worst:.1f} ms"),
               f"{self.blocks} bar-long blocks, {self.distinct_blocks} different"]
        out += self.remarks
        for what, n in sorted(self.substitutions.items()):
            out.append(f"{n} x {what}")
        by_reason: dict[str, list[Issue]] = {}
        for i in self.issues:
            by_reason.setdefault(i.reason, []).append(i)
        for reason, items in sorted(by_reason.items(), key=lambda x: -len(x[1])):
            n = sum(i.notes for i in items)
            out.append(f"{n} not placed: {reason}")
            shown = items if verbose else items[:limit]
            out += ["  " + i.line() for i in shown]
            if len(items) > len(shown):
                out.append(f"  ... and {len(items) - len(shown)} more (--verbose lists all)")
        return out


def bar_starts(meters: list[tuple[int, Meter]], end_tick: int) -> tuple[list[int], list[int]]:
    """(start tick, length in ticks) of every bar up to ``end_tick``: a meter change takes
    effect where it stands (a change inside a bar ends that bar early)."""
    meters = sorted(meters)
    starts, lengths = [], []
    t, mi = 0, 0
    while t <= end_tick or not starts:
        if len(starts) >= MAX_BARS:
            raise TooLong(f"more than {MAX_BARS} bars (a song holds at most {MAX_BLOCKS} "
                          "blocks: split the file)")
        while mi + 1 < len(meters) and meters[mi + 1][0] <= t:
            mi += 1
        bar = meters[mi][1].bar_steps * TICKS_PER_STEP
        nxt = meters[mi + 1][0] if mi + 1 < len(meters) else None
        length = min(bar, nxt - t) if nxt is not None and nxt > t else bar
        starts.append(t)
        lengths.append(length)
        t += length
    return starts, lengths


def where(tick: int, starts: list[int], meter: Meter) -> str:
    i = max(0, bisect.bisect_right(starts, tick) - 1)
    local = (tick - starts[i]) // TICKS_PER_STEP
    beat = meter.beat_of(max(0, local)) + 1 if local < meter.bar_steps else "?"
    return f"bar {i + 1} beat {beat}"


def _at(changes: list[tuple[int, object]], tick: int):
    """The value of (tick, value) changes in effect at ``tick``."""
    i = bisect.bisect_right(changes, tick, key=lambda c: c[0]) - 1  # no list per call
    return changes[max(i, 0)][1]


def build_song(kit, placings: list[Placing], meters: list[tuple[int, Meter]], tempo: float,
               title: str, report: Report, end_tick: int | None = None,
               tempos: list[tuple[int, float]] | None = None,
               song_meter: Meter | None = None, end_exact: bool = False) -> Song:
    """The song, and into ``report`` everything placed or not. ``meters``: (tick, meter)
    where each takes effect (also the same meter again: a bar starts there); each bar is a
    block in its meter; the song's meter is ``song_meter`` (default: the first).
    ``tempos``: (tick, BPM) where each takes effect: blocks are split there and have their
    own tempo where it is not ``tempo`` (the song's). ``end_tick``: where the song ends
    (default: after its last note); ``end_exact``: the last bar ends there too (a short
    last block, as our MIDI files say), else it is a whole bar."""
    meters = sorted(meters, key=lambda x: x[0])
    meter = song_meter or meters[0][1]
    tempos = sorted(tempos or [(0, tempo)], key=lambda x: x[0])
    end = max((p.tick for p in placings), default=0)
    if end_tick is not None:
        end = max(end, end_tick - 1)
    starts, lengths = bar_starts(meters, end)
    song = Song(title=title, meter=meter, tempo=tempo, blocks=[])
    cuts = sorted({t for t, _ in tempos if t > 0})
    b_starts = []
    for s, n in zip(starts, lengths):
        m = _at(meters, s)
        e = min(s + n, end_tick) if end_exact and end_tick is not None else s + n
        edges = [s, *[c for c in cuts if s < c < e], e]
        for a, b in itertools.pairwise(edges):
            steps = (b - a) // TICKS_PER_STEP
            if steps <= 0:
                continue
            bpm = float(_at(tempos, a))
            b_starts.append(a)
            song.blocks.append(Block(length=steps, meter=None if m == meter else m,
                                     tempo=None if bpm == tempo else bpm))
    order = sorted(placings, key=lambda p: (p.tick, -p.velocity, p.hitpoint))
    for p in order:
        tick = p.tick
        bi = max(0, bisect.bisect_right(b_starts, tick + 1) - 1)
        local = tick - b_starts[bi]
        step = (local + 1) // TICKS_PER_STEP
        off = local - step * TICKS_PER_STEP
        block_meter = song.meter_of(bi)
        at = where(tick, starts, block_meter)
        block = song.blocks[bi]
        if step >= block.length:  # past the last bar (cannot happen: bars cover the end)
            report.issues.append(Issue(p.seconds, at, p.what, "after the song's end", p.sources))
            continue
        if off and not block_meter.allows_offsets:
            report.issues.append(Issue(p.seconds, at, p.what,
                                       f"a triplet third in {block_meter}", p.sources))
            continue
        if (p.hitpoint, step) in block.notes:
            old = block.notes[(p.hitpoint, step)]
            report.issues.append(Issue(
                p.seconds, at, p.what, "a second hit on the same row in one 1/32 step"
                + (" (a third apart)" if old.offset != off else ""), p.sources))
            continue
        grace, hand = p.grace, p.hand
        verdict = check_note(kit, song, bi, p.hitpoint, step, off, p.velocity, hand, grace,
                             p.hihat)
        if not verdict and hand:
            free = check_note(kit, song, bi, p.hitpoint, step, off, p.velocity, None, grace,
                              p.hihat)
            if free:
                report.remarks.append(f"{at}: {p.what}: sticking {hand} not kept "
                                      f"({verdict.reason})")
                verdict, hand = free, None
        if not verdict and grace:
            plain = check_note(kit, song, bi, p.hitpoint, step, off, p.velocity, None, None,
                               p.hihat)
            if plain:
                report.issues.append(Issue(p.seconds, at, f"{p.what} ({grace})",
                                           f"grace note dropped: {verdict.reason}",
                                           p.sources - 1))
                report.placed += 1
                block.notes[(p.hitpoint, step)] = Note(p.velocity, off, None, None, p.hihat)
                continue
        if not verdict:
            report.issues.append(Issue(p.seconds, at, p.what, verdict.reason, p.sources))
            continue
        block.notes[(p.hitpoint, step)] = Note(p.velocity, off, hand, grace, p.hihat)
        report.placed += p.sources
        report.flams += grace == "flam"
        report.drags += grace == "drag"
    share_repeats(song)
    report.blocks = len(song.blocks)
    report.distinct_blocks = len({id(b) for b in song.blocks})
    return song


def _block_key(b: Block) -> tuple:
    return (b.length, b.meter, b.tempo, tuple(sorted(
        (h, s, n.velocity, n.offset, n.hand, n.grace, n.hihat) for (h, s), n in b.notes.items())))


def share_repeats(song: Song) -> None:
    """Bars that repeat an earlier bar note for note become that same block (one object,
    one name); blocks are named A, B, ... in order of first appearance."""
    first: dict[tuple, Block] = {}
    out = []
    for b in song.blocks:
        key = _block_key(b)
        if key not in first:
            b.name = _letters(len(first))
            first[key] = b
        out.append(first[key])
    song.blocks = out


def _letters(i: int) -> str:
    s = ""
    i += 1
    while i:
        i, r = divmod(i - 1, 26)
        s = chr(65 + r) + s
    return s
