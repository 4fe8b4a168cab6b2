"""The MIDI inputs a kit may be plugged into, and opening one by name.

Two kinds: **raw devices** (``/dev/snd/midiC<card>D<device>``, read directly: no library,
works wherever ALSA's rawmidi driver is loaded) and **ALSA sequencer ports** through mido's
rtmidi backend (python-rtmidi, the optional ``[midi]`` extra: ``pip install
'drumtutor[midi]'``). Without python-rtmidi the listing says so and raw devices still work.

A port is named by its device path (``/dev/snd/midiC1D0``; any FIFO or character device path
is taken as raw) or by its sequencer name as ``midi-ports`` lists it.
"""
from __future__ import annotations

import contextlib
import glob
import importlib.util
import os
import queue
import time
from dataclasses import dataclass, field

import mido

from drumtutor.core.listen.rawmidi import Control, Gone, InputError, Note, RawInput

RAW_GLOB = "/dev/snd/midiC*D*"
# How often a sequencer port is looked for again (rtmidi says nothing when it vanishes).
SEQ_RECHECK_S = 0.5


@dataclass
class Listing:
    raw: list[str] = field(default_factory=list)
    sequencer: list[str] = field(default_factory=list)
    looked_at: list[str] = field(default_factory=list)  # what was searched, for "none found"
    notes: list[str] = field(default_factory=list)  # why a kind could not be listed

    @property
    def empty(self) -> bool:
        return not self.raw and not self.sequencer


def rtmidi_available() -> bool:
    return importlib.util.find_spec("rtmidi") is not None


def list_inputs(raw_glob: str = RAW_GLOB) -> Listing:
    out = Listing()
    out.raw = sorted(glob.glob(raw_glob))
    out.looked_at.append(f"raw MIDI devices {raw_glob}")
    if not rtmidi_available():
        out.notes.append("ALSA sequencer ports not listed: python-rtmidi is not installed "
                         "(pip install 'drumtutor[midi]')")
        return out
    out.looked_at.append("ALSA sequencer ports (python-rtmidi)")
    try:
        out.sequencer = list(dict.fromkeys(mido.get_input_names()))
    except Exception as exc:  # noqa: BLE001 - rtmidi's own errors (no sequencer ...): said
        out.notes.append(f"ALSA sequencer ports not listed: {type(exc).__name__}: {exc}")
    return out


def is_raw(port: str) -> bool:
    return port.startswith("/") or os.path.exists(port)


class SequencerInput:
    """A sequencer port through mido: the backend's thread stamps each message with the
    monotonic clock as it arrives and queues it; ``poll`` hands them over like
    ``RawInput.poll``. A port no longer listed is reported gone."""

    def __init__(self, name: str, clock=time.monotonic) -> None:
        if not rtmidi_available():
            raise InputError(f"{name}: sequencer ports need python-rtmidi (pip install "
                             "'drumtutor[midi]'); a raw device path works without it")
        self.name = name
        self.clock = clock
        self.queue: queue.SimpleQueue = queue.SimpleQueue()
        self.closed = False
        self.next_check = clock() + SEQ_RECHECK_S
        try:
            self.port = mido.open_input(name, callback=self._arrived)
        except Exception as exc:  # noqa: BLE001 - rtmidi's errors: one line naming the port
            raise InputError(f"{name}: cannot open the sequencer port: {exc}") from None

    def _arrived(self, msg) -> None:
        self.queue.put((self.clock(), msg))

    def poll(self, timeout: float) -> list:
        if self.closed:
            return []
        out = []
        try:
            out.append(self.queue.get(timeout=max(0.0, timeout)))
            while True:
                out.append(self.queue.get_nowait())
        except queue.Empty:
            pass
        events = [ev for t, msg in out if (ev := _event(t, msg)) is not None]
        now = self.clock()
        if now >= self.next_check:
            self.next_check = now + SEQ_RECHECK_S
            try:
                present = self.name in mido.get_input_names()
            except Exception:  # noqa: BLE001 - a sequencer that cannot list has lost the port
                present = False
            if not present:
                self.close()
                events.append(Gone(now, "the sequencer port went away"))
        return events

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            # A port already gone may fail to close: nothing is left to release then.
            with contextlib.suppress(Exception):
                self.port.close()


def _event(t: float, msg):
    if msg.type == "note_on":
        return Note(t, msg.channel, msg.note, msg.velocity, msg.velocity > 0)
    if msg.type == "note_off":
        return Note(t, msg.channel, msg.note, msg.velocity, False)
    if msg.type == "control_change":
        return Control(t, msg.channel, msg.control, msg.value)
    return None


def open_input(port: str, clock=time.monotonic):
    """The input named ``port``: a raw device path or a sequencer port name."""
    if is_raw(port):
        return RawInput(port, clock)
    return SequencerInput(port, clock)
