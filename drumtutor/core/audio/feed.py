"""Events for the live stream: one *segment* (constant tempo and mode) at a time.

A segment starts at stream sample ``s0`` where its own clock reads ``u0`` seconds: the
song's time in song mode, the unrolled loop time (pass k starts at k x block length) in
loop mode. Every event of the segment lands on

    s0 + round(t x rate) - round(u0 x rate)

which, for a segment started at the top of the song or loop, is exactly the offline
render's sample shifted by ``s0``. Loop passes are added shortly before they are due.
Events are chosen by tick (``tick >= min_tick``), not by time, so a segment that takes over
mid-song (tempo change) neither repeats nor drops a stroke.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drumtutor.core.audio.mixer import Events
from drumtutor.core.audio.schedule import Program


@dataclass
class Feed:
    prog: Program
    s0: int
    u0: float
    block: int | tuple[int, int] | None = None  # None: the whole song; else the loop
    min_tick: int = -(1 << 60)
    song_min_tick: int = -(1 << 60)  # a count-in's clicks sit below the music's first tick
    count_in: bool = False
    count_in_tick: int = 0  # the song tick the count-in leads to: its block's meter, tempo

    def __post_init__(self) -> None:
        rate = self.prog.bank.rate
        self.shift = self.s0 - int(np.rint(self.u0 * rate))
        parts = []
        if self.count_in:
            origin = self.u0 + self.prog.count_in_seconds(self.count_in_tick)
            parts.append(self.prog.count_in(origin, self._ticks_at(origin), self.count_in_tick))
        if self.block is None:
            parts.append(self._pick(self.prog.song, self.song_min_tick))
            self.length_u = self.prog.length_s
        else:
            _, self.length_u = self.prog.block_events(self.block)
        self.ev = self._keep(Events.concat(parts)).shifted(self.shift)
        self.e = 0
        self.last_tick = self.min_tick - 1
        self.next_pass = max(0, math.floor(self.u0 / self.length_u)) if self.block is not None \
            else 0

    def _ticks_at(self, u: float) -> int:
        return math.ceil(self.prog.clock_ticks(self.block, u) - 1e-6)

    def _pick(self, ev: Events, min_tick: int) -> Events:
        return ev.take(np.nonzero(ev.tick >= min_tick)[0])

    def _keep(self, ev: Events) -> Events:
        return self._pick(ev, self.min_tick)

    def pass_start(self, k: int) -> int:
        return self.shift + int(np.rint(k * self.length_u * self.prog.bank.rate))

    def ensure(self, until: int) -> None:
        """Have every event due before ``until`` (plus a second's lead) in ``ev``."""
        if self.block is None:
            return
        lead = self.prog.bank.rate
        while self.pass_start(self.next_pass) <= until + lead:
            new = self.prog.loop_pass(self.block, self.next_pass)
            new = self._pick(self._keep(new), self.song_min_tick).shifted(self.shift)
            self.ev = Events.concat([self.ev.take(slice(self.e, None)), new])
            self.e = 0
            self.next_pass += 1

    def advanced(self, e: int) -> None:
        if e > self.e:
            self.last_tick = max(self.last_tick, int(self.ev.tick[e - 1]))
        self.e = e

    @property
    def end_sample(self) -> int | None:
        """Song mode: the stream sample where the music ends (tails ring on after it)."""
        if self.block is not None:
            return None
        return self.shift + int(np.rint(self.length_u * self.prog.bank.rate))

    def clock(self, s: float) -> float:
        """The segment's own clock (seconds) at stream sample ``s``."""
        return self.u0 + (s - self.s0) / self.prog.bank.rate

    def song_seconds(self, s: float) -> float:
        """Song time at stream sample ``s`` (in loop mode folded into the block)."""
        u = self.clock(s)
        if self.block is None:
            return min(u, self.length_u)
        start, _ = self.prog.span(self.block)
        b0 = self.prog.seconds(start)
        return b0 + (u % self.length_u if u >= 0 else u)
