"""Draws the contact sheet of the README: the default drummer at the moment of impact on
every hitpoint of the default kit (every kind: tip strokes, the snare's rimshot, the hi-hat
and crash edge strokes), each from the side of the hand that plays it and from above,
zoomed on the hitpoint, labelled with the hitpoint and the hand.

Run: .venv/bin/python scripts/make_contact_sheet.py [OUT.png]
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from drumtutor.core.edit.document import Document, SetNote, SetTempo
from drumtutor.core.hanim.drummer import load_default_drummer
from drumtutor.core.kit.files import load_kit
from drumtutor.core.motion.performance import Performance
from drumtutor.core.render.view import KitView
from drumtutor.core.song.model import Block, Song

TILE = (320, 240)
COLS = 4  # two hitpoints a row: side view, top view, side view, top view
ZOOM = 2.2  # closer than the whole-kit framing: the hand, the stick and the drum


def main() -> int:
    out = Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "docs" / "images" / "contact-sheet.png"
    kit = load_kit(ROOT / "kits" / "default.toml")
    hids = [r.id for r in kit.hitpoints() if r.hitpoint.kind in ("tip", "shoulder")]
    # One lone stroke per hitpoint, a bar apart, so each is played from a settled pose.
    doc = Document(kit, Song(blocks=[Block() for _ in hids]))
    doc.apply(SetTempo(100))
    for i, hid in enumerate(hids):
        doc.apply(SetNote(i, hid, 0, 110))
    perf = Performance.build(doc.kit, doc.song)
    view = KitView(*TILE, samples=4)
    view.set_kit(doc.kit)
    view.set_drummer(load_default_drummer())
    tiles = []
    points = {h: doc.kit.hitpoint_world(h) for h in hids}
    for s in perf.strokes:
        pose = perf.scene_pose(s.time)
        # From the playing hand's side (the left hand from the drummer's left, +X), and
        # from above; both centred on the hitpoint.
        for name in ("left" if s.limb == "LH" else "right", "top"):
            cam = view.preset(name, pose)
            cam.target = np.asarray(points[s.hitpoint], float)
            cam.distance /= ZOOM
            img = Image.fromarray(view.render(cam, pose))
            ImageDraw.Draw(img).text((8, 6), f"{s.hitpoint} ({s.kind})  {s.limb}  {name}",
                                     fill=(255, 255, 255))
            tiles.append(np.asarray(img))
    while len(tiles) % COLS:
        tiles.append(np.zeros_like(tiles[0]))
    rows = [np.concatenate(tiles[i:i + COLS], axis=1) for i in range(0, len(tiles), COLS)]
    out.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(np.concatenate(rows, axis=0)).save(out)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
