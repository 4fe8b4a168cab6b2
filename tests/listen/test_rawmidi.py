"""The MIDI byte-stream parser and the raw device reader (a FIFO standing in for one)."""
from __future__ import annotations

import os
import threading

import pytest

from drumtutor.core.listen.rawmidi import (
    MAX_SYSEX,
    SENSING_TIMEOUT,
    Control,
    Gone,
    InputError,
    Note,
    Parser,
    RawInput,
)


def notes(events):
    return [(e.channel, e.pitch, e.velocity, e.on) for e in events if isinstance(e, Note)]


def test_plain_notes_and_running_status():
    p = Parser()
    # note-on 38 vel 100, then running status: 42 vel 64, 36 vel 0 (a note-off)
    ev = p.feed(bytes([0x99, 38, 100, 42, 64, 36, 0]), 1.5)
    assert notes(ev) == [(9, 38, 100, True), (9, 42, 64, True), (9, 36, 0, False)]
    assert all(e.time == 1.5 for e in ev)


def test_running_status_across_reads():
    p = Parser()
    assert notes(p.feed(bytes([0x99, 38]), 0.0)) == []
    assert notes(p.feed(bytes([100, 40]), 0.1)) == [(9, 38, 100, True)]
    assert notes(p.feed(bytes([90]), 0.2)) == [(9, 40, 90, True)]


def test_real_time_bytes_inside_a_message_change_nothing():
    p = Parser()
    stream = bytes([0xF8, 0x99, 0xFE, 38, 0xF8, 0xFA, 100, 0xFC, 42, 0xF8, 80])
    assert notes(p.feed(stream, 0.0)) == [(9, 38, 100, True), (9, 42, 80, True)]
    assert p.problems.truncated == 0 and p.problems.stray_data == 0


def test_note_off_and_controls():
    p = Parser()
    ev = p.feed(bytes([0x89, 38, 64, 0xB9, 4, 127, 0xC9, 5, 0xB9, 4, 0]), 0.0)
    assert notes(ev) == [(9, 38, 64, False)]
    assert [(c.control, c.value) for c in ev if isinstance(c, Control)] == [(4, 127), (4, 0)]
    assert p.problems.other == 1  # the program change


def test_sysex_is_skipped_and_clears_running_status():
    p = Parser()
    ev = p.feed(bytes([0x99, 38, 100, 0xF0, 0x41, 0x10, 0x42, 0x12, 0xF7, 40, 50,
                       0x99, 42, 60]), 0.0)
    # after the SysEx there is no running status: 40 50 are stray, not a note
    assert notes(ev) == [(9, 38, 100, True), (9, 42, 60, True)]
    assert p.problems.sysex == 1 and p.problems.stray_data == 2


def test_sysex_ended_by_a_status_byte():
    p = Parser()
    assert notes(p.feed(bytes([0xF0, 1, 2, 3, 0x99, 38, 100]), 0.0)) == [(9, 38, 100, True)]


def test_sysex_flood_is_bounded_and_reported_once():
    p = Parser()
    flood = bytes([0xF0]) + bytes([0x55]) * (3 * MAX_SYSEX)
    assert p.feed(flood, 0.0) == []
    assert p.feed(bytes([0xF7, 0x99, 38, 100]), 0.1)[0].pitch == 38
    assert p.problems.sysex_too_long == 1
    assert p.pending == []  # nothing of the flood was kept
    assert any("SysEx" in line for line in p.problems.lines())


def test_truncated_message_is_dropped_not_misread():
    p = Parser()
    # a note-on cut after its pitch by another note-on; a control cut by a SysEx
    ev = p.feed(bytes([0x99, 38, 0x99, 42, 70, 0xB9, 4, 0xF0, 0xF7]), 0.0)
    assert notes(ev) == [(9, 42, 70, True)]
    assert p.problems.truncated == 2
    p.feed(bytes([0x99, 36]), 0.0)
    p.finish()  # the stream ended mid-message
    assert p.problems.truncated == 3
    assert "3 MIDI message(s) cut short and dropped" in p.problems.lines()


def test_data_without_status_and_system_common():
    p = Parser()
    ev = p.feed(bytes([38, 100, 0xF2, 1, 2, 0xF3, 5, 0x99, 38, 100]), 0.0)
    assert notes(ev) == [(9, 38, 100, True)]
    assert p.problems.stray_data == 2 and p.problems.other == 2


def test_active_sensing_timeout_reports_gone_once():
    p = Parser()
    assert p.check(10.0) is None  # no sensing promised: silence is fine
    p.feed(bytes([0xFE]), 1.0)
    assert p.check(1.0 + SENSING_TIMEOUT - 0.01) is None
    p.feed(bytes([0xFE]), 1.25)
    assert p.check(1.25 + SENSING_TIMEOUT - 0.01) is None
    gone = p.check(1.25 + SENSING_TIMEOUT + 0.05)
    assert isinstance(gone, Gone) and "active sensing" in gone.reason
    assert p.check(5.0) is None  # said once


def test_thousands_of_events_parse_in_one_feed():
    p = Parser()
    n = 100_000  # a second of a hostile stream at 10^5 events a second
    data = bytes([0x99]) + bytes([38, 100]) * n
    ev = p.feed(data, 0.0)
    assert len(ev) == n and ev[-1].pitch == 38


# ---- the raw reader on a FIFO -------------------------------------------------------------


def _writer(path, chunks, opened: threading.Event):
    fd = os.open(path, os.O_WRONLY)
    opened.set()
    for c in chunks:
        os.write(fd, c)
    os.close(fd)


def test_raw_input_reads_a_fifo_until_the_writer_leaves(tmp_path):
    dev = tmp_path / "midiC9D0"
    os.mkfifo(dev)
    opened = threading.Event()
    t = threading.Thread(target=_writer, args=(dev, [bytes([0x99, 38, 100]),
                                                      bytes([42, 80, 0xF8])], opened))
    t.start()
    clock = iter(range(1000))
    inp = RawInput(str(dev), clock=lambda: float(next(clock)))
    t.join(10)
    got = []
    while True:
        evs = inp.poll(1.0)
        got.extend(evs)
        if any(isinstance(e, Gone) for e in evs):
            break
    assert notes(got) == [(9, 38, 100, True), (9, 42, 80, True)]
    assert isinstance(got[-1], Gone) and "closed" in got[-1].reason
    assert inp.poll(0.0) == []  # closed: nothing more, no error


def test_raw_input_refuses_what_is_not_a_device(tmp_path):
    f = tmp_path / "plain.txt"
    f.write_text("x")
    with pytest.raises(InputError, match="plain.txt: not a MIDI device"):
        RawInput(str(f))
    with pytest.raises(InputError, match="nothere: no such MIDI device"):
        RawInput(str(tmp_path / "nothere"))
