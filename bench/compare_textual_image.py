"""Our kitty and sixel encoders against textual-image 0.12's (docs/decisions/0010), on one
frame: time per frame, bytes per frame, error decoded back. Not run by ``make bench``
(textual-image is not a dependency):

    mkdir -p /tmp/ti && .venv/bin/pip download --no-deps 'textual-image==0.12.*' -d /tmp/ti
    (cd /tmp/ti && unzip -qo textual_image-*.whl)
    .venv/bin/drumtutor snapshot songs/rock-beat.toml -o /tmp/frame.png --size 640x360 --at 1
    .venv/bin/python bench/compare_textual_image.py /tmp/frame.png /tmp/ti
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
from PIL import Image

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
sys.path.insert(0, sys.argv[2] if len(sys.argv) > 2 else "/tmp/ti")

from textual_image._pixeldata import PixelData
from textual_image._sixel import image_to_sixels

from drumtutor.core.render.encode import kitty, sixel
from tests.encode.decoders import kitty_images, sixel_image


def timed(f, n=5):
    f()
    start = time.perf_counter()
    for _ in range(n):
        out = f()
    return (time.perf_counter() - start) / n * 1000, out


def main() -> None:
    img = np.asarray(Image.open(sys.argv[1]).convert("RGB"))
    pil = Image.fromarray(img)

    def err(back):
        return np.abs(back.astype(int) - img).max(axis=2).mean()

    ms, out = timed(lambda: sixel.encode(img))
    print(f"ours sixel: {ms:.1f} ms, {len(out)} bytes, mean error {err(sixel_image(out)):.2f}")
    ms, out = timed(lambda: image_to_sixels(pil), 2)
    print(f"textual-image sixel: {ms:.1f} ms, {len(out)} bytes, "
          f"mean error {err(sixel_image(out)):.2f}")
    ms, out = timed(lambda: kitty.frame(img, 7, 60, 18))
    exact = np.array_equal(kitty_images(out)[0][1], img)
    print(f"ours kitty (zlib RGB): {ms:.1f} ms, {len(out)} bytes, exact {exact}")
    ms, out = timed(lambda: PixelData(pil).to_base64())
    print(f"textual-image kitty payload (PNG base64): {ms:.1f} ms, {len(out)} bytes")


if __name__ == "__main__":
    main()
