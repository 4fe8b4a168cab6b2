"""A rendered frame as Unicode half-blocks: each terminal cell shows two pixels, the upper
half block character with the top pixel as foreground and the bottom one as background.

Colours are quantised a little (to 6 bits a channel) so that the cache of Styles stays
small and runs of equal cells merge into one segment; the conversion runs on the render
thread, so the UI thread only swaps in finished lines.
"""
from __future__ import annotations

import numpy as np
from rich.color import Color
from rich.segment import Segment
from rich.style import Style
from textual.strip import Strip

UPPER_HALF = "\u2580"
_MASK = 0xFC


class HalfBlockEncoder:
    def __init__(self) -> None:
        self._styles: dict[int, Style] = {}

    def _style(self, key: int) -> Style:
        style = self._styles.get(key)
        if style is None:
            top, bottom = key >> 24, key & 0xFFFFFF
            style = Style(color=Color.from_rgb(top >> 16, (top >> 8) & 255, top & 255),
                          bgcolor=Color.from_rgb(bottom >> 16, (bottom >> 8) & 255, bottom & 255))
            if len(self._styles) > 65536:  # a long session of changing scenes
                self._styles.clear()
            self._styles[key] = style
        return style

    def strips(self, image: np.ndarray) -> list[Strip]:
        """``image``: (H, W, 3) uint8 with H even -> H/2 strips of W cells."""
        return self.encode(image)[0]

    def encode(self, image: np.ndarray) -> tuple[list[Strip], np.ndarray]:
        """The strips and each cell's key (both colours packed): comparing the keys of
        two frames tells which cells changed."""
        h = image.shape[0] - image.shape[0] % 2
        px = (image[:h].astype(np.uint32) & _MASK)
        packed = (px[..., 0] << 16) | (px[..., 1] << 8) | px[..., 2]
        keys = (packed[0::2].astype(np.uint64) << np.uint64(24)) | packed[1::2].astype(np.uint64)
        out = []
        for row in keys.tolist():
            segments = []
            run_key, run = row[0], 0
            for k in row:
                if k == run_key:
                    run += 1
                    continue
                segments.append(Segment(UPPER_HALF * run, self._style(run_key)))
                run_key, run = k, 1
            segments.append(Segment(UPPER_HALF * run, self._style(run_key)))
            out.append(Strip(segments, len(row)))
        return out, keys


def changed_spans(before: np.ndarray | None, after: np.ndarray) -> list[tuple[int, int, int]] | None:
    """(row, first, last) of the cells that differ between two frames' keys; None when
    the frames are not comparable (first frame, new size): redraw everything."""
    if before is None or before.shape != after.shape:
        return None
    diff = before != after
    rows = np.flatnonzero(diff.any(axis=1))
    if len(rows) == 0:
        return []
    d = diff[rows]
    first = d.argmax(axis=1)
    last = d.shape[1] - 1 - d[:, ::-1].argmax(axis=1)
    return list(zip(rows.tolist(), first.tolist(), last.tolist()))


def text_strips(lines: list[str], width: int) -> list[Strip]:
    """The text schematic (no OpenGL) as strips of ``width`` cells."""
    return [Strip([Segment(line[:width].ljust(width))], width) for line in lines]
