"""The song editor's tracker grid: the current block, one row per hitpoint of the kit,
one column per 1/32 step, with the sticking (which hand or foot plays) under it.

The widget only draws and turns keys into commands; every edit goes through the app's
``apply`` (the Document), so undo, refusals and the derived data work the same way for
every key.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from rich.segment import Segment
from rich.style import Style
from rich.text import Text
from textual.binding import Binding
from textual.geometry import Region
from textual.strip import Strip
from textual.widget import Widget

from core.document import (
    AddBlock,
    CopyBlock,
    DeleteBlock,
    DeleteNote,
    SetMeter,
    SetRow,
    SetTempo,
    SetTitle,
    StrikeCell,
)
from core.song.model import STEPS_PER_QUARTER, VELOCITY_RANGE
from core.textview import velocity_char

VELOCITY_STEP = 8
TEMPO_STEP = 5.0
VOLUME_STEPS = 10  # a row's volume moves in tenths: 10 %
# Velocity as the light's intensity (SPEC §3): a colour per character of . : o O @.
_VELOCITY_COLOURS = ("#5f6f8f", "#7f9fcf", "#9fdfff", "#ffd75f", "#ff5f3f")
_EMPTY_BEAT = Style(color="#6c6c6c")
_EMPTY = Style(color="#3a3a3a")
_SEPARATOR = Style(color="#808080")
_CURSOR = Style(reverse=True, bold=True)
_PLAYING = Style(bgcolor="#005f00")
_LABEL = Style(color="#bcbcbc")
_LABEL_CURSOR = Style(color="#ffffff", bold=True)
_STALE = Style(color="#585858", italic=True)
_STICK = {"R": Style(color="#87d7ff", bold=True), "L": Style(color="#ffaf5f", bold=True),
          "B": Style(color="#ff5fff", bold=True)}


@dataclass
class Sticking:
    """Per step of the current block: the hands' and the feet's letters."""

    revision: int
    right: dict[int, str]
    left: dict[int, str]
    feet: dict[int, str]


def sticking_for_block(strokes: list, block: int, revision: int) -> Sticking:
    right: dict[int, str] = {}
    left: dict[int, str] = {}
    feet: dict[int, set[str]] = {}
    for s in strokes:
        if s.block != block or s.limb is None:
            continue
        if s.limb == "RH":
            right[s.step] = "R"
        elif s.limb == "LH":
            left[s.step] = "L"
        else:
            feet.setdefault(s.step, set()).add(s.limb[0])
    both = {k: ("B" if len(v) > 1 else next(iter(v))) for k, v in feet.items()}
    return Sticking(revision, right, left, both)


class SongGrid(Widget, can_focus=True):
    DEFAULT_CSS = """
    SongGrid { height: auto; width: 1fr; padding: 0 1; }
    SongGrid:focus { background: $boost; }
    """
    BINDINGS: ClassVar[list] = [
        Binding("up,k", "cursor(-1, 0)", "row", show=False),
        Binding("down,j", "cursor(1, 0)", "row", show=False),
        Binding("left,h", "cursor(0, -1)", "step", show=False),
        Binding("right,l", "cursor(0, 1)", "step", show=False),
        Binding("home", "cursor_to(0)", "first step", show=False),
        Binding("end", "cursor_to(-1)", "last step", show=False),
        Binding("space", "strike", "strike"),
        Binding("delete,x", "delete_note", "delete"),
        Binding("plus,right_square_bracket,equals_sign", "velocity(1)", "vel+", key_display="+"),
        Binding("minus,left_square_bracket", "velocity(-1)", "vel-", key_display="-"),
        Binding("comma", "offset(-1)", "early", key_display=","),
        Binding("full_stop", "offset(1)", "late", key_display="."),
        Binding("pagedown,n", "block(1)", "next block", key_display="n"),
        Binding("pageup,p", "block(-1)", "prev block", key_display="p"),
        Binding("a", "add_block", "add block"),
        Binding("c", "copy_block", "copy block"),
        Binding("d", "delete_block", "del block"),
        Binding("t", "tempo(-1)", "tempo-", show=False),
        Binding("T", "tempo(1)", "tempo+", show=False),
        Binding("m", "row_flag('mute')", "mute", show=False),
        Binding("s", "row_flag('solo')", "solo", show=False),
        Binding("less_than_sign", "row_volume(-1)", "row vol-", key_display="<", show=False),
        Binding("greater_than_sign", "row_volume(1)", "row vol+", key_display=">", show=False),
        Binding("M", "toggle_meter", "meter", show=False),
        Binding("N", "edit_title", "title", show=False),
        Binding("I", "import_file", "import", show=False),
    ]

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.block = 0
        self.row = 0
        self.step = 0
        self.velocity = 100
        self.note_offset = 0
        self._hid: str | None = None  # the cursor's row, kept when rows come and go
        self.sticking: Sticking | None = None
        self.play_at: tuple[int, int] | None = None  # (block, step) being heard
        # Drawing (link-friendly): ``render()`` builds the grid without the playhead; its
        # lines are cached as strips and the playhead is laid over one column in
        # ``render_line``, so a moving playhead repaints 1-cell regions, not the grid.
        self._cell_lines: list[tuple[int, int]] = []  # (line, x of step 0) of each cell row
        self._per_beat = STEPS_PER_QUARTER
        self._stale = True
        self._playhead_only = False

    # ---- state kept valid across edits -----------------------------------------------
    @property
    def doc(self):
        return self.app.doc

    def hids(self) -> list[str]:
        return self.doc.kit.hitpoint_ids()

    def clamp(self) -> None:
        song = self.doc.song
        self.block = min(max(self.block, 0), len(song.blocks) - 1)
        self.row = min(max(self.row, 0), max(0, len(self.hids()) - 1))
        self.step = min(max(self.step, 0), song.blocks[self.block].length - 1)
        if not song.meter.allows_offsets:
            self.note_offset = 0

    def follow_rows(self) -> None:
        """After an edit: keep the cursor on its hitpoint when the rows changed."""
        hids = self.hids()
        if self._hid in hids:
            self.row = hids.index(self._hid)
        self.clamp()
        self._hid = self.cursor_hid()

    def cursor_hid(self) -> str | None:
        hids = self.hids()
        return hids[self.row] if hids else None

    def cursor_seconds(self) -> float:
        song = self.doc.song
        return (song.block_start_step(self.block) + self.step) * song.step_seconds()

    def set_sticking(self, strokes: list, revision: int) -> None:
        self.sticking = sticking_for_block(strokes, self.block, revision)
        self._strokes = strokes
        self.refresh(layout=True)

    def _rebuild_sticking(self) -> None:
        if self.sticking is not None and hasattr(self, "_strokes"):
            self.sticking = sticking_for_block(self._strokes, self.block, self.sticking.revision)

    # ---- actions ------------------------------------------------------------------------
    def _moved(self) -> None:
        self.clamp()
        self._hid = self.cursor_hid()
        self.refresh(layout=True)
        self.app.cursor_moved()

    def action_cursor(self, drow: int, dstep: int) -> None:
        self.row += drow
        self.step += dstep
        self._moved()

    def action_cursor_to(self, step: int) -> None:
        self.step = step if step >= 0 else self.doc.song.blocks[self.block].length - 1
        self._moved()

    def action_block(self, delta: int) -> None:
        n = len(self.doc.song.blocks)
        new = min(max(self.block + delta, 0), n - 1)
        if new == self.block:
            self.app.status(f"block {self.block + 1} is the {'last' if delta > 0 else 'first'}")
            return
        self.block = new
        self._rebuild_sticking()
        self._moved()
        self.app.status(f"block {self.block + 1}/{n}")

    def action_strike(self) -> None:
        hid = self.cursor_hid()
        if hid is not None:
            self.app.apply(StrikeCell(self.block, hid, self.step, self.velocity, self.note_offset))

    def action_delete_note(self) -> None:
        hid = self.cursor_hid()
        if hid is not None:
            self.app.apply(DeleteNote(self.block, hid, self.step))

    def action_velocity(self, sign: int) -> None:
        lo, hi = VELOCITY_RANGE
        self.velocity = min(max(self.velocity + sign * VELOCITY_STEP, lo), hi)
        self.refresh()
        self.app.status(f"velocity {self.velocity}")

    def action_offset(self, delta: int) -> None:
        if not self.doc.song.meter.allows_offsets:
            self.app.status(f"{self.doc.song.meter} has no triplet offsets", error=True)
            return
        self.note_offset = min(max(self.note_offset + delta, -1), 1)
        self.refresh()
        self.app.status(f"offset {_offset_text(self.note_offset)} of a step")

    def action_add_block(self) -> None:
        if self.app.apply(AddBlock(self.block + 1)):
            self.block += 1
            self._moved()

    def action_copy_block(self) -> None:
        if self.app.apply(CopyBlock(self.block)):
            self.block += 1
            self._moved()

    def action_delete_block(self) -> None:
        if self.app.apply(DeleteBlock(self.block)):
            self._moved()

    def action_tempo(self, sign: int) -> None:
        self.app.apply(SetTempo(self.doc.song.tempo + sign * TEMPO_STEP))

    def action_row_flag(self, flag: str) -> None:
        hid = self.cursor_hid()
        if hid is None:
            return
        row = self.doc.song.row(hid)
        self.app.apply(SetRow(hid, **{flag: not getattr(row, flag)}))

    def action_row_volume(self, sign: int) -> None:
        """The row's volume 10 % down / up, kept within 0..100 %."""
        hid = self.cursor_hid()
        if hid is None:
            return
        tenths = round(self.doc.song.row(hid).volume * VOLUME_STEPS)
        new = min(max(tenths + sign, 0), VOLUME_STEPS)
        if new == tenths:
            self.app.status(f"{hid}: volume already {new * 100 // VOLUME_STEPS} %")
            return
        self.app.apply(SetRow(hid, volume=new / VOLUME_STEPS))

    def action_toggle_meter(self) -> None:
        """4/4 <-> 3/4 (a refusal, such as triplet offsets in 3/4, says why)."""
        meter = self.doc.song.meter
        to = (3, 4) if (meter.numerator, meter.denominator) == (4, 4) else (4, 4)
        self.app.apply(SetMeter(*to))

    def action_import_file(self) -> None:
        """A MIDI groove, a Hydrogen song or a Hydrogen kit (tui/importer.py)."""
        from tui import importer

        importer.ask(self.app)

    def action_edit_title(self) -> None:
        from tui.prompts import TextScreen

        def entered(text: str | None) -> None:
            if text is None:
                return
            title = text.strip()
            if title == self.doc.song.title:
                self.app.status("the title is unchanged")
            else:
                self.app.apply(SetTitle(title))

        self.app.push_screen(TextScreen(
            "the song's title", value=self.doc.song.title,
            check=lambda t: None if t.strip() else "a song needs a title (Escape keeps it)"),
            entered)

    # ---- the mouse, as in the thesis: click strikes, right click deletes ---------------
    def cell_at(self, x: int, y: int) -> tuple[int, int] | None:
        """(row, step) under content offset (x, y), or None off the note cells."""
        hids = self.hids()
        row = y - 2  # under the block line and the beat numbers
        if not 0 <= row < len(hids):
            return None
        song = self.doc.song
        per_beat = STEPS_PER_QUARTER * 4 // song.meter.denominator
        col = x - (max([len(h) for h in hids] + [8]) + 3)
        for s in range(song.blocks[self.block].length):
            if s and s % per_beat == 0:
                if col == 0:
                    return None  # a beat separator
                col -= 1
            if col == 0:
                return row, s
            col -= 1
        return None

    def on_click(self, event) -> None:
        at = event.get_content_offset(self)
        cell = self.cell_at(at.x, at.y) if at is not None else None
        if cell is None:
            return
        self.focus()
        self.row, self.step = cell
        self._moved()
        if event.button == 3:
            self.action_delete_note()
        elif event.button == 1:
            self.action_strike()

    # ---- drawing ------------------------------------------------------------------------
    def get_content_height(self, container, viewport, width: int) -> int:
        return len(self.hids()) + 7

    def render(self) -> Text:
        self.clamp()
        doc = self.doc
        song = doc.song
        block = song.blocks[self.block]
        hids = self.hids()
        per_beat = STEPS_PER_QUARTER * 4 // song.meter.denominator
        width = max([len(h) for h in hids] + [8])
        cursor_hid = self.cursor_hid()
        out = Text(no_wrap=True, overflow="crop")
        self._cell_lines = []
        self._per_beat = per_beat

        out.append(f"block {self.block + 1}/{len(song.blocks)}", Style(bold=True))
        out.append(f"  {block.length} × 1/32   velocity {self.velocity} "
                   f"{velocity_char(self.velocity)}   offset {_offset_text(self.note_offset)}\n")

        def cells(draw) -> None:
            plain = out.plain
            self._cell_lines.append((plain.count("\n"), len(plain) - plain.rfind("\n") - 1))
            for s in range(block.length):
                if s and s % per_beat == 0:
                    out.append("│", _SEPARATOR)
                text, style = draw(s)
                out.append(text, style)
            out.append("\n")

        out.append(" " * (width + 3))
        cells(lambda s: (str(s // per_beat + 1) if s % per_beat == 0 else " ", _LABEL))
        for r, hid in enumerate(hids):
            row = song.row(hid)
            out.append(f"{hid:<{width}} ", _LABEL_CURSOR if hid == cursor_hid else _LABEL)
            out.append("M" if row.mute else ("S" if row.solo else " "),
                       Style(color="#ff5f5f" if row.mute else "#5fff5f", bold=True))
            out.append(" ")

            def note_cell(s, hid=hid, r=r):
                n = block.note(hid, s)
                if n is None:
                    text, style = ("-", _EMPTY_BEAT) if s % 4 == 0 else ("·", _EMPTY)
                else:
                    level = min(4, (n.velocity - 1) * 5 // 128)
                    text = velocity_char(n.velocity) if not n.offset else (
                        "<" if n.offset < 0 else ">")
                    style = Style(color=_VELOCITY_COLOURS[level], bold=level >= 3)
                if r == self.row and s == self.step:
                    style = style + _CURSOR
                return text, style

            cells(note_cell)
        stale = self.sticking is None or self.sticking.revision != doc.revision
        for name, attr in (("right hand", "right"), ("left hand", "left"), ("feet", "feet")):
            label = f"{name}{'…' if stale else ''}"
            out.append(f"{label:<{width}}   ", _STALE if stale else _LABEL)
            marks = getattr(self.sticking, attr) if self.sticking else {}
            cells(lambda s, marks=marks: (marks.get(s, " "),
                                          _STALE if stale else _STICK.get(marks.get(s, ""), _LABEL)))
        out.append(self._cursor_line(block, cursor_hid, per_beat), _LABEL)
        return out

    # ---- the playhead, drawn over the cached lines ---------------------------------------
    def set_play_at(self, at: tuple[int, int] | None) -> None:
        """Move the playhead: only its old and new columns are repainted (unless the
        block changes, which redraws the grid)."""
        if at == self.play_at:
            return
        old, self.play_at = self.play_at, at
        if at is not None and at[0] != self.block:
            self.block = at[0]  # follow the music, as trackers do
            self._rebuild_sticking()
            self.refresh(layout=True)
            return
        regions = [r for r in (self._playhead_region(old), self._playhead_region(at)) if r]
        if regions:
            self._playhead_only = True
            try:
                self.refresh(*regions)
            finally:
                self._playhead_only = False

    def _playhead_x(self, at: tuple[int, int] | None) -> int | None:
        if at is None or at[0] != self.block or not self._cell_lines:
            return None
        return self._cell_lines[0][1] + at[1] + at[1] // self._per_beat

    def _playhead_region(self, at: tuple[int, int] | None) -> Region | None:
        x = self._playhead_x(at)
        if x is None:
            return None
        top, bottom = self._cell_lines[0][0], self._cell_lines[-1][0]
        return Region(x, top, 1, bottom - top + 1)

    def _set_dirty(self, *regions: Region) -> None:
        # Any repaint but the playhead's own rebuilds the cached lines on the next draw.
        if not (regions and self._playhead_only):
            self._stale = True
        super()._set_dirty(*regions)

    def render_line(self, y: int) -> Strip:
        if self._stale or self._render_cache.size != self.size:
            self._render_content()
            self._stale = False
        self._dirty_regions.clear()
        try:
            line = self._render_cache.lines[y]
        except IndexError:
            return Strip.blank(self.size.width, self.visual_style.rich_style)
        x = self._playhead_x(self.play_at)
        if x is None or x >= line.cell_length or not any(r == y for r, _ in self._cell_lines):
            return line
        left, cell, right = line.divide([x, x + 1, line.cell_length])
        cell = Strip(Segment.apply_style(cell, post_style=_PLAYING), 1)
        return Strip.join([left, cell, right])

    def _cursor_line(self, block, hid: str | None, per_beat: int) -> str:
        if hid is None:
            return "the kit has no hitpoints: add a drum in the kit editor (F2)"
        beat, sub = divmod(self.step, per_beat)
        where = f"{hid}  step {self.step + 1} (beat {beat + 1} + {sub}/32)"
        volume = f"   row volume {round(self.doc.song.row(hid).volume * 100)} %"
        n = block.note(hid, self.step)
        if n is None:
            return f"{where}: empty{volume}"
        return f"{where}: velocity {n.velocity}, offset {_offset_text(n.offset)}{volume}"


def _offset_text(offset: int) -> str:
    return {-1: "-1/3", 0: "0", 1: "+1/3"}[offset]
