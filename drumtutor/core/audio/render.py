"""Offline render: a whole song, or one block looped, to float samples or a 16-bit WAV.

The file holds the tail of the last sounds. Same song, same bytes: the synthesis, the
decoding and the mix are deterministic and the WAV header holds no date.

A WAV is streamed (``render_to_wav``): mixed, limited, converted and written one block of
``STREAM_BLOCK`` frames at a time into a temp file that replaces the target at the end, so
memory does not grow with the song; the mixer is the numpy one (``drumtutor.core.audio.npmix``,
the same samples as the live stream's numba kernel), so a file render never loads numba.
"""
from __future__ import annotations

import wave
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drumtutor.core.audio.mixer import Events, Mixer, VoiceBank
from drumtutor.core.audio.schedule import Program, Score
from drumtutor.core.audio.wav import pcm16, wav_bytes
from drumtutor.core.base import limits
from drumtutor.core.base.atomic import atomic_writer, write_bytes_atomic

# Master gain before the 16-bit conversion, and the soft knee above which peaks are bent
# smoothly towards full scale instead of clipping (only loud unisons of several hard
# strokes get there; below the knee the output is linear).
MASTER_GAIN = 0.6
KNEE = 0.9
PROGRESS_BLOCK_S = 1.0
STREAM_BLOCK = 32768  # frames mixed and written at a time (~0.75 s, 256 KiB of float32)


@dataclass
class Rendered:
    audio: np.ndarray  # float32[n, 2], before the master gain
    rate: int
    song_start: int  # sample where the song (after any count-in or pre-roll) begins

    @property
    def seconds(self) -> float:
        return self.audio.shape[0] / self.rate


def render_events(bank: VoiceBank, score: Score, tempo: float | None = None,
                  block: int | None = None, loops: int = 1, metronome: bool = False,
                  count_in: bool = False) -> tuple[Events, int, int]:
    """The events of a render from sample 0, the sample where the music starts and the
    sample where it ends (the render goes on while the last sounds ring)."""
    prog = Program.build(bank, score, tempo, metronome)
    if loops < 1:
        raise ValueError("loops must be at least 1")
    if block is None and loops == 1:
        ev = prog.song
        music_s = prog.length_s
    else:  # one block (None: the whole song) played ``loops`` times
        ev = Events.concat(prog.loop_pass(block, k) for k in range(loops))
        music_s = loops * prog.block_events(block)[1]
    if count_in:  # a bar of the first block played, in its meter and at its tempo
        first = 0 if block is None else prog.span(block)[0]
        ev = Events.concat([prog.count_in(song_tick=first), ev])
    # Whatever sounds before the music's time 0 (the count-in, or a -1/3 offset on the very
    # first step) moves the render's start earlier: shift all by a whole number of samples.
    start = max(0, -int(ev.onset.min())) if len(ev) else 0
    return ev.shifted(start), start, start + int(np.rint(music_s * bank.rate))


def render(bank: VoiceBank, score: Score, tempo: float | None = None, block: int | None = None,
           loops: int = 1, metronome: bool = False, count_in: bool = False,
           progress: Callable[[int, int], None] | None = None) -> Rendered:
    events, start, end = render_events(bank, score, tempo, block, loops, metronome, count_in)
    mixer = Mixer(bank, engine="numpy")
    total = max(end, mixer.end_of(events))
    # Refused before the buffer is allocated (float32 stereo: 8 bytes a frame).
    limits.check_seconds(total / bank.rate, limits.MAX_AUDIO_SECONDS, "the audio",
                         where="render")
    step = int(PROGRESS_BLOCK_S * bank.rate) if progress else total
    out = np.zeros((total, 2), np.float32)
    e = 0
    for a in range(0, total, max(step, 1)):
        e = mixer.mix_into(out[a:a + step], a, events, e)
        if progress:
            progress(min(a + step, total), total)
    return Rendered(out, bank.rate, start)


@dataclass
class Written:
    """What ``render_to_wav`` wrote."""

    frames: int
    rate: int
    song_start: int
    nbytes: int

    @property
    def seconds(self) -> float:
        return self.frames / self.rate


def render_to_wav(path: str | Path, bank: VoiceBank, score: Score, tempo: float | None = None,
                  block: int | None = None, loops: int = 1, metronome: bool = False,
                  count_in: bool = False,
                  progress: Callable[[int, int], None] | None = None,
                  gain: float = MASTER_GAIN, block_frames: int = STREAM_BLOCK) -> Written:
    """``render`` then ``write_wav``, the same bytes, streamed: one block of
    ``block_frames`` frames in memory at a time. ``path`` is replaced atomically."""
    events, start, end = render_events(bank, score, tempo, block, loops, metronome, count_in)
    mixer = Mixer(bank, engine="numpy")
    total = max(end, mixer.end_of(events))
    # Streamed (memory stays flat), but the file grows 172 KiB a second: refused up front.
    limits.check_seconds(total / bank.rate, limits.MAX_WAV_SECONDS, "the audio",
                         where="render")
    buf = np.zeros((block_frames, 2), np.float32)
    with atomic_writer(path) as fh:
        with wave.open(fh, "wb") as w:
            w.setnchannels(2)
            w.setsampwidth(2)
            w.setframerate(int(bank.rate))
            w.setnframes(total)  # known up front: the header is written once, never patched
            e = 0
            for a in range(0, total, block_frames):
                part = buf[:min(block_frames, total - a)]
                part[:] = 0.0
                e = mixer.mix_into(part, a, events, e)
                w.writeframesraw(pcm16(to_output(part, gain)).tobytes())
                if progress:
                    progress(min(a + block_frames, total), total)
        nbytes = fh.tell()
    return Written(total, bank.rate, start, nbytes)


def to_output(audio: np.ndarray, gain: float = MASTER_GAIN, knee: float = KNEE) -> np.ndarray:
    """Master gain, then a soft limit: identity up to ``knee``, a tanh curve from there
    that approaches full scale and never passes it (what goes to the file or the device)."""
    out = np.multiply(audio, np.float32(gain), dtype=np.float32)
    mag = np.abs(out)
    loud = mag > knee
    if loud.any():
        room = 1.0 - knee
        bent = knee + room * np.tanh((mag[loud] - knee) / room)
        out[loud] = np.copysign(bent, out[loud]).astype(np.float32)
    return out


def write_wav(path: str | Path, rendered: Rendered, gain: float = MASTER_GAIN) -> int:
    """Write 16-bit stereo atomically; returns the number of bytes."""
    data = wav_bytes(to_output(rendered.audio, gain), rendered.rate)
    write_bytes_atomic(path, data)
    return len(data)
