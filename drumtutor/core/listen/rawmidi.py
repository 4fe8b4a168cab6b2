"""MIDI bytes as a kit sends them, parsed into events; a raw MIDI device read directly.

The parser follows the MIDI 1.0 wire rules a drum module relies on:

* **running status**: a channel message may omit its status byte when it repeats the last
  one (kits send long runs of note-ons this way);
* **real-time bytes** (0xF8 clock, 0xFA..0xFC transport, 0xFE active sensing, 0xFF reset)
  may come anywhere, even between the data bytes of another message, and do not disturb it
  nor the running status;
* **SysEx** (0xF0 .. 0xF7) is skipped; one longer than ``MAX_SYSEX`` is reported once and
  the rest of it skipped (a flood cannot grow memory);
* a **note-on with velocity 0** is a note-off;
* a message cut short by the next status byte, or data bytes with no status, are counted
  (``Problems``) and dropped, never misread as a note;
* **active sensing**: once a device has sent 0xFE it promises to send something at least
  every 300 ms; when it falls silent longer (``SENSING_TIMEOUT``) it is reported gone.
"""
from __future__ import annotations

import errno
import os
import select
import stat
import time
from dataclasses import dataclass, field

from drumtutor.core.base.errors import DrumtutorError

NOTE_OFF, NOTE_ON, POLY_AT, CONTROL, PROGRAM, CHAN_AT, PITCH_BEND = range(0x8, 0xF)
# Data bytes a channel message carries, by its high nibble.
_DATA_LEN = {0x8: 2, 0x9: 2, 0xA: 2, 0xB: 2, 0xC: 1, 0xD: 1, 0xE: 2}
# System common messages: data bytes after the status (0xF4/0xF5 are undefined: none).
_COMMON_LEN = {0xF1: 1, 0xF2: 2, 0xF3: 1, 0xF4: 0, 0xF5: 0, 0xF6: 0}
CLOCK, START, CONTINUE, STOP, SENSING, RESET = 0xF8, 0xFA, 0xFB, 0xFC, 0xFE, 0xFF
MAX_SYSEX = 64 * 1024  # bytes: module dumps are a few KiB; longer is a stream gone wrong
SENSING_TIMEOUT = 0.3  # seconds, MIDI 1.0's active sensing rule


@dataclass(frozen=True)
class Note:
    """A note-on (``on``) or note-off; ``channel`` 0..15, ``time`` the reader's clock (s)."""

    time: float
    channel: int
    pitch: int
    velocity: int
    on: bool


@dataclass(frozen=True)
class Control:
    time: float
    channel: int
    control: int
    value: int


@dataclass(frozen=True)
class Gone:
    """The input went away (unplugged, closed, silent past its active sensing)."""

    time: float
    reason: str


@dataclass
class Problems:
    """What the parser dropped, counted (reported once at the end of a take)."""

    truncated: int = 0  # messages cut short by another status byte
    stray_data: int = 0  # data bytes with no status to belong to
    sysex: int = 0  # SysEx messages skipped
    sysex_too_long: int = 0  # of which longer than MAX_SYSEX
    other: int = 0  # well-formed messages a drum take does not use (program change ...)
    notes: list[str] = field(default_factory=list)

    def lines(self) -> list[str]:
        out = []
        if self.truncated:
            out.append(f"{self.truncated} MIDI message(s) cut short and dropped")
        if self.stray_data:
            out.append(f"{self.stray_data} stray MIDI data byte(s) dropped")
        if self.sysex_too_long:
            out.append(f"{self.sysex_too_long} SysEx message(s) longer than {MAX_SYSEX} "
                       "bytes skipped")
        return out


