"""What a song sounds like at one tempo, as mixer events: the whole song, one block's loop
passes, the metronome and the count-in.

Both the offline render and the live transport build their events here, so a stream
played through the transport and a file rendered offline hold the same onsets sample for
sample.

Positions are kept in ticks (SPEC §4: a third of a 1/32 step, 24 per quarter note), which do
not change with tempo; seconds and samples are derived from them at the current tempo by the
song's tempo map (``drumtutor.core.timeline.tempomap``: each block at its own tempo, all scaled together by a
practice tempo). The metronome and the count-in follow each block's meter and tempo.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from drumtutor.core.audio.mixer import Events, VoiceBank
from drumtutor.core.audio.samples import sound_from_array
from drumtutor.core.audio.synth import click
from drumtutor.core.timeline.tempomap import TempoMap

TICKS_PER_STEP = 3
STEPS_PER_QUARTER = 8
TICKS_PER_QUARTER = 24
METRONOME_ACCENT = "metronome/accent"
METRONOME_BEAT = "metronome/beat"
CLICK_GAIN = 0.8


def strokes_of(kit: Any, song: Any, tempo: float) -> list[Any]:
    """The timeline's strokes (``drumtutor.core.timeline.strokes.strokes``), imported late: the timeline
    belongs to another module and pulls in more than the mixer needs."""
    from drumtutor.core.timeline.strokes import strokes

    return list(strokes(kit, song, tempo=tempo))


@dataclass
class Score:
    """The song as audio needs it: block lengths (in 1/32 steps), the meter, the song's own
    tempo, and a function giving the strokes at a tempo."""

    block_steps: list[int]
    beats_per_bar: int
    tempo: float
    strokes_at: Callable[[float], Sequence[Any]]
    # The steps where the meter's beats start in a bar (quarters in x/4, dotted quarters in
    # 6/8 9/8 12/8, 2+2+3 eighths in 7/8) and the bar's length: the metronome's clicks.
    beat_steps: tuple[int, ...] = ()
    bar_steps: int = 0
    # Per block, where blocks change them: the beats and bar of its meter, and its own tempo
    # (None: the song's). Empty lists: every block as the song.
    block_beats: list[tuple[int, ...]] = field(default_factory=list)
    block_bars: list[int] = field(default_factory=list)
    block_tempos: list[float | None] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not self.beat_steps:
            self.beat_steps = tuple(range(0, self.beats_per_bar * STEPS_PER_QUARTER,
                                          STEPS_PER_QUARTER))
        if not self.bar_steps:
            self.bar_steps = self.beats_per_bar * STEPS_PER_QUARTER
        n = len(self.block_steps)
        self.block_beats = list(self.block_beats) or [self.beat_steps] * n
        self.block_bars = list(self.block_bars) or [self.bar_steps] * n
        self.block_tempos = list(self.block_tempos) or [None] * n

    @classmethod
    def from_song(cls, kit: Any, song: Any) -> Score:
        meter = song.meter
        # The metronome counts each block's meter's beats (Meter.beats); each block starts
        # a bar.
        meters = [song.meter_of(i) for i in range(len(song.blocks))]
        return cls([b.length for b in song.blocks], len(meter.beats), float(song.tempo),
                   lambda tempo: strokes_of(kit, song, tempo), tuple(meter.beats),
                   meter.bar_steps, [tuple(m.beats) for m in meters],
                   [m.bar_steps for m in meters], [b.tempo for b in song.blocks])

    def tempo_map(self, tempo: float | None = None) -> TempoMap:
        """Ticks <-> seconds played at ``tempo`` (the song's tempo; blocks with their own
        scaled by the same ratio, as ``drumtutor.core.timeline.tempomap.played_tempos``)."""
        played = float(tempo or self.tempo)
        ratio = played / self.tempo
        return TempoMap.build(self.block_steps, [played if t is None else float(t) * ratio
                                                 for t in self.block_tempos])

    def block_at(self, tick: float) -> int:
        """The block holding ``tick`` (the first before the song, the last after it)."""
        start = 0
        for i, n in enumerate(self.block_steps):
            start += n * TICKS_PER_STEP
            if tick < start:
                return i
        return max(0, len(self.block_steps) - 1)

    @property
    def length_ticks(self) -> int:
        return sum(self.block_steps) * TICKS_PER_STEP

    def block_ticks(self, index: int) -> tuple[int, int]:
        """Tick span [start, end) of block ``index``."""
        if not 0 <= index < len(self.block_steps):
            raise IndexError(index)
        start = sum(self.block_steps[:index]) * TICKS_PER_STEP
        return start, start + self.block_steps[index] * TICKS_PER_STEP

    @property
    def bar_ticks(self) -> int:
        return self.bar_steps * TICKS_PER_STEP

    def beat_ticks(self, first_tick: int, end_tick: int) -> list[tuple[int, bool]]:
        """(tick, accented) of every beat in [first_tick, end_tick): each block is a bar
        (perhaps a short one), accented on its first step (Meter.accent)."""
        out = []
        start = 0
        for length, beats in zip(self.block_steps, self.block_beats):
            for b in beats:
                tick = (start + b) * TICKS_PER_STEP
                if b < length and first_tick <= tick < end_tick:
                    out.append((tick, b == 0))
            start += length
        return out


def ensure_metronome(bank: VoiceBank) -> None:
    """Give the bank the metronome's two clicks (once, both together: programs are built
    on more than one thread, and the audio thread packs the bank meanwhile)."""
    if METRONOME_BEAT in bank.voices:  # the second of the two: both are there
        return
    clicks = [(hid, sound_from_array(click(accent, bank.rate), bank.rate, hid))
              for hid, accent in ((METRONOME_ACCENT, True), (METRONOME_BEAT, False))]
    with bank.lock:  # the synthesis above is not held against the audio thread's packing
        if METRONOME_BEAT in bank.voices:
            return
        for hid, snd in clicks:
            bank.add_hitpoint(hid, [(1, 128, snd)], ignore_solo=True)


@dataclass
class Program:
    """The events of one score at one tempo."""

    bank: VoiceBank
    score: Score
    tempo: float
    metronome: bool
    song: Events  # onsets from the song's start; ticks from the song's start
    _blocks: dict[int | None, tuple[Events, float]] = field(default_factory=dict)
    _tmap: TempoMap | None = None

    @classmethod
    def build(cls, bank: VoiceBank, score: Score, tempo: float | None = None,
              metronome: bool = False) -> Program:
        tempo = float(tempo or score.tempo)
        prog = cls(bank, score, tempo, metronome, Events.empty())
        ev = bank.events(score.strokes_at(tempo), tick_s=prog.tick_s,
                         seconds_of=prog.seconds)
        if metronome:
            ev = Events.concat([ev, prog.clicks(0, score.length_ticks)])
        prog.song = ev
        return prog

    @property
    def tmap(self) -> TempoMap:
        if self._tmap is None:
            self._tmap = self.score.tempo_map(self.tempo)
        return self._tmap

    @property
    def tick_s(self) -> float:
        """Seconds per tick at the played tempo (of blocks without a tempo of their own).
        Written as the timeline writes it, so times agree to the last bit."""
        return 60.0 / (self.tempo * TICKS_PER_QUARTER)

    def seconds(self, ticks: float) -> float:
        return self.tmap.seconds(ticks)

    def ticks(self, seconds: float) -> float:
        return self.tmap.ticks(seconds)

    @property
    def length_s(self) -> float:
        return self.seconds(self.score.length_ticks)

    def _from(self, start: int, rel: np.ndarray) -> np.ndarray:
        """Seconds from tick ``start`` to ticks ``start + rel`` (a tick array); one tempo:
        ``rel × tick`` as before, to the bit."""
        if self.tmap.uniform:
            return np.asarray(rel, np.float64) * self.tmap.tick_s[0]
        return self.tmap.seconds_many(start + np.asarray(rel, np.int64)) - self.seconds(start)

    def span_s(self, index: int | tuple[int, int] | None) -> float:
        """The length in seconds of block ``index`` (or blocks, or the song)."""
        start, end = self.span(index)
        if self.tmap.uniform:
            return self.seconds(end - start)
        return self.seconds(end) - self.seconds(start)

    def clicks(self, first_tick: int, end_tick: int, origin_tick: int = 0) -> Events:
        """Metronome clicks on every beat in [first_tick, end_tick) of each block's meter,
        accented on each bar's first beat; times relative to ``origin_tick``."""
        ensure_metronome(self.bank)
        rows = []
        for tick, accent in self.score.beat_ticks(first_tick, end_tick):
            hid = METRONOME_ACCENT if accent else METRONOME_BEAT
            hv = self.bank.voices[hid]
            t = self.seconds(tick - origin_tick) if self.tmap.uniform else (
                self.seconds(tick) - self.seconds(origin_tick))
            rows.append((t, hv.layers[0].sound, CLICK_GAIN, CLICK_GAIN, -1, -1, tick))
        return Events.build(self.bank.rate, rows)

    def count_in(self, origin_s: float = 0.0, origin_tick: int = 0,
                 song_tick: int = 0) -> Events:
        """One bar of clicks ending at ``origin_s`` (where the music starts): times and
        ticks before the origin, in the meter and at the tempo of the block where the
        music starts (song tick ``song_tick``). The caller shifts everything by
        ``count_in_samples()`` so the first click lands on its start sample."""
        ensure_metronome(self.bank)
        bi = self.score.block_at(song_tick)
        bar = self.score.block_bars[bi] * TICKS_PER_STEP
        ts = self.tmap.tick_s_at(song_tick)
        rows = []
        for b in self.score.block_beats[bi]:
            tick = -bar + b * TICKS_PER_STEP
            hid = METRONOME_ACCENT if b == 0 else METRONOME_BEAT
            snd = self.bank.voices[hid].layers[0].sound
            t = self.seconds(tick) if self.tmap.uniform else tick * ts
            rows.append((origin_s + t, snd, CLICK_GAIN, CLICK_GAIN, -1, -1,
                         origin_tick + tick))
        return Events.build(self.bank.rate, rows)

    def count_in_seconds(self, song_tick: int = 0) -> float:
        """The count-in's length before the music starts at song tick ``song_tick``: a bar
        of that block's meter at its tempo."""
        bi = self.score.block_at(song_tick)
        bar = self.score.block_bars[bi] * TICKS_PER_STEP
        if self.tmap.uniform:
            return self.seconds(bar)
        return bar * self.tmap.tick_s_at(song_tick)

    @property
    def count_in_s(self) -> float:
        return self.count_in_seconds(0)

    # --- the clock of a segment: song time, or the unrolled time of a loop --------------
    def clock_ticks(self, index: int | tuple[int, int] | None, u: float) -> float:
        """Ticks at clock ``u``: song ticks (``index`` None), else ticks from the loop's
        start, unrolled over its passes (pass k starts at k × the loop's ticks)."""
        if index is None or self.tmap.uniform:
            return self.ticks(u)
        start, end = self.span(index)
        length = self.span_s(index)
        k = math.floor(u / length)
        return k * (end - start) + self.ticks(self.seconds(start) + u - k * length) - start

    def clock_seconds(self, index: int | tuple[int, int] | None, ticks: float) -> float:
        """The inverse of ``clock_ticks``."""
        if index is None or self.tmap.uniform:
            return self.seconds(ticks)
        start, end = self.span(index)
        k = math.floor(ticks / (end - start))
        rel = ticks - k * (end - start)
        return k * self.span_s(index) + self.seconds(start + rel) - self.seconds(start)

    # --- one block (or the whole song), looped ------------------------------------------
    def span(self, index: int | tuple[int, int] | None) -> tuple[int, int]:
        """Tick span of block ``index`` or of blocks (first, last); None: the whole song."""
        if index is None:
            return 0, self.score.length_ticks
        if isinstance(index, tuple):
            return self.score.block_ticks(index[0])[0], self.score.block_ticks(index[1])[1]
        return self.score.block_ticks(index)

    def block_events(self, index: int | None) -> tuple[Events, float]:
        """Events of block ``index`` (None: the whole song) with ticks and times from its
        start, and its length in seconds. A stroke belongs to the block of its grid step: a
        -1/3 offset on the block's first step sounds just before the block starts."""
        start, end = self.span(index)
        ev = self.song
        clicks = self._is_click(ev)
        sel = ~clicks & (ev.tick >= start - 1) & (ev.tick < end - 1)
        part = ev.take(np.nonzero(sel)[0])
        part = part.at(part.tick - start, self._from(start, part.tick - start), self.bank.rate)
        if self.metronome:
            c = self.clicks(start, end)
            part = Events.concat([part, c.at(c.tick - start, self._from(start, c.tick - start),
                                             self.bank.rate)])
        return part, self.span_s(index)

    def _is_click(self, ev: Events) -> np.ndarray:
        ids = [self.bank.voices[h].layers[0].sound for h in (METRONOME_ACCENT, METRONOME_BEAT)
               if h in self.bank.voices]
        return np.isin(ev.sound, ids)

    def loop_pass(self, index: int | None, k: int) -> Events:
        """Pass ``k`` (0, 1, ...) of block ``index`` looped, ticks and times from the loop's
        start: time = tick x tick length, as the timeline computes it."""
        if index not in self._blocks:
            self._blocks[index] = self.block_events(index)
        base, length = self._blocks[index]
        start, end = self.span(index)
        ticks = base.tick + k * (end - start)
        if self.tmap.uniform:
            return base.at_ticks(ticks, self.tick_s, self.bank.rate)
        return base.at(ticks, k * length + self._from(start, base.tick), self.bank.rate)
