"""AIFF / AIFF-C (uncompressed) sound files to WAV bytes, for kits that ship AIFF samples
(Hydrogen's BJA_Pacific). Our decoder (miniaudio) reads WAV, FLAC, OGG and MP3 only.

Layout (Apple's AIFF 1.3): a ``FORM`` chunk of type ``AIFF`` or ``AIFC`` holding a ``COMM``
chunk (channels, frames, bits per sample, rate as an 80-bit IEEE extended float) and an
``SSND`` chunk (offset, block size, then big-endian signed PCM). AIFF-C is accepted with
the compressions ``NONE`` (big-endian) and ``sowt`` (little-endian).
"""
from __future__ import annotations

import io
import math
import struct
import wave

import numpy as np


class AiffError(ValueError):
    pass


def _extended(b: bytes) -> float:
    exp = ((b[0] & 0x7F) << 8) | b[1]
    mant = int.from_bytes(b[2:10], "big")
    if exp == 0 and mant == 0:
        return 0.0
    sign = -1.0 if b[0] & 0x80 else 1.0
    return sign * math.ldexp(mant, exp - 16383 - 63)


def to_wav(data: bytes) -> bytes:
    """The same samples as a PCM WAV file (8-bit becomes 16-bit; the rate rounded)."""
    if len(data) < 12 or data[:4] != b"FORM" or data[8:12] not in (b"AIFF", b"AIFC"):
        raise AiffError("not an AIFF file")
    aifc = data[8:12] == b"AIFC"
    pos, comm, ssnd = 12, None, None
    while pos + 8 <= len(data):
        cid, size = data[pos:pos + 4], struct.unpack(">I", data[pos + 4:pos + 8])[0]
        body = data[pos + 8:pos + 8 + size]
        if cid == b"COMM":
            comm = body
        elif cid == b"SSND":
            ssnd = body
        pos += 8 + size + (size & 1)
    if comm is None or ssnd is None or len(comm) < 18 or len(ssnd) < 8:
        raise AiffError("AIFF without its COMM or SSND chunk")
    channels, frames, bits = struct.unpack(">hIh", comm[:8])
    rate = _extended(comm[8:18])
    little = False
    if aifc:
        kind = comm[18:22]
        if kind == b"sowt":
            little = True
        elif kind not in (b"NONE", b""):
            raise AiffError(f"compressed AIFF-C ({kind.decode('latin-1')!r}) is not supported")
    if channels < 1 or bits not in (8, 16, 24, 32) or not 1000 <= rate <= 384000:
        raise AiffError(f"unsupported AIFF ({channels} channels, {bits} bits, {rate:g} Hz)")
    offset = struct.unpack(">I", ssnd[:4])[0]
    width = bits // 8
    pcm = ssnd[8 + offset:8 + offset + frames * channels * width]
    n = len(pcm) // (channels * width)
    pcm = pcm[:n * channels * width]
    if width == 1:  # AIFF 8-bit is signed; write 16-bit
        out = (np.frombuffer(pcm, np.int8).astype("<i2") << 8).tobytes()
        width = 2
    elif little:
        out = pcm
    else:
        a = np.frombuffer(pcm, np.uint8).reshape(-1, width)
        out = a[:, ::-1].tobytes()
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(width)
        w.setframerate(round(rate))
        w.writeframes(out)
    return buf.getvalue()
