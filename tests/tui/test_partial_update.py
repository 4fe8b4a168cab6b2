"""Partial screen updates are cropped to the dirty span on both sides, one colour code per
run of equal cells."""
from __future__ import annotations

import re

from rich.console import Console
from rich.segment import Segment
from rich.style import Style
from textual._compositor import ChopsUpdate
from textual.strip import Strip

from drumtutor.tui.textual_hooks import install

GREY = Style(color="#808080", bgcolor="#000000")
RED = Style(color="#ff0000", bgcolor="#000000")


def _update(spans):
    # One line: a widget from x=0 to x=20 of one-cell segments, cells 10-11 red.
    segs = [Segment(chr(ord("a") + i), RED if i in (10, 11) else GREY) for i in range(20)]
    return ChopsUpdate([{0: Strip(segs, 20)}], spans, [[20]])


def test_a_one_cell_change_sends_that_cell_only():
    install()
    console = Console(color_system="truecolor", force_terminal=True, width=80)
    out = _update([(0, 10, 11)]).render_segments(console)
    assert out.startswith("\x1b[1;11H")  # row 1, column 11 (1-based)
    assert re.sub(r"\x1b\[[0-9;]*[mH]", "", out) == "k"


def test_runs_of_equal_cells_share_one_colour_code():
    install()
    console = Console(color_system="truecolor", force_terminal=True, width=80)
    out = _update([(0, 0, 20)]).render_segments(console)
    assert re.sub(r"\x1b\[[0-9;]*[mH]", "", out) == "abcdefghijklmnopqrst"
    assert "abcdefghij" in out and "kl" in out and "mnopqrst" in out
    assert out.count("\x1b[0m") == 3  # grey run, red run, grey run
