"""The tutor listening: pad-to-sound latency and the scorer's cost.

**Pad to sound.** A kit stand-in writes a note-on into a FIFO (the raw-device path: the
same ``RawInput`` and ``PadMap`` as ``drumtutor record``); a reader thread maps it to its
hitpoint and sounds it through the live mixer with ``Transport.audition`` (the one entry
point that sounds a stroke now); the output runs on miniaudio's NULL backend, which pulls
buffers at real-time pace. Measured from the write to the pull of the buffer holding the
sound's onset, plus the onset's place in that buffer: the latency drumtutor adds before
the device. The device's own buffer (``buffer_ms``) comes on top, before the speaker; it is
printed beside. Two output buffers: the app's (30 ms) and 10 ms.

**Scorer.** A 4-limb take of 20 000 hits, each a few ms off, against its strokes: seconds
per 1 000 hits.

    .venv/bin/python bench/bench_listen.py
"""
from __future__ import annotations

import math
import os
import random
import statistics
import sys
import tempfile
import threading
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
from drumtutor.core.audio.output import AudioOutput
from drumtutor.core.audio.transport import Transport
from drumtutor.core.formats.drummap import KitMap
from drumtutor.core.listen.padmap import PadMap
from drumtutor.core.listen.rawmidi import Note, RawInput, encode_note
from drumtutor.core.listen.score import Hit, score
from drumtutor.core.song.files import load_song
from drumtutor.core.timeline.strokes import strokes

PRESSES = 60
WARMUP = 5  # the first strokes load the mixing kernel: not what a player feels later
ONSET = 1e-4  # |sample| above this is the sound's onset


def pad_latency(buffer_ms: int) -> tuple[list[float], str]:
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    out = AudioOutput(None, 44100, buffer_ms=buffer_ms, backend="null")
    tr = Transport.for_song(kit, song, output=out)
    pads = PadMap(kit)
    km = KitMap(kit)
    pending: list[float] = []  # the write time of the press being measured
    lat: list[float] = []
    seen = threading.Event()
    render = tr.render

    def source(frames: int) -> np.ndarray:
        buf = render(frames)
        if pending:
            loud = np.flatnonzero(np.abs(buf).max(axis=1) > ONSET)
            if len(loud):
                now = time.perf_counter()
                lat.append(now - pending.pop() + loud[0] / tr.rate)
                seen.set()
        return buf

    out.source = source
    out.start()
    with tempfile.TemporaryDirectory() as tmp:
        dev = Path(tmp) / "midiC9D0"
        os.mkfifo(dev)
        stop = threading.Event()

        def reader():
            inp = RawInput(str(dev))
            while not stop.is_set():
                for ev in inp.poll(0.05):
                    if isinstance(ev, Note) and ev.on:
                        hid = pads.map_note(ev)
                        if hid is not None:
                            tr.audition(hid, ev.velocity)
            inp.close()

        th = threading.Thread(target=reader, daemon=True)
        th.start()
        fd = os.open(dev, os.O_WRONLY)
        rnd = random.Random(2)
        msg = encode_note(km.pitch("snare/head"), 100)
        for _ in range(PRESSES + WARMUP):
            time.sleep(0.15 + rnd.random() * 0.1)  # the last stroke has died away
            seen.clear()
            pending[:] = [time.perf_counter()]
            os.write(fd, msg)
            if not seen.wait(2.0):
                pending.clear()
                lat.append(float("nan"))
        stop.set()
        os.close(fd)
        th.join(2)
    tr.close()
    return lat[WARMUP:], out.backend


def scorer_cost() -> float:
    song, kit = load_song(ROOT / "songs" / "funk-16ths.toml")
    ss = strokes(kit, song, None, None, 1)
    limbs = ("RH", "LH", "RF", "LF")
    base = []
    loops = 0
    while len(base) < 20_000:  # the song repeated until 20 000 notes
        shift = loops * (ss[-1].time + 1.0)
        base += [replace(s, time=s.time + shift, limb=limbs[i % 4]) for i, s in enumerate(ss)]
        loops += 1
    rnd = random.Random(3)
    hits = [Hit(s.time + rnd.gauss(0, 0.012), s.hitpoint, s.velocity) for s in base]
    t0 = time.perf_counter()
    r = score(base, hits)
    took = time.perf_counter() - t0
    assert r.overall().matched > 0.95 * len(base)
    return took / len(hits) * 1000


def main() -> int:
    for buffer_ms in (30, 10):
        lat, backend = pad_latency(buffer_ms)
        ms = [x * 1000 for x in lat if not math.isnan(x)]
        lost = sum(1 for x in lat if math.isnan(x))
        print(f"pad to sound, {backend} output, {buffer_ms} ms device buffer: "
              f"median {statistics.median(ms):.1f} ms, worst {max(ms):.1f} ms over "
              f"{len(ms)} presses{f' ({lost} never sounded)' if lost else ''}; "
              f"+ {buffer_ms} ms device buffer to the speaker")
    per = scorer_cost()
    print(f"scorer: {per * 1000:.1f} ms per 1 000 hits (20 000-hit take, 4 limbs)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
