"""The transport: play / stop / loop a block / seek / tempo, and the clock the view reads.

The sound device pulls frames through ``render(n)``, which mixes the timeline block by
block with the one mixing kernel, voice state carried from call to call. Every command
takes effect at the next sample to be rendered; ringing voices go on ringing across a
tempo change (no gap, no click), and are faded out in a few ms on stop and seek.

Song position lives in ticks (24 per quarter note), so changing the tempo keeps the place
in the music: the new segment starts where the old one stood, at the new tempo.

The clock: ``position_seconds()`` is the song time of the sample now leaving the speaker,
i.e. the stream position corrected by the device's buffer latency. Everything public is
safe to call from any thread (one lock; the heavy part of a tempo change, re-deriving the
strokes, runs outside it).
"""
from __future__ import annotations

import math
import threading
from collections import deque
from collections.abc import Callable
from typing import Any

import numpy as np

from drumtutor.core.audio.feed import Feed
from drumtutor.core.audio.mixer import Events, Mixer, VoiceBank
from drumtutor.core.audio.npmix import start_fade
from drumtutor.core.audio.output import AudioOutput
from drumtutor.core.audio.render import MASTER_GAIN, to_output
from drumtutor.core.audio.schedule import Program, Score
from drumtutor.core.audio.voices import FREE
from drumtutor.core.base.errors import SongError
from drumtutor.core.song.model import TEMPO_RANGE

STOP_FADE_S = 0.003


