"""Sound files to mixer-ready arrays: decoded once, at the output rate, stereo float32.

miniaudio's decoders read WAV, FLAC, OGG (Vorbis) and MP3 and convert the sample rate. We
ask for the file's own channel count (mono stays mono, anything wider is down-mixed to
stereo by miniaudio), then lay mono out on both channels ourselves so the mixing kernel only
ever sees one layout: ``float32[n, 2]``. A mono sound played at centre pan reaches both
channels at full gain.

Decoded sounds are cached by (absolute path, mtime, size, rate): editing a sound on disk
re-reads it, replaying the same kit does not.
"""
from __future__ import annotations

import threading
from dataclasses import dataclass
from pathlib import Path

import miniaudio
import numpy as np

from drumtutor.core.base import limits
from drumtutor.core.base.errors import AudioError

SUPPORTED_SUFFIXES = (".wav", ".flac", ".ogg", ".mp3")
OUTPUT_RATES = (44100, 48000)


@dataclass(frozen=True)
class Sound:
    """A decoded sound: ``data`` is float32[n, 2] at ``rate``."""

    path: Path
    rate: int
    data: np.ndarray

    @property
    def frames(self) -> int:
        return int(self.data.shape[0])


_cache: dict[tuple[str, int, int, int], Sound] = {}
_cache_lock = threading.Lock()


def clear_cache() -> None:
    with _cache_lock:
        _cache.clear()


def _channels(path: Path) -> int:
    try:
        return int(miniaudio.get_file_info(str(path)).nchannels)
    except miniaudio.MiniaudioError:
        # Some valid files (e.g. an OGG the info probe rejects) still decode; let the
        # decoder have the last word, as stereo.
        return 2


def _seconds(path: Path) -> float | None:
    """The file's length from its header, before decoding (None when it does not say)."""
    try:
        info = miniaudio.get_file_info(str(path))
    except (miniaudio.MiniaudioError, OSError, ValueError):
        return None
    if info.sample_rate <= 0 or info.num_frames <= 0:
        return None
    return info.num_frames / info.sample_rate


def _streamed_seconds(path: Path, rate: int) -> float | None:
    """For a file whose header has no length: decode in chunks, stopping just past the
    limit, so a small file cannot expand to gigabytes."""
    cap = int(limits.MAX_SOUND_SECONDS * rate) + 1
    frames = 0
    try:
        for chunk in miniaudio.stream_file(str(path), nchannels=1, sample_rate=rate,
                                           frames_to_read=65536):
            frames += len(chunk)
            if frames > cap:
                break
    except (miniaudio.MiniaudioError, OSError, ValueError):
        return None  # the decoder below reports it
    return frames / rate


def load_sound(path: str | Path, rate: int = 44100, where: str | None = None) -> Sound:
    """Decode one file to the mixer layout. Raises ``AudioError`` naming the file and
    ``where`` (e.g. "hitpoint snare/head") when it is missing, unsupported or corrupt."""
    path = Path(path)
    if rate not in OUTPUT_RATES:
        raise AudioError(f"output rate must be 44100 or 48000, not {rate}", path, where)
    try:
        st = path.stat()
    except FileNotFoundError:
        raise AudioError("sound file not found", path, where) from None
    except OSError as exc:
        raise AudioError(f"cannot read sound file: {exc.strerror}", path, where) from None
    if not path.is_file():
        raise AudioError("sound path is not a file", path, where)
    key = (str(path.resolve()), st.st_mtime_ns, st.st_size, rate)
    with _cache_lock:
        hit = _cache.get(key)
    if hit is not None:
        return hit
    if path.suffix.lower() not in SUPPORTED_SUFFIXES:
        raise AudioError(
            f"unsupported sound format {path.suffix or '(none)'}; use WAV, FLAC, OGG or MP3",
            path, where)
    if st.st_size > limits.MAX_SOUND_BYTES:
        raise AudioError(f"sound file too large ({st.st_size / limits.MiB:.1f} MiB, at most "
                         f"{limits.MAX_SOUND_BYTES // limits.MiB} MiB)", path, where)
    nch = 1 if _channels(path) == 1 else 2
    seconds = _seconds(path)
    if seconds is None:
        seconds = _streamed_seconds(path, rate)
    if seconds is not None and seconds > limits.MAX_SOUND_SECONDS:
        raise AudioError(f"sound too long ({seconds:.1f} s, at most "
                         f"{limits.MAX_SOUND_SECONDS:g} s a sample)", path, where)
    try:
        decoded = miniaudio.decode_file(
            str(path), output_format=miniaudio.SampleFormat.FLOAT32, nchannels=nch,
            sample_rate=rate)
    except miniaudio.MiniaudioError:
        raise AudioError("cannot decode sound file (corrupt or not audio)", path, where) from None
    raw = np.frombuffer(decoded.samples, dtype=np.float32)
    if raw.size == 0:
        raise AudioError("sound file holds no samples", path, where)
    frames = raw.reshape(-1, nch)
    data = np.repeat(frames, 2, axis=1) if nch == 1 else frames.copy()
    data = np.ascontiguousarray(data, dtype=np.float32)
    data.flags.writeable = False
    sound = Sound(path, rate, data)
    with _cache_lock:
        _cache[key] = sound
    return sound


def sound_from_array(samples: np.ndarray, rate: int, name: str = "<generated>") -> Sound:
    """Wrap generated samples (mono (n,) or (n, 2)) in the mixer layout."""
    x = np.asarray(samples, dtype=np.float32)
    data = np.repeat(x[:, None], 2, axis=1) if x.ndim == 1 else x[:, :2]
    data = np.ascontiguousarray(data, dtype=np.float32)
    data.flags.writeable = False
    return Sound(Path(name), rate, data)
