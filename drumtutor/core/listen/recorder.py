"""A take recorded from an input against the song's clock.

The clock starts when recording starts; the count-in (a bar) comes first, then the song's
time 0 (its first beat). Each note-on is stamped by the input (``poll``) and
kept as a ``Hit`` on the song's clock, so hits before the first beat have negative times.
Recording ends ``tail`` seconds after the song (a late last hit still counts), when the
input goes away (the take so far is kept and the loss is an event), when ``stop()`` says
so (Ctrl-C), or when the take reaches ``MAX_TAKE_HITS`` (a stream gone wild).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

from drumtutor.core.base import limits
from drumtutor.core.listen.padmap import PadMap
from drumtutor.core.listen.rawmidi import Gone, Note
from drumtutor.core.listen.score import Hit

# Twice the most strokes a performance may hold: no song can ask for more, while a
# flooding input (10^5 events a second) is stopped within seconds, its memory bounded.
MAX_TAKE_HITS = 2 * limits.MAX_STROKES
POLL_S = 0.02  # longest wait between checks of the clock (count-in beats, the end)


@dataclass
class Recording:
    hits: list[Hit] = field(default_factory=list)
    events: list[str] = field(default_factory=list)
    unmapped: dict[int, int] = field(default_factory=dict)  # pad note -> times hit
    ended: str = "end"  # end | gone | stopped | full


def record(inp, pads: PadMap, length_s: float, count_in: list[float], lead_in: float,
           tail: float, on_beat: Callable[[int], None] | None = None,
           stop: Callable[[], bool] | None = None, clock=time.monotonic) -> Recording:
    """Records from ``inp`` (``RawInput``, ``SequencerInput`` or anything with their
    ``poll(timeout)``). ``count_in``: when each count-in beat falls (s from the start),
    ``lead_in``: where the song's first beat falls. ``on_beat(k)`` is called at count-in
    beat k = 1, 2 ..., then with 0 at the song's first beat."""
    rec = Recording()
    start = clock()
    zero = start + lead_in
    end = zero + length_s + tail
    beats = [(start + t, k + 1) for k, t in enumerate(count_in)] + [(zero, 0)]
    while True:
        now = clock()
        while beats and beats[0][0] <= now:
            _, k = beats.pop(0)
            if on_beat is not None:
                on_beat(k)
        if now >= end:
            return rec
        if stop is not None and stop():
            rec.ended = "stopped"
            rec.events.append(f"stopped at {now - zero:.2f} s: the take so far is kept")
            return rec
        due = min(end, beats[0][0]) if beats else end
        for ev in inp.poll(min(POLL_S, max(0.0, due - now))):
            if isinstance(ev, Gone):
                rec.ended = "gone"
                rec.events.append(f"the input went away at {ev.time - zero:.2f} s "
                                  f"({ev.reason}): the take so far is kept")
                return rec
            if isinstance(ev, Note) and ev.on:
                hid = pads.map_note(ev)
                if hid is None:
                    rec.unmapped[ev.pitch] = rec.unmapped.get(ev.pitch, 0) + 1
                    continue
                rec.hits.append(Hit(ev.time - zero, hid, ev.velocity, ev.pitch))
                if len(rec.hits) >= MAX_TAKE_HITS:
                    rec.ended = "full"
                    rec.events.append(f"stopped: {MAX_TAKE_HITS} hits (far more than any "
                                      "song: is the input flooding?)")
                    return rec
