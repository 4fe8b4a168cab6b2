"""The song grid's picture as plain data: a pure function of what the grid shows (the
block, the cursor, the selection, the sticking, the note settings), one line of styled
runs per screen line. No widget here: ``drumtutor/tui/song_grid.py`` turns lines into strips,
caches them by their runs and repaints only the lines (and the cells in them) that
changed, so a key that changes one line of the grid converts and sends one line.

A line is a tuple of ``(text, style)`` runs, hashable: equal lines are the same picture.
The runs are exactly the pieces the grid always appended (one per cell), so a line's
text, and so its strips, are the same as when the grid was drawn as one text.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

from rich.cells import cell_len
from rich.segment import Segment
from rich.style import Style
from rich.text import Text
from textual.strip import Strip

from drumtutor.core.song.model import Block, Meter, Note, Song
from drumtutor.core.song.textview import velocity_char

LABEL_WIDTH = 10  # "right hand"
# Velocity as the light's intensity (SPEC §3): a colour per character of . : o O @.
_VELOCITY_COLOURS = ("#5f6f8f", "#7f9fcf", "#9fdfff", "#ffd75f", "#ff5f3f")
_EMPTY_BEAT = Style(color="#6c6c6c")
_EMPTY = Style(color="#3a3a3a")
_SEPARATOR = Style(color="#808080")
_CURSOR = Style(reverse=True, bold=True)
_SELECTED = Style(bgcolor="#303f6f")
PLAYING = Style(bgcolor="#005f00")
_LABEL = Style(color="#bcbcbc")
_LABEL_CURSOR = Style(color="#ffffff", bold=True)
_STALE = Style(color="#585858", italic=True)
_STICK = {"R": Style(color="#87d7ff"), "L": Style(color="#ffaf5f"),
          "B": Style(color="#ff5fff", bold=True)}
_MUTE = Style(color="#ff5f5f", bold=True)
_SOLO = Style(color="#5fff5f", bold=True)
_BOLD = Style(bold=True)
_PLAIN = Style()
# A hand the user set is drawn bold, underlined, on a dark field: it is what they wrote.
_SET = Style(bold=True, underline=True, bgcolor="#3a3a00")
# The note cell's character: a grace note or a hi-hat state outranks the velocity
# character (the colour still tells the velocity); the cursor line says everything.
_GRACE_CHARS = {"flam": "f", "drag": "d"}
_HIHAT_CHARS = {"open": "○", "half": "◐", "closed": "+"}

Run = tuple[str, Style]
Line = tuple[Run, ...]


@dataclass(frozen=True)
class Sticking:
    """Per step of the current block: the hands' and the feet's letters; which hand
    letters the user set (the rest the planner chose); grace strokes in lower case."""

    revision: int
    right: dict[int, str]
    left: dict[int, str]
    feet: dict[int, str]
    set_steps: frozenset = frozenset()  # (limb letter, step) set by the user


@dataclass(frozen=True)
class GridState:
    """Everything the grid's picture depends on."""

    song: Song
    block: int
    hids: tuple[str, ...]
    row: int
    step: int
    selection: tuple[int, int, int, int] | None  # rows r0..r1, steps s0..s1
    velocity: int
    note_offset: int
    edit_step: int
    sticking: Sticking | None
    revision: int  # the document's: a sticking of another revision is drawn stale


@dataclass(frozen=True)
class GridLines:
    lines: tuple[Line, ...]
    cell_lines: tuple[int, ...]  # the index in ``lines`` of each line of cells
    x0: int  # the x of step 0 in every line of cells
    step_columns: tuple[int, ...]  # the column of each step after x0
    widths: tuple[int, ...] = ()  # each line's cells (WIDE where a character is wider)


WIDE = 1 << 30  # a line holding a character wider than a cell (in a hitpoint's name)


def line_width(line: Line) -> int:
    """The line's width in cells; ``WIDE`` when a character is wider than one cell, so
    that such a line is repainted whole rather than cell by cell."""
    chars = sum(len(text) for text, _ in line)
    return chars if sum(cell_len(text) for text, _ in line) == chars else WIDE


def label_width(hids) -> int:
    return max([len(h) for h in hids] + [LABEL_WIDTH])


