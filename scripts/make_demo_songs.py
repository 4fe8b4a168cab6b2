"""Writes the demo songs in ``songs/`` for the default kit, note by note through the same
validated commands the editor uses (so every demo obeys the playability rules).

Steps are 1/32 notes counted from 0 (a quarter note is 8 steps); ``(step, +1)`` is a third
of a step later — how triplets are written.
Run: .venv/bin/python scripts/make_demo_songs.py
"""
from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drumtutor.core.edit.document import AddBlock, Document, SetMeter, SetNote, SetTempo, SetTitle
from drumtutor.core.kit.files import load_kit
from drumtutor.core.song.files import save_song
from drumtutor.core.song.model import Block, Song

KIT = ROOT / "kits" / "default.toml"


def song(title: str, tempo: float, meter: tuple[int, int], blocks: list[dict]) -> Document:
    doc = Document(load_kit(KIT), Song(blocks=[Block()]))
    doc.apply(SetTitle(title))
    doc.apply(SetTempo(tempo))
    if meter != (4, 4):
        doc.apply(SetMeter(*meter))
    for i, notes in enumerate(blocks):
        if i:
            doc.apply(AddBlock(i))
        for hid, cells in notes.items():
            for cell in cells:
                step, vel, off = (cell + (0,))[:3] if len(cell) == 2 else cell
                doc.apply(SetNote(i, hid, step, vel, off))
    return doc


def eighths(vel_on=95, vel_off=70, skip=()):
    return [(s, vel_on if s % 8 == 0 else vel_off) for s in range(0, 32, 4) if s not in skip]


def rock():
    groove = {"hihat/bow": eighths(), "snare/head": [(8, 110), (24, 110)],
              "kick/pedal": [(0, 110), (16, 105), (20, 90)]}
    crash = dict(groove, **{"hihat/bow": eighths(skip=(0,)), "crash1/edge": [(0, 115)]})
    fill = {"hihat/bow": eighths(skip=(24, 28)), "kick/pedal": [(0, 110), (16, 105)],
            "snare/head": [(8, 110), (24, 100), (26, 80), (28, 105), (30, 115)]}
    return song("Rock beat", 100, (4, 4), [crash, groove, groove, fill])


def shuffle():
    # Triplet-eighth shuffle: the first and third note of each beat's triplet.
    hat = [c for b in range(4) for c in ((b * 8, 95), (b * 8 + 5, 65, 1))]
    ghosts = [(b * 8 + 3, 30, -1) for b in (0, 2)]  # middle triplet, soft
    block = {"hihat/bow": hat, "snare/head": [(8, 110), (24, 110), *ghosts],
             "kick/pedal": [(0, 105), (16, 100), (21, 80, 1)]}
    return song("Shuffle", 90, (4, 4), [block, block])


def waltz():
    block = {"kick/pedal": [(0, 105)], "ride/bow": [(0, 90), (8, 70), (16, 70)],
             "snare/head": [(8, 75), (16, 75)], "hihat/pedal": [(8, 80), (16, 80)]}
    last = dict(block, **{"crash1/edge": [(0, 110)], "ride/bow": [(8, 70), (16, 70)]})
    return song("Waltz", 138, (3, 4), [last, block, block, block])


def funk():
    hat = [(s, 95 if s % 8 == 0 else (75 if s % 4 == 0 else 55)) for s in range(0, 32, 2)]
    block = {"hihat/bow": hat, "snare/head": [(8, 112), (14, 32), (18, 30), (24, 112), (30, 34)],
             "kick/pedal": [(0, 110), (6, 90), (20, 100), (22, 85)]}
    open_hat = dict(block, **{"hihat/bow": [c for c in hat if c[0] != 28],
                              "hihat/edge": [(28, 90)]})
    return song("16th-note funk", 96, (4, 4), [block, open_hat])


def jazz():
    # Swung ride: ding, ding-a, ding, ding-a; hi-hat foot on 2 and 4; feathered kick.
    ride = [(0, 85), (8, 95), (13, 60, 1), (16, 85), (24, 95), (29, 60, 1)]
    block = {"ride/bow": ride, "hihat/pedal": [(8, 85), (24, 85)],
             "kick/pedal": [(s, 28) for s in (0, 8, 16, 24)]}
    comp = dict(block, **{"snare/head": [(21, 45, 1), (29, 70, 1)]})
    return song("Jazz ride", 140, (4, 4), [block, comp])


def tom_fill():
    groove = {"hihat/bow": eighths(), "snare/head": [(8, 110), (24, 110)],
              "kick/pedal": [(0, 110), (16, 105)]}
    fill = {"snare/head": [(s, 100 if s % 8 else 115) for s in (0, 2, 4, 6)],
            "tom1/head": [(s, 100 if s % 8 else 115) for s in (8, 10, 12, 14)],
            "tom2/head": [(s, 100 if s % 8 else 115) for s in (16, 18, 20, 22)],
            "floortom1/head": [(s, 100 if s % 8 else 115) for s in (24, 26, 28, 30)],
            "kick/pedal": [(0, 110), (16, 110)]}
    landing = dict(groove, **{"hihat/bow": eighths(skip=(0,)), "crash1/edge": [(0, 120)]})
    return song("Tom fill", 110, (4, 4), [groove, fill, landing])


DEMOS = {"rock-beat": rock, "shuffle": shuffle, "waltz": waltz, "funk-16ths": funk,
         "jazz-ride": jazz, "tom-fill": tom_fill}


def main() -> int:
    for name, make in DEMOS.items():
        doc = make()
        out = ROOT / "songs" / f"{name}.toml"
        save_song(doc.song, out, doc.kit)
        print(f"wrote {out.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
