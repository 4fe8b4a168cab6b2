"""The live sound device: a miniaudio playback stream that pulls frames from a source.

Opening: with ``DRUMTUTOR_AUDIO=null`` (or ``backend="null"``) the NULL backend is used
straight away. Otherwise the real backends are tried (PulseAudio, then ALSA, then JACK);
when none opens, the NULL backend plays silently at real-time pace and a notice says so
once. ALSA writes its C-level complaints straight to file descriptor 2 when there is no
card; during probing that descriptor points at /dev/null, and once libasound is loaded its
error handler is replaced by a silent one, so nothing reaches the terminal (or the TUI
drawn on it).

The clock: ``frames_played()`` is the number of frames handed to the device minus the
device's buffer (its latency), advanced smoothly between callbacks by the wall clock and
never past what was handed over.
"""
from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import threading
import time
from collections.abc import Callable, Iterator

import miniaudio
import numpy as np

from drumtutor.core.base.errors import AudioError

ENV_VAR = "DRUMTUTOR_AUDIO"
NO_DEVICE_NOTICE = "no audio device: playing silently"
REAL_BACKENDS = (miniaudio.Backend.PULSEAUDIO, miniaudio.Backend.ALSA, miniaudio.Backend.JACK)

Source = Callable[[int], np.ndarray]  # frames wanted -> float32[frames, 2]

_alsa_handler = None  # kept alive: libasound holds a pointer to it
_notice_lock = threading.Lock()
_notice_given = False


@contextlib.contextmanager
def _quiet_stderr_fd() -> Iterator[None]:
    """Point fd 2 at /dev/null for the duration (C libraries write there directly)."""
    try:
        saved = os.dup(2)
    except OSError:
        yield
        return
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 2)
        finally:
            os.close(devnull)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def silence_alsa() -> bool:
    """Replace libasound's error handler by one that prints nothing. True when done."""
    global _alsa_handler
    if _alsa_handler is not None:
        return True
    name = ctypes.util.find_library("asound")
    if not name:
        return False
    try:
        lib = ctypes.CDLL(name)
    except OSError:
        return False
    proto = ctypes.CFUNCTYPE(None, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_int,
                             ctypes.c_char_p)
    handler = proto(lambda *args: None)
    try:
        lib.snd_lib_error_set_handler(handler)
    except AttributeError:
        return False
    _alsa_handler = handler
    return True


def _notice_once(notify: Callable[[str], None] | None) -> None:
    global _notice_given
    with _notice_lock:
        if _notice_given:
            return
        _notice_given = True
    if notify is not None:
        notify(NO_DEVICE_NOTICE)


def reset_notice() -> None:
    """Let the next silent start say its notice again (tests, a new session)."""
    global _notice_given
    with _notice_lock:
        _notice_given = False


class AudioOutput:
    """A started-on-demand playback stream at ``rate`` Hz, stereo float32."""

    def __init__(self, source: Source, rate: int = 44100, buffer_ms: int = 30,
                 backend: str | None = None, notify: Callable[[str], None] | None = None):
        self.source = source
        self.rate = rate
        self.buffer_ms = buffer_ms
        self.notify = notify
        self._want = (backend or os.environ.get(ENV_VAR, "")).strip().lower() or None
        self._device: miniaudio.PlaybackDevice | None = None
        self._lock = threading.Lock()
        self._handed = 0  # frames given to the device so far
        self._last_wall = 0.0
        self._last_handed = 0
        self.backend = ""
        self.silent = False
        self.error: BaseException | None = None

    # --- opening ------------------------------------------------------------------------
    def _make(self, backends: list[miniaudio.Backend]) -> miniaudio.PlaybackDevice:
        return miniaudio.PlaybackDevice(
            output_format=miniaudio.SampleFormat.FLOAT32, nchannels=2, sample_rate=self.rate,
            buffersize_msec=self.buffer_ms, backends=backends, app_name="drumtutor")

    def open(self) -> None:
        if self._device is not None:
            return
        dev = None
        if self._want != "null":
            with _quiet_stderr_fd():
                silence_alsa()
                for b in REAL_BACKENDS:
                    try:
                        dev = self._make([b])
                        break
                    except miniaudio.MiniaudioError:
                        continue
        if dev is None:
            try:
                dev = self._make([miniaudio.Backend.NULL])
            except miniaudio.MiniaudioError as exc:
                raise AudioError(f"cannot open even the silent audio output: {exc}") from None
            self.silent = True
            _notice_once(self.notify)
        self._device = dev
        self.backend = dev.backend

    def start(self) -> None:
        self.open()
        assert self._device is not None
        if self._device.running:
            return
        gen = self._generator()
        next(gen)
        self._device.start(gen)

    def stop(self) -> None:
        if self._device is not None:
            self._device.stop()

    def close(self) -> None:
        if self._device is not None:
            self._device.close()
            self._device = None

    @property
    def running(self) -> bool:
        return self._device is not None and self._device.running

    # --- streaming ----------------------------------------------------------------------
    def _generator(self):
        frames = yield b""
        while True:
            try:
                buf = self.source(frames)
                out = np.ascontiguousarray(np.clip(buf, -1.0, 1.0), dtype=np.float32)
            except Exception as exc:  # noqa: BLE001 - an escape would kill the C stream
                self.error = exc
                out = np.zeros((frames, 2), np.float32)
            with self._lock:
                self._handed += frames
                self._last_handed = self._handed
                self._last_wall = time.perf_counter()
            frames = yield out

    @property
    def latency_frames(self) -> int:
        return int(self.rate * self.buffer_ms / 1000)

    def frames_handed(self) -> int:
        with self._lock:
            return self._handed

    def frames_played(self) -> float:
        """Frames that have reached the speaker, by the device clock (see module doc)."""
        with self._lock:
            handed, wall = self._last_handed, self._last_wall
        if handed == 0:
            return 0.0
        since = (time.perf_counter() - wall) * self.rate if self.running else 0.0
        played = handed - self.latency_frames + since
        return float(min(max(played, 0.0), handed))