def step_columns(meter: Meter, length: int) -> list[int]:
    """The column (after the labels) of each step: a separator before each beat."""
    beats = set(meter.beats)
    out, col = [], 0
    for s in range(length):
        if s and s in beats:
            col += 1
        out.append(col)
        col += 1
    return out


def meter_label(meter: Meter) -> str:
    groups = {(6, 8): "2 dotted quarters", (9, 8): "3 dotted quarters",
              (12, 8): "4 dotted quarters", (5, 8): "3+2 eighths",
              (7, 8): "2+2+3 eighths"}
    return f"{meter}   " + groups.get((meter.numerator, meter.denominator),
                                       f"{meter.numerator} quarter beats")


def offset_text(offset: int) -> str:
    return {-1: "-1/3", 0: "0", 1: "+1/3"}[offset]


def note_char(n: Note) -> str:
    if n.grace:
        return _GRACE_CHARS[n.grace]
    if n.hihat:
        return _HIHAT_CHARS[n.hihat]
    if n.offset:
        return "<" if n.offset < 0 else ">"
    return velocity_char(n.velocity)


@lru_cache(maxsize=64)
def _note_style(level: int, hand_set: bool) -> Style:
    return Style(color=_VELOCITY_COLOURS[level], bold=level >= 3, underline=hand_set)


def _cells(length: int, beats: set, draw, selected=None) -> list[Run]:
    """One run per step (``draw(step)``), a separator before each beat; ``selected``
    (first, last step) adds the selection's field."""
    out: list[Run] = []
    for s in range(length):
        if s and s in beats:
            out.append(("│", _SEPARATOR))
        text, style = draw(s)
        if selected is not None and selected[0] <= s <= selected[1]:
            style = style + _SELECTED
        out.append((text, style))
    return out


def draw(st: GridState) -> GridLines:
    """The grid's lines: the block line, the beat numbers, a line per hitpoint, the
    three sticking lines and the cursor's line."""
    song = st.song
    meter = song.meter_of(st.block)  # each block drawn by its own meter
    block = song.blocks[st.block]
    beats = set(meter.beats)
    width = label_width(st.hids)
    cursor_hid = st.hids[st.row] if st.hids else None
    sel = st.selection
    lines: list[Line] = []
    cell_lines: list[int] = []

    head: list[Run] = [
        (f"block {st.block + 1}/{len(song.blocks)}", _BOLD),
        (f"  {block.length}/{meter.bar_steps} steps  {meter}"
         + (f" {song.tempo_of(st.block):g} BPM" if block.tempo is not None else "")
         + f"  vel {st.velocity} "
         + velocity_char(st.velocity), _PLAIN)]
    if meter.allows_offsets:
        head.append((f"  offset {offset_text(st.note_offset)}", _PLAIN))
    if st.edit_step:
        head.append((f"  step +{st.edit_step}", _PLAIN))
    lines.append(tuple(head))

    numbers = {b: str(i + 1) for i, b in enumerate(meter.beats)}
    cell_lines.append(len(lines))
    lines.append(((" " * (width + 3), _PLAIN),
                  *_cells(block.length, beats, lambda s: (numbers.get(s, " "), _LABEL))))

    for r, hid in enumerate(st.hids):
        lines.append(_note_line(song, block, hid, r, st, beats, width, cursor_hid, sel))
        cell_lines.append(len(lines) - 1)

    sticking = st.sticking
    stale = sticking is None or sticking.revision != st.revision
    for name, attr in (("right hand", "right"), ("left hand", "left"), ("feet", "feet")):
        label = f"{name}{'…' if stale else ''}"
        marks = getattr(sticking, attr) if sticking else {}
        set_steps = sticking.set_steps if sticking else frozenset()

        def stick_cell(s, marks=marks, set_steps=set_steps):
            m = marks.get(s, " ")
            if stale:
                return m, _STALE
            style = _STICK.get(m.upper(), _LABEL)
            if (m, s) in set_steps:
                style = style + _SET
            return m, style

        cell_lines.append(len(lines))
        lines.append(((f"{label:<{width}}   ", _STALE if stale else _LABEL),
                      *_cells(block.length, beats, stick_cell)))
    lines.append(((cursor_text(song, block, cursor_hid, st.step), _LABEL),))
    return GridLines(tuple(lines), tuple(cell_lines), width + 3,
                     tuple(step_columns(meter, block.length)),
                     tuple(line_width(line) for line in lines))


