"""The mixer's voice state: plain arrays carried from one block to the next.

Kept apart from the numba kernel so the numpy mixer (``drumtutor.core.audio.npmix``), which renders
files, can use it without loading numba (whose import alone costs ~150 MiB of memory).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

FREE, PLAYING, FADING = 0, 1, 2


@dataclass
class VoiceState:
    """Voices carried across blocks. ``counters[0]`` numbers voice starts (age order)."""

    state: np.ndarray
    sound: np.ndarray
    pos: np.ndarray
    seq: np.ndarray
    off_by: np.ndarray
    fade_left: np.ndarray
    fade_scale: np.ndarray
    gain_l: np.ndarray
    gain_r: np.ndarray
    counters: np.ndarray

    @classmethod
    def new(cls, max_voices: int) -> VoiceState:
        cap = 2 * max_voices
        return cls(
            state=np.zeros(cap, np.int8), sound=np.zeros(cap, np.int32),
            pos=np.zeros(cap, np.int64), seq=np.zeros(cap, np.int64),
            off_by=np.full(cap, -1, np.int32), fade_left=np.zeros(cap, np.int64),
            fade_scale=np.ones(cap, np.float64), gain_l=np.zeros(cap, np.float32),
            gain_r=np.zeros(cap, np.float32), counters=np.zeros(1, np.int64),
        )

    def playing(self) -> int:
        return int(np.count_nonzero(self.state == PLAYING))

    def sounding(self) -> int:
        return int(np.count_nonzero(self.state != FREE))

    def copy(self) -> VoiceState:
        return VoiceState(*(getattr(self, f).copy() for f in self.__dataclass_fields__))