class Transport:
    def __init__(self, bank: VoiceBank, score: Score, tempo: float | None = None, *,
                 metronome: bool = False, count_in: bool = False,
                 output: AudioOutput | bool = True,
                 notify: Callable[[str], None] | None = None, gain: float = MASTER_GAIN):
        self.bank = bank
        self.score = score
        self.rate = bank.rate
        self.gain = gain
        self._lock = threading.RLock()
        self._metronome = metronome
        self.count_in = count_in
        self._prog = Program.build(bank, score, tempo, metronome)
        # numpy until the compiled kernel is loaded, in the background at the first play
        # (the same samples either way): an app that only shows the song holds no numba.
        self._mixer = Mixer(bank, engine="auto")
        self._tails: list[Mixer] = []  # mixers of a replaced bank, fading out
        self._pos = 0  # next stream sample to render
        self._playing = False
        self._feed: Feed | None = None
        self._history: deque[Feed] = deque(maxlen=16)
        self._stopped_at = 0.0  # song seconds, while stopped
        self._loop: tuple[int, int] | None = None  # the looped blocks (first, last)
        # A hitpoint heard on its own (the kit editor's audition): its own mixer and events.
        self._audition: tuple[Mixer, Events, int] | None = None
        self.notify = notify
        if output is True:
            self.output: AudioOutput | None = AudioOutput(self.render, self.rate, notify=notify)
        else:
            self.output = output or None
            if self.output is not None:
                self.output.source = self.render

    # --- state --------------------------------------------------------------------------
    @property
    def tempo(self) -> float:
        return self._prog.tempo

    @property
    def playing(self) -> bool:
        return self._playing

    @property
    def looping(self) -> int | tuple[int, int] | None:
        """The looped block, or (first, last) blocks of a longer loop; None: not looping."""
        if self._loop is None:
            return None
        return self._loop[0] if self._loop[0] == self._loop[1] else self._loop

    @property
    def loop_span(self) -> tuple[int, int] | None:
        """The looped blocks as (first, last), also for one block."""
        return self._loop

    @property
    def metronome(self) -> bool:
        return self._metronome

    def _song_seconds(self, s: float) -> float:
        """Song time at stream sample ``s``, in seconds at the *current* tempo: the segment
        that played ``s`` (perhaps at an older tempo) gives the place in ticks."""
        feed = next((f for f in reversed(self._history) if s >= f.s0),
                    self._history[0] if self._history else None)
        if feed is None:
            return self._stopped_at
        return self._prog.seconds(feed.prog.ticks(feed.song_seconds(s)))

    def position_seconds(self) -> float:
        """Song time (s, at the current tempo) of what is heard now; during a count-in it
        runs up to the place where the music starts (negative before the song's top)."""
        with self._lock:
            if not self._playing:
                return self._stopped_at
            s = self.output.frames_played() if self._output_running() else float(self._pos)
            return self._song_seconds(s)

    def position_ticks(self) -> float:
        """The same place in ticks (24 per quarter note), whatever the tempo."""
        with self._lock:
            return self._prog.ticks(self.position_seconds())

    def _output_running(self) -> bool:
        return self.output is not None and self.output.running

    # --- commands -----------------------------------------------------------------------
    def prepare(self) -> None:
        """Open the sound device now (probing the backends) without playing: do it before a
        full-screen app takes the terminal."""
        if self.output is not None:
            self.output.open()

    def _start_feed(self, u0: float, *, block: int | tuple[int, int] | None,
                    min_tick: int | None = None, song_min_tick: int | None = None,
                    count_in: bool = False, count_in_tick: int = 0) -> None:
        kw: dict[str, Any] = {}
        if min_tick is not None:
            kw["min_tick"] = min_tick
        if song_min_tick is not None:
            kw["song_min_tick"] = song_min_tick
        feed = Feed(self._prog, self._pos, u0, block, count_in=count_in,
                    count_in_tick=count_in_tick, **kw)
        self._feed = feed
        self._history.append(feed)

    def _fade_all(self, mixer: Mixer | None = None) -> None:
        st = (mixer or self._mixer).state
        n = max(1, round(STOP_FADE_S * self.rate))
        for v in range(st.state.shape[0]):
            if st.state[v] != FREE:
                start_fade(st, v, n)  # plain Python: a stop needs no compiled kernel

    def _block_span_s(self, loop: tuple[int, int]) -> tuple[float, float]:
        a, b = self._prog.span(loop)
        return self._prog.seconds(a), self._prog.seconds(b)

    def _begin(self, t: float) -> None:
        """Start playing from song time ``t`` (in the loop when one is set)."""
        ci = self.count_in
        prog = self._prog
        if self._loop is None:
            tick = math.ceil(prog.ticks(t) - 1e-6)
            u0 = t - (prog.count_in_seconds(tick) if ci else 0.0)
            self._start_feed(u0, block=None, song_min_tick=tick, count_in=ci,
                             count_in_tick=tick)
        else:
            b0, b1 = self._block_span_s(self._loop)
            u = t - b0 if b0 <= t < b1 else 0.0
            tick = math.ceil(prog.clock_ticks(self._loop, u) - 1e-6)
            at = prog.span(self._loop)[0] + tick  # the song tick where the music starts
            u0 = u - (prog.count_in_seconds(at) if ci else 0.0)
            self._start_feed(u0, block=self._loop, song_min_tick=tick, count_in=ci,
                             count_in_tick=at)
        self._playing = True

    def play(self, from_seconds: float | None = None) -> None:
        """Start (from the stopped position, or ``from_seconds``), with a count-in when on."""
        with self._lock:
            if self._playing:
                return
            if self.output is not None:
                self.output.open()  # an AudioError leaves the transport stopped
            self._mixer.warm()  # the compiled kernel, loading in the background
            t = self._stopped_at if from_seconds is None else float(from_seconds)
            if t >= self._prog.length_s and self._loop is None:
                t = 0.0
            self._begin(t)
        if self.output is not None:
            self.output.start()

    def stop(self) -> None:
        with self._lock:
            if not self._playing:
                return
            s = self.output.frames_played() if self._output_running() else float(self._pos)
            self._stopped_at = max(0.0, self._song_seconds(s))
            self._playing = False
            self._feed = None
            self._fade_all()

    def seek(self, seconds: float) -> None:
        with self._lock:
            seconds = min(max(0.0, float(seconds)), self._prog.length_s)
            if not self._playing:
                self._stopped_at = seconds
                return
            self._fade_all()
            self._stopped_at = seconds
            ci, self.count_in = self.count_in, False
            try:
                self._begin(seconds)
            finally:
                self.count_in = ci

    def loop_block(self, block: int | None) -> None:
        """Loop block ``block`` (0-based), or play the whole song again with None. While
        playing, the place inside the block is kept when it is there, else the loop starts
        at the block's top."""
        self.loop_range(None if block is None else (block, block))

    def loop_range(self, blocks: tuple[int, int] | None) -> None:
        """Loop blocks ``first..last`` (0-based, both included; all of them loops the whole
        song), or stop looping with None. The place is kept when it lies inside."""
        if blocks is not None:
            first, last = blocks
            if first > last:
                raise IndexError(blocks)
            self.score.block_ticks(first)  # IndexError for a block that does not exist
            self.score.block_ticks(last)
            blocks = (int(first), int(last))
        with self._lock:
            if blocks == self._loop:
                return
            if not self._playing:
                self._loop = blocks
                if blocks is not None:
                    b0, b1 = self._block_span_s(blocks)
                    if not b0 <= self._stopped_at < b1:
                        self._stopped_at = b0
                return
            t = self._song_seconds(float(self._pos))
            self._loop = blocks
            if blocks is not None:
                b0, b1 = self._block_span_s(blocks)
                if not b0 <= t < b1:
                    self._fade_all()
                    t = b0
            self._switch(t)

    def _switch(self, t: float) -> None:
        """Continue playing from song time ``t`` (a mode change): no count-in, no fade."""
        ci, self.count_in = self.count_in, False
        try:
            self._begin(t)
        finally:
            self.count_in = ci

    def set_tempo(self, bpm: float) -> None:
        """Change the tempo now, playing or not; the place in the music is kept."""
        lo, hi = TEMPO_RANGE
        if not lo <= float(bpm) <= hi:
            raise SongError(f"tempo must be {lo:g}..{hi:g} BPM, not {float(bpm):g}")
        self._rebuild(tempo=float(bpm))

    def set_metronome(self, on: bool) -> None:
        self._rebuild(metronome=bool(on))

    def set_song(self, kit: Any, song: Any, spread: float = 0.0) -> list:
        """A new kit or song (loaded, or edited so that its sounds changed): new voices and
        events, the place kept. What rings now fades out in a few ms with its old sounds.
        Returns the sound-loading errors (the rest of the kit plays)."""
        bank = VoiceBank.from_kit(kit, song, self.rate, spread)
        score = Score.from_song(kit, song)
        prog = Program.build(bank, score, self._prog.tempo, self._metronome)
        with self._lock:
            old = self._mixer
            self._fade_all(old)
            if old.state.sounding():
                self._tails.append(old)
            t = self._song_seconds(float(self._pos)) if self._playing else self._stopped_at
            self.bank, self.score, self._prog = bank, score, prog
            self._mixer = Mixer(bank, engine="auto")
            if self._loop is not None and self._loop[1] >= len(score.block_steps):
                self._loop = None  # the looped blocks are gone
            t = min(max(t, 0.0), prog.length_s)
            if self._playing:
                self._switch(t)
            else:
                self._stopped_at = t
        return bank.errors

    @classmethod
    def for_song(cls, kit: Any, song: Any, rate: int = 44100, spread: float = 0.0,
                 **kwargs: Any) -> Transport:
        """A transport for ``song`` on ``kit``; ``transport.bank.errors`` lists the sounds
        that could not be loaded."""
        return cls(VoiceBank.from_kit(kit, song, rate, spread), Score.from_song(kit, song),
                   **kwargs)

    def refresh(self) -> None:
        """Re-derive the events after an edit of the song, the kit or a row's settings."""
        self._rebuild()

    def _rebuild(self, tempo: float | None = None, metronome: bool | None = None) -> None:
        tempo = self._prog.tempo if tempo is None else tempo
        metronome = self._metronome if metronome is None else metronome
        prog = Program.build(self.bank, self.score, tempo, metronome)  # the slow part
        with self._lock:
            old = self._prog
            self._prog = prog
            self._metronome = metronome
            if not self._playing or self._feed is None:
                if old.tmap.uniform and prog.tmap.uniform:
                    self._stopped_at *= old.tempo / prog.tempo
                else:  # the same place in the music (blocks' tempos may have changed)
                    self._stopped_at = prog.seconds(old.ticks(self._stopped_at))
                return
            feed = self._feed
            block = feed.block
            # Where the music stands, in ticks on the segment's own clock.
            ticks = old.clock_ticks(block, feed.clock(self._pos))
            u0 = prog.clock_seconds(block, ticks)
            new = Feed(prog, self._pos, u0, block, min_tick=feed.last_tick + 1,
                       song_min_tick=feed.song_min_tick, count_in=False)
            origin = feed.u0 + old.count_in_seconds(feed.count_in_tick)
            if feed.count_in and ticks < old.clock_ticks(block, origin):
                # Still counting in: the remaining clicks at the new tempo.
                origin_ticks = old.clock_ticks(block, origin)
                clicks = prog.count_in(prog.clock_seconds(block, origin_ticks),
                                       math.ceil(origin_ticks - 1e-6), feed.count_in_tick)
                clicks = clicks.take(np.nonzero(clicks.tick > feed.last_tick)[0])
                new.ev = Events.concat([clicks.shifted(new.shift), new.ev])
            self._feed = new
            self._history.append(new)

    # --- the stream ---------------------------------------------------------------------
    def render(self, frames: int) -> np.ndarray:
        """The next ``frames`` frames of the stream (what the device plays), float32."""
        return to_output(self.render_raw(frames), self.gain)

    def render_raw(self, frames: int) -> np.ndarray:
        """The next ``frames`` frames before the master gain and clip."""
        out = np.zeros((frames, 2), np.float32)
        with self._lock:
            feed = self._feed
            if feed is not None:
                feed.ensure(self._pos + frames)
                e = self._mixer.mix_into(out, self._pos, feed.ev, feed.e)
                feed.advanced(e)
                end = feed.end_sample
                if end is not None and self._pos + frames >= end and e >= len(feed.ev):
                    # The song is over: let the tails ring, stop at the end.
                    self._stopped_at = feed.length_u
                    self._playing = False
                    self._feed = None
            elif self._mixer.state.sounding():
                self._mixer.mix_into(out, self._pos, _NO_EVENTS, 0)
            if self._audition is not None:
                mixer, ev, e = self._audition
                e = mixer.mix_into(out, self._pos, ev, e)
                self._audition = (mixer, ev, e) if e < len(ev) or mixer.state.sounding() \
                    else None
            for tail in self._tails:
                tail.mix_into(out, self._pos, _NO_EVENTS, 0)
            self._tails = [t for t in self._tails if t.state.sounding()]
            self._pos += frames
        return out

    def audition(self, hitpoint: str, velocity: int = 100) -> bool:
        """Sound one stroke on ``hitpoint`` now (playing or not), as the kit editor's
        "hear it" key does. False when the hitpoint has no sound at that velocity."""
        with self._lock:
            ev = self.bank.events([_Hit(0.0, hitpoint, int(velocity))])
            if not len(ev):
                return False
            self._audition = (Mixer(self.bank, engine="auto"), ev.shifted(self._pos), 0)
            self._audition[0].warm()
        if self.output is not None:
            self.output.open()
            self.output.start()
        return True

    @property
    def auditioning(self) -> bool:
        return self._audition is not None

    def close(self) -> None:
        if self.output is not None:
            self.output.close()


_NO_EVENTS = Events.empty()


class _Hit:
    """One stroke for ``VoiceBank.events``: a time, a hitpoint, a velocity."""

    def __init__(self, time: float, hitpoint: str, velocity: int) -> None:
        self.time, self.hitpoint, self.velocity = time, hitpoint, velocity