def _note_line(song: Song, block: Block, hid: str, r: int, st: GridState, beats: set,
               width: int, cursor_hid, sel) -> Line:
    row = song.row(hid)
    runs: list[Run] = [
        (f"{hid:<{width}} ", _LABEL_CURSOR if hid == cursor_hid else _LABEL),
        ("M" if row.mute else ("S" if row.solo else " "), _MUTE if row.mute else _SOLO),
        (" ", _PLAIN)]
    cursor_step = st.step if r == st.row else None

    def note_cell(s):
        n = block.note(hid, s)
        if n is None:
            text, style = ("-", _EMPTY_BEAT) if s in beats or s % 4 == 0 else ("·", _EMPTY)
        else:
            level = min(4, (n.velocity - 1) * 5 // 128)
            text = note_char(n)
            style = _note_style(level, n.hand is not None)
        if s == cursor_step:
            style = style + _CURSOR
        return text, style

    selected = (sel[2], sel[3]) if sel and sel[0] <= r <= sel[1] else None
    return (*runs, *_cells(block.length, beats, note_cell, selected))


def cursor_text(song: Song, block: Block, hid: str | None, step: int) -> str:
    if hid is None:
        return "the kit has no hitpoints: add a drum in the kit editor (F2)"
    meter = block.meter or song.meter
    beat = meter.beat_of(step)
    sub = step - meter.beats[beat]
    where = f"{hid}  step {step + 1} (beat {beat + 1} + {sub}/32)"
    volume = f"   row volume {round(song.row(hid).volume * 100)} %"
    n = block.note(hid, step)
    if n is None:
        return f"{where}: empty{volume}"
    extra = "".join(f", {w}" for w in (
        {"R": "right hand (set)", "L": "left hand (set)"}.get(n.hand or ""),
        n.grace, f"hi-hat {n.hihat}" if n.hihat else None) if w)
    offset = f", offset {offset_text(n.offset)}" if n.offset else ""
    return f"{where}: velocity {n.velocity}{offset}{extra}{volume}"


def line_text(line: Line) -> Text:
    out = Text(no_wrap=True, overflow="crop")
    for text, style in line:
        out.append(text, style)
    return out


def grid_text(grid: GridLines) -> Text:
    """All the lines as one text (what the grid's ``render()`` returns)."""
    out = Text(no_wrap=True, overflow="crop")
    for i, line in enumerate(grid.lines):
        if i:
            out.append("\n")
        for text, style in line:
            out.append(text, style)
    return out


def line_cells(line: Line) -> list[Run]:
    """The line one run per cell (a run of several characters split up)."""
    out: list[Run] = []
    for text, style in line:
        out.extend((ch, style) for ch in text)
    return out


def changed_span(old: Line, new: Line) -> tuple[int, int] | None:
    """The cells [first, end) in which two lines differ, or None when they are equal.
    (The grid's characters are one cell wide each.)"""
    if old == new:
        return None
    a, b = line_cells(old), line_cells(new)
    n = min(len(a), len(b))
    first = next((i for i in range(n) if a[i] != b[i]), n)
    if len(a) != len(b):
        # Cells stand where they are counted from the left: an equal tail of a longer or
        # shorter line stands elsewhere on screen, so it is repainted too.
        return first, max(len(a), len(b))
    end = len(a)
    while end > first and a[end - 1] == b[end - 1]:
        end -= 1
    return first, max(end, first + 1)


def with_playhead(strip: Strip, x: int) -> Strip:
    """The strip with the playhead's field laid over cell ``x``."""
    length = strip.cell_length
    if x >= length:
        return strip
    # One new strip, the segment under x split in three (what divide, a styled middle
    # and join would give, without their four intermediate strips: this runs for every
    # line of cells at every step while playing).
    out: list[Segment] = []
    pos = 0
    for seg in strip:
        n = seg.cell_length
        if pos <= x < pos + n:
            before, rest = seg.split_cells(x - pos)
            cell, after = rest.split_cells(1)
            if before.text:
                out.append(before)
            out.extend(Segment.apply_style([cell], post_style=PLAYING))
            if after.text:
                out.append(after)
        else:
            out.append(seg)
        pos += n
    return Strip(out, length)
