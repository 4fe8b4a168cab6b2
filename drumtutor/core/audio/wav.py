"""16-bit PCM WAV encoding (stdlib ``wave``): the same samples always give the same bytes."""
from __future__ import annotations

import io
import wave

import numpy as np


def pcm16(x: np.ndarray) -> np.ndarray:
    """float samples in [-1, 1] to int16: clipped, scaled by 32767, rounded to nearest
    (half to even). Works in float32, in place on one copy: minutes of stereo are ~30 M
    samples and the conversion should not cost more than the mix."""
    y = np.array(x, dtype=np.float32)
    np.clip(y, -1.0, 1.0, out=y)
    np.multiply(y, np.float32(32767.0), out=y)
    np.rint(y, out=y)
    return y.astype("<i2")


def wav_bytes(x: np.ndarray, rate: int) -> bytes:
    """A whole WAV file from float samples, shape (n,) mono or (n, channels)."""
    x = np.asarray(x)
    channels = 1 if x.ndim == 1 else x.shape[1]
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(2)
        w.setframerate(int(rate))
        w.writeframes(pcm16(x).tobytes())
    return buf.getvalue()
