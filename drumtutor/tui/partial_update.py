"""Link-friendly screen updates: Textual (8.x) writes a partial update of a line from the
left edge of each widget it touches, up to the right end of the dirty span, so a
one-cell change at column 40 of the grid re-sends the 39 cells before it. Installed
once by the app, this replacement of ``ChopsUpdate.render_segments`` crops each piece to
the dirty span on both sides and merges runs of equal style into one span (one colour
code per run, not per cell). What reaches the screen is the same; only fewer bytes go.
"""
from __future__ import annotations

from rich.control import Control
from textual import _compositor


def _render_segments(self, console) -> str:
    sequences: list[str] = []
    append = sequences.append
    move_to = Control.move_to
    last_y = self.spans[-1][0]
    for y, x1, x2 in self.spans:
        line = self.chops[y]
        for end, (x, strip) in zip(self.chop_ends[y], line.items()):
            if strip is None or x > x2 or end <= x1:
                continue
            start = max(x, x1)
            stop = min(end, x2)  # spans are [x1, x2)
            piece = strip.crop(start - x, stop - x).simplify()
            if piece.cell_length:
                append(move_to(start, y).segment.text)
                append(piece.render(console))
        if y != last_y:
            append("\n")
    return "".join(sequences)


def install() -> None:
    _compositor.ChopsUpdate.render_segments = _render_segments