class Parser:
    """Feed bytes as they arrive (``feed(data, t)``); get the notes, controls and a
    ``Gone`` back. ``check(t)`` says when active sensing stopped without any byte."""

    def __init__(self) -> None:
        self.running: int | None = None  # the running status (a channel status byte)
        self.pending: list[int] = []  # data bytes of the message being read
        self.need = 0  # data bytes it needs
        self.common: int | None = None  # a system common message being read
        self.in_sysex = False
        self.sysex_len = 0
        self.sensing = False  # the device has sent active sensing: it must keep talking
        self.last_byte: float | None = None
        self.gone = False
        self.problems = Problems()

    def feed(self, data: bytes, t: float) -> list:
        out: list = []
        gone = self.check(t)
        if gone is not None:
            return [gone]
        if data:
            self.last_byte = t
        for b in data:
            if b >= 0xF8:  # real time: anywhere, changes nothing else
                if b == SENSING:
                    self.sensing = True
                elif b == RESET:
                    self._drop_partial()
                    self.running = None
                continue
            if b & 0x80:
                self._status(b)
                continue
            # a data byte
            if self.in_sysex:
                self.sysex_len += 1
                if self.sysex_len == MAX_SYSEX + 1:
                    self.problems.sysex_too_long += 1
                continue
            if self.common is not None:
                self.pending.append(b)
                if len(self.pending) >= self.need:
                    self.common, self.pending = None, []
                    self.problems.other += 1
                continue
            if self.running is None:
                self.problems.stray_data += 1
                continue
            self.pending.append(b)
            if len(self.pending) == self.need:
                ev = self._message(self.running, self.pending, t)
                self.pending = []
                if ev is not None:
                    out.append(ev)
        return out

    def check(self, t: float) -> Gone | None:
        """A ``Gone`` when the device promised active sensing and has been silent for more
        than ``SENSING_TIMEOUT`` at time ``t`` (once)."""
        if self.gone or not self.sensing or self.last_byte is None:
            return None
        if t - self.last_byte > SENSING_TIMEOUT:
            self.gone = True
            return Gone(t, f"silent for {(t - self.last_byte) * 1000:.0f} ms after active "
                           "sensing (the kit was switched off or unplugged)")
        return None

    def finish(self) -> None:
        """The stream ended: a message still being read is cut short."""
        self._drop_partial()

    def _drop_partial(self) -> None:
        if self.pending or self.common is not None and self.need:
            self.problems.truncated += 1
        self.pending, self.common = [], None
        self.in_sysex = False

    def _status(self, b: int) -> None:
        if self.in_sysex:
            self.in_sysex = False
            if b == 0xF7:  # its end
                return
            # any other status ends a SysEx too (MIDI 1.0); the status is read below
        elif b == 0xF7:  # an end with no start
            self.problems.stray_data += 1
            return
        if self.pending or (self.common is not None and self.need):
            self.problems.truncated += 1
        self.pending, self.common = [], None
        if b == 0xF0:
            self.in_sysex, self.sysex_len = True, 0
            self.problems.sysex += 1
            self.running = None
        elif b >= 0xF1:  # system common: clears running status
            self.running = None
            self.need = _COMMON_LEN.get(b, 0)
            if self.need:
                self.common = b
            else:
                self.problems.other += 1
        else:
            self.running = b
            self.need = _DATA_LEN[b >> 4]

    def _message(self, status: int, data: list[int], t: float):
        kind, ch = status >> 4, status & 0x0F
        if kind == NOTE_ON:
            return Note(t, ch, data[0], data[1], data[1] > 0)
        if kind == NOTE_OFF:
            return Note(t, ch, data[0], data[1], False)
        if kind == CONTROL:
            return Control(t, ch, data[0], data[1])
        self.problems.other += 1
        return None


class InputError(DrumtutorError):
    """An input that cannot be opened or read; ``str()`` is one line naming it."""


def encode_note(pitch: int, velocity: int, channel: int = 9) -> bytes:
    """A note-on as a kit sends it (for tests, the benchmark and learn-mode prompts)."""
    return bytes((0x90 | channel, pitch & 0x7F, velocity & 0x7F))


class RawInput:
    """A raw MIDI device (or a FIFO standing in for one) read with ``os.read``.

    ``poll(timeout)`` waits at most ``timeout`` seconds for bytes and returns their events,
    each stamped with the monotonic clock at the read (a kit sends no time: the arrival is
    the hit's time, within the wait's granularity). A device that is unplugged (ENODEV,
    EIO), a FIFO whose writer closed, or one whose active sensing stops gives one ``Gone``.
    """

    READ_SIZE = 4096

    def __init__(self, path: str, clock=time.monotonic) -> None:
        self.path = path
        self.clock = clock
        self.parser = Parser()
        self.closed = False
        try:
            st = os.stat(path)
            if stat.S_ISFIFO(st.st_mode):
                # A FIFO has no data and reads as ended until its writer opens it: wait
                # for the writer here (a real device opens at once).
                self.fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
                os.set_blocking(self.fd, False)
            elif stat.S_ISCHR(st.st_mode):
                self.fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
            else:
                raise InputError(f"{path}: not a MIDI device (a character device such as "
                                 "/dev/snd/midiC1D0, or a FIFO)")
        except FileNotFoundError:
            raise InputError(f"{path}: no such MIDI device") from None
        except PermissionError:
            raise InputError(f"{path}: permission denied (is the user in the 'audio' "
                             "group?)") from None
        except OSError as exc:
            raise InputError(f"{path}: cannot open: {exc.strerror or exc}") from None

    def poll(self, timeout: float) -> list:
        if self.closed:
            return []
        try:
            ready, _, _ = select.select([self.fd], [], [], max(0.0, timeout))
        except (OSError, ValueError) as exc:
            return self._gone(f"cannot wait for input: {exc}")
        now = self.clock()
        if not ready:
            gone = self.parser.check(now)
            return [gone] if gone else []
        try:
            data = os.read(self.fd, self.READ_SIZE)
        except BlockingIOError:
            return []
        except OSError as exc:
            if exc.errno in (errno.ENODEV, errno.EIO, errno.ENXIO, errno.EBADF):
                return self._gone(f"the device went away ({exc.strerror})")
            return self._gone(f"cannot read: {exc.strerror or exc}")
        if not data:
            return self._gone("the device was closed")
        return self.parser.feed(data, now)

    def _gone(self, reason: str) -> list:
        self.parser.finish()
        self.close()
        return [Gone(self.clock(), reason)]

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            try:
                os.close(self.fd)
            except OSError:
                pass


