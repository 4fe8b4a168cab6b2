"""The tempo map: where each tick of a song falls in seconds when its blocks have tempos of
their own (a 6/8 section at another speed, a slower bridge).

A song is played as a sequence of blocks; each block keeps one tempo from its first tick to
its last, so the map is piecewise linear: a list of segments (first tick, first second,
seconds per tick), neighbours of equal tempo merged into one. A song of one tempo is one
segment and its times are ``tick × 60 / (tempo × 24)`` exactly as before, to the last bit.

Practice tempo (50 %, 75 %, a typed tempo, the trainer) scales the whole map: a typed
tempo is the *song's* tempo, and every block with a tempo of its own is scaled by the same
ratio (a 120 BPM song with a 90 BPM bridge played at 60 gives a 45 BPM bridge). So every
time of a scaled map is the unscaled one times ``song tempo / played tempo``.
"""
from __future__ import annotations

import bisect
from collections.abc import Sequence
from dataclasses import dataclass

from drumtutor.core.song.model import STEPS_PER_QUARTER, TICKS_PER_STEP, Song

TICKS_PER_QUARTER = STEPS_PER_QUARTER * TICKS_PER_STEP  # 24


def tick_seconds(tempo: float) -> float:
    """One tick at ``tempo`` quarter-note BPM."""
    return 60.0 / (tempo * TICKS_PER_QUARTER)


def played_tempos(song: Song, tempo: float | None = None) -> list[float]:
    """Each block's tempo when the song is played at ``tempo`` (None: its own): a block
    without a tempo of its own plays at ``tempo`` itself, one with its own tempo at that
    tempo scaled by ``tempo / song.tempo``."""
    played = float(tempo or song.tempo)
    ratio = played / float(song.tempo)
    return [played if b.tempo is None else float(b.tempo) * ratio for b in song.blocks]


@dataclass(frozen=True)
class TempoMap:
    """Ticks to seconds (and back) over blocks of ``block_steps`` 1/32 steps played at
    ``tempos`` BPM, from tick 0 at second 0."""

    starts: tuple[int, ...]  # first tick of each segment
    seconds0: tuple[float, ...]  # its time
    tick_s: tuple[float, ...]  # seconds per tick in it
    length_ticks: int

    @classmethod
    def build(cls, block_steps: Sequence[int], tempos: Sequence[float]) -> TempoMap:
        if len(block_steps) != len(tempos):
            raise ValueError("one tempo per block")
        starts: list[int] = []
        secs: list[float] = []
        tss: list[float] = []
        tempo_of_seg: list[float] = []
        tick = 0
        for n, tempo in zip(block_steps, tempos):
            if not tempo_of_seg or tempo != tempo_of_seg[-1]:
                t0 = 0.0 if not starts else secs[-1] + (tick - starts[-1]) * tss[-1]
                starts.append(tick)
                secs.append(t0)
                tss.append(tick_seconds(tempo))
                tempo_of_seg.append(tempo)
            tick += int(n) * TICKS_PER_STEP
        if not starts:  # no blocks: a map of nothing at an arbitrary tempo
            starts, secs, tss = [0], [0.0], [tick_seconds(100.0)]
        return cls(tuple(starts), tuple(secs), tuple(tss), tick)

    @classmethod
    def of_song(cls, song: Song, tempo: float | None = None,
                order: Sequence[int] | None = None) -> TempoMap:
        """The map of ``song`` played at ``tempo`` (see ``played_tempos``), its blocks in
        ``order`` (default: the song's own order)."""
        tempos = played_tempos(song, tempo)
        order = range(len(song.blocks)) if order is None else order
        return cls.build([song.blocks[i].length for i in order], [tempos[i] for i in order])

    @property
    def uniform(self) -> bool:
        return len(self.starts) == 1

    def _seg(self, tick: float) -> int:
        return max(0, bisect.bisect_right(self.starts, tick) - 1)

    def seconds(self, tick: float) -> float:
        """The time of ``tick`` (before tick 0 and past the end: at the nearest segment's
        tempo)."""
        if self.uniform:
            return tick * self.tick_s[0]
        i = self._seg(tick)
        return self.seconds0[i] + (tick - self.starts[i]) * self.tick_s[i]

    def seconds_many(self, ticks):
        """``seconds`` of a tick array (numpy, imported here: the timeline needs none)."""
        import numpy as np

        ticks = np.asarray(ticks, np.float64)
        if self.uniform:
            return ticks * self.tick_s[0]
        i = np.clip(np.searchsorted(np.asarray(self.starts), ticks, side="right") - 1, 0, None)
        return (np.asarray(self.seconds0)[i]
                + (ticks - np.asarray(self.starts)[i]) * np.asarray(self.tick_s)[i])

    def ticks(self, seconds: float) -> float:
        """The (fractional) tick at ``seconds``: the inverse of ``seconds``."""
        if self.uniform:
            return seconds / self.tick_s[0]
        i = max(0, bisect.bisect_right(self.seconds0, seconds) - 1)
        return self.starts[i] + (seconds - self.seconds0[i]) / self.tick_s[i]

    def tick_s_at(self, tick: float) -> float:
        """Seconds per tick where ``tick`` is."""
        return self.tick_s[self._seg(tick)]

    @property
    def length_s(self) -> float:
        return self.seconds(self.length_ticks)
