"""Builds the embedded default kit, ``kits/default.toml``, using only catalog operations
(the same undoable commands the editor uses), so the default obeys every rule.

A classic right-handed 5-piece for a seated drummer of average height (about 1.75 m):
kick with two rack toms on a double holder, snare, floor tom, hi-hat, ride, crash.
Run: .venv/bin/python scripts/make_default_kit.py
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drumtutor.core.edit.document import (
    AddPart,
    ChangeBody,
    Document,
    EditHitpoint,
    MovePart,
    RotatePart,
)
from drumtutor.core.kit.files import save_kit
from drumtutor.core.kit.model import DynamicLevel, Kit
from drumtutor.core.song.model import Song


def levels(stem: str) -> list[DynamicLevel]:
    return [DynamicLevel(f"{stem}-1.wav", 1, 50), DynamicLevel(f"{stem}-2.wav", 51, 95),
            DynamicLevel(f"{stem}-3.wav", 96, 128)]


def place(doc: Document, pid: str, x: float = 0.0, y: float | None = None, z: float = 0.0) -> None:
    doc.apply(MovePart(pid, "x", x, absolute=True))
    if y is not None:
        doc.apply(MovePart(pid, "y", y, absolute=True))
    doc.apply(MovePart(pid, "z", z, absolute=True))


def build() -> Kit:
    kit = Kit(name="default", version="1",
              info="Classic right-handed 5-piece: 22\" kick, 10\" and 12\" rack toms, 14\" snare, "
                   "16\" floor tom, 14\" hi-hat, 20\" ride, 16\" crash. Positions for a seated "
                   "drummer about 1.75 m tall on a 53 cm throne.")
    # The throne sits 12 cm behind the origin: with the feet on the pedals the thighs then
    # slope about 13 degrees down and pass under the snare's shell (docs/decisions/0009).
    kit.throne_position = (0.0, 0.0, -0.12)
    kit.throne_height = 0.53
    doc = Document(kit, Song())
    doc.apply(AddPart("root", "kick"))
    place(doc, "kick", -0.12, None, 0.72)
    doc.apply(AddPart("kick", "tom-holder-double"))
    doc.apply(MovePart("tomholder1", "x", 0.05, absolute=True))
    doc.apply(MovePart("tomholder1", "z", -0.10, absolute=True))
    doc.apply(AddPart("tomholder1", "rack-tom", size=(10, 8)))
    doc.apply(AddPart("tomholder1", "rack-tom", size=(12, 9)))
    doc.apply(RotatePart("tom1", "y", math.radians(8), absolute=True))
    doc.apply(RotatePart("tom2", "y", math.radians(-8), absolute=True))
    doc.apply(EditHitpoint("tom2/head", {"levels": levels("tom2")}))
    # Rack toms a little above the snare, so the snare fits under them.
    for tom in ("tom1", "tom2"):
        doc.apply(MovePart(tom, "y", 0.08, absolute=True))

    doc.apply(AddPart("root", "snare-stand"))
    place(doc, "snarestand", 0.06, None, 0.40)
    doc.apply(RotatePart("snarestand", "y", math.radians(30), absolute=True))  # legs clear of the calves
    doc.apply(AddPart("snarestand", "snare"))
    # Snare head at about 0.77 m: a few centimetres above the thighs, the hands at elbow height.
    doc.apply(MovePart("snare", "y", 0.15, absolute=True))

    doc.apply(AddPart("root", "hihat-stand"))
    place(doc, "hihatstand", 0.36, None, 0.62)
    doc.apply(AddPart("hihatstand", "hihat"))
    doc.apply(MovePart("hihat", "y", 0.04, absolute=True))

    doc.apply(AddPart("root", "floortom-legs"))
    place(doc, "legs1", -0.40, None, 0.30)
    doc.apply(AddPart("legs1", "floor-tom"))
    doc.apply(MovePart("floortom1", "y", 0.12, absolute=True))  # head a little below the snare

    doc.apply(AddPart("root", "cymbal-stand"))
    place(doc, "cymbalstand1", -0.56, None, 0.56)
    doc.apply(AddPart("cymbalstand1", "ride"))

    doc.apply(AddPart("root", "cymbal-boom-stand"))
    # Crash and ride within reach of the arm with the elbow still bent (the throne is back).
    place(doc, "boomstand1", 0.40, None, 0.88)
    doc.apply(AddPart("boomstand1", "crash"))
    doc.apply(ChangeBody("crash1", size=(16, 0)))
    doc.apply(MovePart("crash1", "y", 0.12, absolute=True))
    return doc.kit


def main() -> int:
    out = ROOT / "kits" / "default.toml"
    kit = build()
    kit.path = out  # sounds are referenced inside kits/default-sounds/
    for w in save_kit(kit, out):
        print("warning:", w)
    print(f"wrote {out.relative_to(ROOT)}: {sum(1 for _ in kit.parts())} parts, "
          f"{len(kit.hitpoints())} hitpoints")
    return 0


if __name__ == "__main__":
    sys.exit(main())
