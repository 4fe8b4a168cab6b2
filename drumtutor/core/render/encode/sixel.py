"""Sixel (xterm -ti vt340, foot, mlterm, WezTerm, Windows Terminal, iTerm2): the frame
with an adaptive palette of at most 255 colours (Pillow's octree quantiser), drawn band
by band (6 pixel rows),
one pass per colour present in the band (colours side by side share a pass), runs
compressed with ``!n``; the band loop is compiled (numba).

Facts from the VT330/VT340 programmer's reference and xterm's ctlseqs: ``ESC P q`` opens
the image, ``"1;1;W;H`` the raster attributes (1:1 pixels), ``#n;2;R;G;B`` defines
colour n in percent, ``#n`` selects it, characters 63..126 carry six vertical pixels
(bit 0 on top), ``$`` returns to the band's start, ``-`` starts the next band, ``ESC \\``
ends. Vectorised with numpy: a 640x360 frame encodes in tens of milliseconds.
"""
from __future__ import annotations

import numpy as np

from drumtutor.core.compiled.lazyjit import njit
from drumtutor.core.render.encode import sixel_np

DCS = "\x1bPq"
ST = "\x1b\\"
MAX_COLOURS = 255


def palette(image: np.ndarray, colours: int = MAX_COLOURS) -> tuple[np.ndarray, np.ndarray]:
    """(indices (H, W) uint8, palette (n, 3) uint8) for ``image`` (H, W, 3) uint8:
    Pillow's fast octree quantiser (no dithering: dither noise costs sixel bytes and
    flickers between frames). Measured against a median cut of our own (0.4 vs 1.3 mean
    error, but 64 vs 5 ms a 640x360 frame): see docs/decisions/0010."""
    from PIL import Image

    q = Image.fromarray(np.ascontiguousarray(image[..., :3])).quantize(
        colors=colours, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE)
    idx = np.asarray(q, dtype=np.uint8)
    n = int(idx.max()) + 1
    pal = np.asarray(q.getpalette()[: 3 * n], dtype=np.uint8).reshape(n, 3)
    return idx, pal


def encode(image: np.ndarray) -> str:
    """The sixel image of ``image`` (H, W, 3) uint8, drawn at the cursor."""
    h, w = image.shape[:2]
    idx, pal = palette(image)
    out = [DCS, f'"1;1;{w};{h}']
    for n, (r, g, b) in enumerate(pal.tolist()):
        out.append(f"#{n};2;{round(r * 100 / 255)};{round(g * 100 / 255)};{round(b * 100 / 255)}")
    out.append(_bands(idx))
    out.append(ST)
    return "".join(out)


def _bands(idx: np.ndarray) -> str:
    from drumtutor.core.compiled import aot

    run = aot.compiled_or_loaded("sixel_bands", _encode_bands)
    if run is None:  # the same bytes without numba (sixel_np)
        return sixel_np.encode_bands(idx)
    return _bands_compiled(idx, run)


def _bands_compiled(idx: np.ndarray, kernel=None) -> str:
    h, w = idx.shape
    bands = (h + 5) // 6
    buf = np.empty(bands * (2 + 256 * (w + 6)) if w * h else 1, dtype=np.uint8)
    n = (kernel or _encode_bands)(np.ascontiguousarray(idx, dtype=np.uint8), buf)
    return buf[:n].tobytes().decode("ascii")


@njit(cache=True)
def _put_int(buf, n, v):
    # decimal digits of v >= 0
    if v >= 100:
        buf[n] = 48 + v // 100
        n += 1
    if v >= 10:
        buf[n] = 48 + (v // 10) % 10
        n += 1
    buf[n] = 48 + v % 10
    return n + 1


@njit(cache=True)
def _put_run(buf, n, ch, run):
    if run > 3:
        buf[n] = 33  # !
        n = _put_int(buf, n + 1, run)
        buf[n] = ch
        return n + 1
    for _ in range(run):
        buf[n] = ch
        n += 1
    return n


@njit(cache=True)
def _encode_bands(idx, buf):
    h, w = idx.shape
    n = 0
    bits = np.zeros((256, w), dtype=np.uint8)   # per colour, the band's sixel of each column
    first = np.full(256, w, dtype=np.int64)     # the columns each colour spans in the band
    last = np.full(256, -1, dtype=np.int64)
    for top in range(0, h, 6):
        bottom = min(top + 6, h)
        for y in range(top, bottom):
            bit = np.uint8(1 << (y - top))
            for x in range(w):
                c = idx[y, x]
                bits[c, x] |= bit
                first[c] = min(first[c], x)
                last[c] = max(last[c], x)
        left = 0
        for c in range(256):
            if last[c] >= 0:
                left += 1
        # Colours whose spans do not overlap share one pass over the band: after one
        # colour ends, the next starts further right without a return ($).
        while left > 0:
            x = 0
            while True:
                pick = -1
                for c in range(256):
                    if last[c] >= 0 and first[c] >= x and (pick < 0 or first[c] < first[pick]):
                        pick = c
                if pick < 0:
                    break
                buf[n] = 35  # #
                n = _put_int(buf, n + 1, pick)
                if first[pick] > x:
                    n = _put_run(buf, n, 63, first[pick] - x)
                row = bits[pick]
                x = first[pick]
                end = last[pick]
                while x <= end:
                    b = row[x]
                    run = 1
                    while x + run <= end and row[x + run] == b:
                        run += 1
                    n = _put_run(buf, n, 63 + b, run)
                    x += run
                row[:] = 0
                first[pick] = w
                last[pick] = -1
                left -= 1
            if left > 0:
                buf[n] = 36  # $
                n += 1
        buf[n] = 45  # -
        n += 1
    return n
