"""The timeline with blocks at tempos of their own: ``strokes()`` of the funk demo repeated
to 1000 blocks (25,000 strokes), at one tempo and with a tempo change every fourth block
(the tempo map's segments), and the events the audio builds from them. Best of 5 runs.

    .venv/bin/python bench/bench_tempomap.py
"""
from __future__ import annotations

import copy
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from drumtutor.core.audio.mixer import VoiceBank
from drumtutor.core.audio.schedule import Program, Score
from drumtutor.core.song.files import load_song
from drumtutor.core.timeline.strokes import strokes


def best(fn, n: int = 5) -> float:
    out = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t)
    return min(out)


def main() -> None:
    song, kit = load_song(ROOT / "songs" / "funk-16ths.toml")
    one = copy.deepcopy(song)
    one.blocks = [copy.deepcopy(b) for b in song.blocks for _ in range(500)]
    changes = copy.deepcopy(one)
    for i, b in enumerate(changes.blocks):
        if i % 4 == 3:
            b.tempo = 80.0
    bank = VoiceBank.from_kit(kit, one, 44100)
    for label, s in (("one tempo", one), ("a tempo change every 4th block", changes)):
        n = len(strokes(kit, s))
        t = best(lambda s=s: strokes(kit, s))
        score = Score.from_song(kit, s)
        e = best(lambda score=score: Program.build(bank, score), 3)
        print(f"{label:32} {n} strokes: timeline {t * 1000:.0f} ms, audio events {e * 1000:.0f} ms")


if __name__ == "__main__":
    main()
