"""Sixel (xterm -ti vt340, foot, mlterm, WezTerm, Windows Terminal, iTerm2): the frame
with an adaptive palette of at most 255 colours (median cut over 15-bit colour bins,
each entry the mean of the pixels it stands for), drawn band by band (6 pixel rows),
one pass per colour present in the band, runs compressed with ``!n`` (a compiled loop).

Facts from the VT330/VT340 programmer's reference and xterm's ctlseqs: ``ESC P q`` opens
the image, ``"1;1;W;H`` the raster attributes (1:1 pixels), ``#n;2;R;G;B`` defines
colour n in percent, ``#n`` selects it, characters 63..126 carry six vertical pixels
(bit 0 on top), ``$`` returns to the band's start, ``-`` starts the next band, ``ESC \\``
ends. Vectorised with numpy: a 640x360 frame encodes in tens of milliseconds.
"""
from __future__ import annotations

import numpy as np
from numba import njit

DCS = "\x1bPq"
ST = "\x1b\\"
MAX_COLOURS = 255


def palette(image: np.ndarray, colours: int = MAX_COLOURS) -> tuple[np.ndarray, np.ndarray]:
    """(indices (H, W) uint8, palette (n, 3) uint8) for ``image`` (H, W, 3) uint8."""
    px = image.reshape(-1, 3).astype(np.int32)
    bins = ((px[:, 0] >> 3) << 10) | ((px[:, 1] >> 3) << 5) | (px[:, 2] >> 3)
    counts = np.bincount(bins, minlength=1 << 15)
    used = np.flatnonzero(counts)
    sums = np.stack([np.bincount(bins, weights=px[:, c], minlength=1 << 15)[used]
                     for c in range(3)], axis=1)
    weight = counts[used].astype(np.float64)
    mean = sums / weight[:, None]  # the mean colour of each used bin

    def scored(box):
        """(score, axis, box): the box's pixel count times its widest spread."""
        if len(box) < 2:
            return 0.0, 0, box
        spread = mean[box].max(axis=0) - mean[box].min(axis=0)
        a = int(spread.argmax())
        return float(spread[a] * weight[box].sum()), a, box

    boxes = [scored(np.arange(len(used)))]
    # Median cut: split the box with the highest score at its weighted median.
    while len(boxes) < colours:
        best = max(range(len(boxes)), key=lambda i: boxes[i][0])
        score, axis, box = boxes[best]
        if score <= 0:
            break
        boxes.pop(best)
        order = box[np.argsort(mean[box, axis], kind="stable")]
        cum = np.cumsum(weight[order])
        cut = min(max(int(np.searchsorted(cum, cum[-1] / 2.0)), 1), len(order) - 1)
        boxes += [scored(order[:cut]), scored(order[cut:])]
    lut = np.zeros(1 << 15, dtype=np.uint8)
    pal = np.zeros((len(boxes), 3), dtype=np.uint8)
    for i, (_, _, box) in enumerate(boxes):
        w = weight[box]
        pal[i] = np.clip(np.rint((mean[box] * w[:, None]).sum(0) / w.sum()), 0, 255)
        lut[used[box]] = i
    return lut[bins].reshape(image.shape[:2]), pal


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
    h, w = idx.shape
    bands = (h + 5) // 6
    buf = np.empty(bands * (2 + 256 * (w + 6)) if w * h else 1, dtype=np.uint8)
    n = _encode_bands(np.ascontiguousarray(idx), buf)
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
def _encode_bands(idx, buf):
    h, w = idx.shape
    n = 0
    present = np.zeros(256, dtype=np.bool_)
    bits = np.zeros(w, dtype=np.uint8)
    for top in range(0, h, 6):
        bottom = min(top + 6, h)
        present[:] = False
        for y in range(top, bottom):
            for x in range(w):
                present[idx[y, x]] = True
        first = True
        for c in range(256):
            if not present[c]:
                continue
            lastx = -1
            for x in range(w):
                b = 0
                for y in range(top, bottom):
                    if idx[y, x] == c:
                        b |= 1 << (y - top)
                bits[x] = b
                if b:
                    lastx = x
            if lastx < 0:
                continue
            if not first:
                buf[n] = 36  # $
                n += 1
            first = False
            buf[n] = 35  # #
            n = _put_int(buf, n + 1, c)
            x = 0
            while x <= lastx:
                b = bits[x]
                run = 1
                while x + run <= lastx and bits[x + run] == b:
                    run += 1
                ch = 63 + b
                if run > 3:
                    buf[n] = 33  # !
                    n = _put_int(buf, n + 1, run)
                    buf[n] = ch
                    n += 1
                else:
                    for _ in range(run):
                        buf[n] = ch
                        n += 1
                x += run
        buf[n] = 45  # -
        n += 1
    return n

