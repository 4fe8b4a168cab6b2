"""Shared test material: impulse and constant sounds, plain strokes."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drumtutor.core.audio.samples import Sound, sound_from_array
from drumtutor.core.audio.wav import wav_bytes

RATE = 44100


@dataclass(frozen=True)
class S:
    """A stroke as the mixer reads it (the timeline's Stroke has the same fields)."""

    time: float
    hitpoint: str
    velocity: int = 128
    role: str = ""
    limb: str | None = None


def impulse(value: float = 1.0, length: int = 64, rate: int = RATE) -> Sound:
    x = np.zeros(length, np.float32)
    x[0] = value
    return sound_from_array(x, rate, f"impulse-{value}")


def constant(value: float, length: int, lead: int = 0, rate: int = RATE) -> Sound:
    x = np.full(length, value, np.float32)
    x[:lead] = 0.0
    return sound_from_array(x, rate, f"const-{value}-{length}-{lead}")


def write_impulse_wav(path: Path, value: float = 0.5, length: int = 32, rate: int = RATE) -> Path:
    x = np.zeros(length, np.float32)
    x[0] = value
    path.write_bytes(wav_bytes(x, rate))
    return path


def onsets(channel: np.ndarray) -> list[int]:
    return [int(i) for i in np.nonzero(channel)[0]]
