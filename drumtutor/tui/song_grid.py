"""The song editor's tracker grid: the current block, one row per hitpoint of the kit,
one column per 1/32 step, beats separated as the meter groups them (dotted quarters in the
compound meters, 2+2+3 in 7/8), with the sticking (which hand or foot plays) under it.

Editing follows tracker habits: shift+arrows select a range across rows and steps; copy,
cut, paste, clear and duplicate it; fill a row with every Nth step; velocity presets on
the digits; an edit step that moves the cursor on after each note.

The widget only draws and turns keys into commands; every edit goes through the app's
``apply`` (the Document), so undo, refusals and the derived data work the same way for
every key.
"""
from __future__ import annotations

import copy
from dataclasses import replace
from typing import ClassVar

from rich.text import Text
from textual.binding import Binding
from textual.geometry import Region
from textual.strip import Strip
from textual.visual import Visual, visualize
from textual.widget import Widget

from drumtutor.core.edit.document import (
    AddBlock,
    CopyBlock,
    DeleteBlock,
    DeleteNote,
    EditNotes,
    ResizeBlock,
    SetMeter,
    SetRow,
    SetTempo,
    SetTitle,
    StrikeCell,
)
from drumtutor.core.song.model import (
    GRACES,
    HIHAT_STATES,
    SUPPORTED_METERS,
    TEMPO_RANGE,
    TICKS_PER_STEP,
    VELOCITY_RANGE,
    Meter,
    Note,
)
from drumtutor.core.song.textview import velocity_char
from drumtutor.tui import grid_render
from drumtutor.tui.grid_render import (
    GridLines,
    GridState,
    Sticking,
    label_width,
    meter_label,
    offset_text,
    step_columns,
)

VELOCITY_STEP = 8
VOLUME_STEPS = 10  # a row's volume moves in tenths: 10 %
# Digits set the velocity as a drummer names it (each has its own character . : o O @).
VELOCITY_PRESETS = {"1": ("ghost", 25), "2": ("soft", 50), "3": ("medium", 75),
                    "4": ("loud", 100), "5": ("accent", 127)}
EDIT_STEPS = (0, 1, 2, 4, 8)
_STRIP_CACHE_LINES = 512  # converted lines kept (a song's blocks, cursor places, ...)


def sticking_for_block(strokes: list, block: int, revision: int) -> Sticking:
    right: dict[int, str] = {}
    left: dict[int, str] = {}
    feet: dict[int, set[str]] = {}
    set_steps: set[tuple[str, int]] = set()
    for s in strokes:
        if s.block != block or s.limb is None:
            continue
        grace = getattr(s, "grace", 0)
        if s.limb in ("RH", "LH"):
            marks = right if s.limb == "RH" else left
            letter = s.limb[0]
            if grace:
                marks.setdefault(s.step, letter.lower())  # the main note's letter wins
            else:
                marks[s.step] = letter
                if getattr(s, "set_hand", None):
                    set_steps.add((letter, s.step))
        else:
            feet.setdefault(s.step, set()).add(s.limb[0])
    both = {k: ("B" if len(v) > 1 else next(iter(v))) for k, v in feet.items()}
    return Sticking(revision, right, left, both, frozenset(set_steps))


class SongGrid(Widget, can_focus=True):
    DEFAULT_CSS = """
    SongGrid { height: auto; width: auto; min-width: 100%; padding: 0 1; }
    SongGrid:focus { background: $boost; }
    """
    BINDINGS: ClassVar[list] = [
        Binding("up,k", "cursor(-1, 0)", "row", show=False),
        Binding("down,j", "cursor(1, 0)", "row", show=False),
        Binding("left,h", "cursor(0, -1)", "step", show=False),
        Binding("right,l", "cursor(0, 1)", "step", show=False),
        Binding("shift+up", "select(-1, 0)", "select", show=False),
        Binding("shift+down", "select(1, 0)", "select", show=False),
        Binding("shift+left", "select(0, -1)", "select", show=False),
        Binding("shift+right", "select(0, 1)", "select", show=False),
        Binding("escape", "unselect", "unselect", show=False),
        Binding("home", "cursor_to(0)", "first step", show=False),
        Binding("end", "cursor_to(-1)", "last step", show=False),
        Binding("w", "beat(1)", "next beat", show=False),
        Binding("b", "beat(-1)", "prev beat", show=False),
        Binding("space", "strike", "strike"),
        Binding("delete,x", "delete_note", "delete"),
        Binding("plus,right_square_bracket,equals_sign", "velocity(1)", "vel+", key_display="+"),
        Binding("minus,left_square_bracket", "velocity(-1)", "vel-", key_display="-"),
        *[Binding(k, f"preset('{k}')", name, show=False) for k, (name, _) in
          VELOCITY_PRESETS.items()],
        Binding("comma", "offset(-1)", "early", key_display=","),
        Binding("full_stop", "offset(1)", "late", key_display="."),
        # Where the block's meter has no offsets the two above are hidden (check_action)
        # and these say why instead.
        Binding("comma,full_stop", "no_offset", "no offsets", show=False),
        Binding("e", "edit_step", "edit step", show=False),
        Binding("ctrl+c,y", "copy", "copy", show=False),
        Binding("ctrl+x", "cut", "cut", show=False),
        Binding("ctrl+v", "paste", "paste", show=False),
        Binding("D", "duplicate", "duplicate", show=False),
        Binding("f", "fill", "fill", show=False),
        Binding("R", "hand('R')", "right hand", show=False),
        Binding("L", "hand('L')", "left hand", show=False),
        Binding("g", "grace", "flam/drag", show=False),
        Binding("o", "hihat", "hi-hat", show=False),
        Binding("pagedown,n", "block(1)", "next block", key_display="n"),
        Binding("pageup,p", "block(-1)", "prev block", key_display="p"),
        Binding("a", "add_block", "add block"),
        Binding("c", "copy_block", "copy block"),
        Binding("C", "copy_block_times", "copies", show=False),
        Binding("K", "move_block(-1)", "block earlier", show=False),
        Binding("J", "move_block(1)", "block later", show=False),
        Binding("d", "delete_block", "del block"),
        Binding("number_sign", "block_length", "block length", show=False),
        Binding("t", "tempo_prompt", "tempo", show=False),
        Binding("left_curly_bracket", "tempo(-1)", "tempo-", show=False),
        Binding("right_curly_bracket", "tempo(1)", "tempo+", show=False),
        Binding("m", "row_flag('mute')", "mute", show=False),
        Binding("s", "row_flag('solo')", "solo", show=False),
        Binding("less_than_sign", "row_volume(-1)", "row vol-", key_display="<", show=False),
        Binding("greater_than_sign", "row_volume(1)", "row vol+", key_display=">", show=False),
        Binding("M", "choose_meter", "meter", show=False),
        Binding("B", "block_settings", "block meter/tempo", show=False),
        Binding("percent_sign", "app.speed", "speed", show=False),
        Binding("T", "app.trainer", "trainer", show=False),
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
        self.edit_step = 0
        self.anchor: tuple[int, int] | None = None  # (row, step) where a selection began
        # (rows, steps, {(drow, dstep): Note}) copied; pasted anywhere, any block
        self.clipboard: tuple[int, int, dict] | None = None
        self._hid: str | None = None  # the cursor's row, kept when rows come and go
        self.sticking: Sticking | None = None
        self.play_at: tuple[int, int] | None = None  # (block, step) being heard
        self._sticking_blocks: dict[int, list] = {}  # the strokes of each block
        self._sticking_revision = -1
        # Drawing (link-friendly, see "drawing" below): the lines as last drawn, their
        # strips, and the strips of every line converted lately.
        self._grid: GridLines | None = None
        self._stale = True  # the lines must be drawn again
        self._strips: list[Strip] = []
        self._rows: list[int] = []  # the first strip of each line
        self._cell_rows: set[int] = set()  # the strips that carry the playhead
        self._shown_playhead_x: int | None = None  # where the last paint laid it
        self._strips_key: tuple | None = None
        self._strip_cache: dict[tuple, list[Strip]] = {}
        self._layout_key: tuple | None = None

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
        if self.anchor is not None:
            r, s = self.anchor
            self.anchor = (min(max(r, 0), max(0, len(self.hids()) - 1)),
                           min(max(s, 0), song.blocks[self.block].length - 1))
        if not song.meter_of(self.block).allows_offsets:
            self.note_offset = 0

    def _offer_offsets(self) -> None:
        """The block's meter decides whether , . are offered; the footer is redrawn only
        when that changes (a bindings refresh recomposes it whole)."""
        offsets = self.meter.allows_offsets
        if offsets != getattr(self, "_offsets_offered", True):
            self._offsets_offered = offsets
            self.refresh_bindings()

    @property
    def meter(self) -> Meter:
        """The cursor's block's meter (its own, else the song's)."""
        return self.doc.song.meter_of(self.block)

    def check_action(self, action: str, parameters: tuple[object, ...]) -> bool | None:
        """The triplet offset keys exist (and show in the footer) only where the block's
        meter allows offsets; elsewhere the same keys say why (``no_offset``)."""
        if action == "offset":
            return self.meter.allows_offsets
        return True

    def follow_rows(self) -> None:
        """After an edit: keep the cursor on its hitpoint when the rows changed."""
        hids = self.hids()
        if self._hid in hids:
            self.row = hids.index(self._hid)
        self.clamp()
        self._hid = self.cursor_hid()
        self._offer_offsets()  # an undo may have changed the block's meter

    def cursor_hid(self) -> str | None:
        hids = self.hids()
        return hids[self.row] if hids else None

    def cursor_seconds(self) -> float:
        from drumtutor.core.timeline.tempomap import TempoMap

        song = self.doc.song
        return TempoMap.of_song(song).seconds(
            (song.block_start_step(self.block) + self.step) * TICKS_PER_STEP)

    def set_sticking(self, strokes: list, revision: int) -> None:
        """The planner's strokes for ``revision``: grouped by block once, so following
        the playhead into the next block is a look-up, not a pass over the song."""
        by_block: dict[int, list] = {}
        for s in strokes:
            by_block.setdefault(s.block, []).append(s)
        self._sticking_blocks = by_block
        self._sticking_revision = revision
        self._rebuild_sticking()
        self.repaint()

    def _rebuild_sticking(self) -> None:
        if self._sticking_revision >= 0:
            self.sticking = sticking_for_block(self._sticking_blocks.get(self.block, []),
                                               self.block, self._sticking_revision)

    # ---- the selection ------------------------------------------------------------------
    def selection(self) -> tuple[int, int, int, int] | None:
        """(first row, last row, first step, last step) selected, or None."""
        if self.anchor is None:
            return None
        r0, s0 = self.anchor
        return min(r0, self.row), max(r0, self.row), min(s0, self.step), max(s0, self.step)

    def _targets(self) -> tuple[int, int, int, int]:
        """The selection, or the cursor's cell."""
        return self.selection() or (self.row, self.row, self.step, self.step)

    def _cells(self, sel) -> list[tuple[str, int]]:
        hids = self.hids()
        r0, r1, s0, s1 = sel
        return [(hids[r], s) for r in range(r0, r1 + 1) for s in range(s0, s1 + 1)]

    def action_select(self, drow: int, dstep: int) -> None:
        if self.anchor is None:
            self.anchor = (self.row, self.step)
        self.row += drow
        self.step += dstep
        self._moved()
        r0, r1, s0, s1 = self.selection()
        self.app.status(f"selected {r1 - r0 + 1} row(s) × {s1 - s0 + 1} step(s): "
                        "y copy, ^x cut, x clear, D duplicate, f fill, 1-5 velocity")

    def action_unselect(self) -> None:
        if self.anchor is not None:
            self.anchor = None
            self.repaint()
            self.app.status("selection cleared")

    # ---- actions ------------------------------------------------------------------------
    def _moved(self) -> None:
        self.clamp()
        self._hid = self.cursor_hid()
        self.redraw()
        self._offer_offsets()
        self.call_after_refresh(self._show_cursor)
        self.app.cursor_moved()

    def redraw(self) -> None:
        """Repaint; the screen's layout only when the grid's size may have changed (the
        rows, the labels, the block's length): a layout pass costs every key."""
        song = self.doc.song
        key = (tuple(self.hids()), song.blocks[min(self.block, len(song.blocks) - 1)].length,
               song.meter_of(min(self.block, len(song.blocks) - 1)))
        self.repaint(layout=key != self._layout_key)
        self._layout_key = key

    def _show_cursor(self) -> None:
        """Scroll the editor (a small terminal) so the cursor's cell stays in sight."""
        parent = self.parent
        if parent is None or not hasattr(parent, "scroll_to_region"):
            return
        cols = self._columns(self.doc.song.blocks[self.block].length)
        x = 1 + self._label_width() + 3 + cols[min(self.step, len(cols) - 1)]
        y = 2 + self.row
        at = self.virtual_region
        parent.scroll_to_region(Region(at.x + max(0, x - 4), at.y + max(0, y - 1), 9, 3),
                                animate=False, immediate=True)

    def action_cursor(self, drow: int, dstep: int) -> None:
        self.anchor = None
        self.row += drow
        self.step += dstep
        self._moved()

    def action_cursor_to(self, step: int) -> None:
        self.anchor = None
        self.step = step if step >= 0 else self.doc.song.blocks[self.block].length - 1
        self._moved()

    def action_beat(self, delta: int) -> None:
        """To the next / previous beat's first step (as the meter groups the bar); past
        the block's end or start, into the next / previous block."""
        song = self.doc.song
        self.anchor = None
        length = song.blocks[self.block].length
        starts = [b for b in self.meter.beats if b < length]
        if delta > 0:
            later = [b for b in starts if b > self.step]
            if later:
                self.step = later[0]
            elif self.block + 1 < len(song.blocks):
                self.block += 1
                self.step = 0
                self._rebuild_sticking()
        else:
            earlier = [b for b in starts if b < self.step]
            if earlier:
                self.step = earlier[-1]
            elif self.block > 0:
                self.block -= 1
                prev = song.blocks[self.block].length
                self.step = max(b for b in self.meter.beats if b < prev)
                self._rebuild_sticking()
        self._moved()
        beat = self.meter.beat_of(self.step)
        self.app.status(f"block {self.block + 1} beat {beat + 1}")

    def action_block(self, delta: int) -> None:
        n = len(self.doc.song.blocks)
        new = min(max(self.block + delta, 0), n - 1)
        if new == self.block:
            self.app.status(f"block {self.block + 1} is the {'last' if delta > 0 else 'first'}")
            return
        self.anchor = None
        self.block = new
        self._rebuild_sticking()
        self._moved()
        self.app.status(f"block {self.block + 1}/{n}")

    def action_strike(self) -> None:
        hid = self.cursor_hid()
        if hid is None:
            return
        if self.app.apply(StrikeCell(self.block, hid, self.step, self.velocity,
                                     self.note_offset)) and self.edit_step:
            self.step = min(self.step + self.edit_step,
                            self.doc.song.blocks[self.block].length - 1)
            self._moved()

    def action_delete_note(self) -> None:
        sel = self.selection()
        if sel is not None:
            self.app.apply(EditNotes(self.block, dict.fromkeys(self._cells(sel)),
                                     what="cleared"))
            return
        hid = self.cursor_hid()
        if hid is not None:
            self.app.apply(DeleteNote(self.block, hid, self.step))

    def action_velocity(self, sign: int) -> None:
        lo, hi = VELOCITY_RANGE
        self.velocity = min(max(self.velocity + sign * VELOCITY_STEP, lo), hi)
        self.repaint()
        self.app.status(f"velocity {self.velocity}")

    def action_preset(self, key: str) -> None:
        """The velocity for new notes; on a selection, its notes get it too."""
        name, v = VELOCITY_PRESETS[key]
        self.velocity = v
        self.repaint()
        sel = self.selection()
        if sel is not None:
            self._change_notes(sel, lambda n: replace(n, velocity=v), f"{name} ({v})")
        else:
            self.app.status(f"velocity {v} ({name} {velocity_char(v)})")

    def action_no_offset(self) -> None:
        self.app.status(f"block {self.block + 1} is in {self.meter}: it has no triplet "
                        "offsets (only 2/4, 4/4, 5/4, 7/4)", error=True)

    def action_offset(self, delta: int) -> None:
        if not self.meter.allows_offsets:
            self.action_no_offset()
            return
        self.note_offset = min(max(self.note_offset + delta, -1), 1)
        self.repaint()
        self.app.status(f"offset {offset_text(self.note_offset)} of a step")

    def action_edit_step(self) -> None:
        i = EDIT_STEPS.index(self.edit_step) if self.edit_step in EDIT_STEPS else 0
        self.edit_step = EDIT_STEPS[(i + 1) % len(EDIT_STEPS)]
        self.repaint()
        self.app.status(f"edit step {self.edit_step}: Space then moves the cursor "
                        f"{self.edit_step} step(s) on" if self.edit_step else
                        "edit step 0: the cursor stays after Space")

    # ---- the clipboard ------------------------------------------------------------------
    def _copy(self, sel) -> None:
        block = self.doc.song.blocks[self.block]
        hids = self.hids()
        r0, r1, s0, s1 = sel
        notes = {(r - r0, s - s0): copy.copy(n) for r in range(r0, r1 + 1)
                 for s in range(s0, s1 + 1) if (n := block.note(hids[r], s)) is not None}
        self.clipboard = (r1 - r0 + 1, s1 - s0 + 1, notes)

    def action_copy(self) -> None:
        sel = self._targets()
        self._copy(sel)
        rows, steps, notes = self.clipboard
        self.app.status(f"copied {len(notes)} note(s) ({rows} row(s) × {steps} step(s)): "
                        "^v pastes at the cursor")

    def action_cut(self) -> None:
        sel = self._targets()
        self._copy(sel)
        self.app.apply(EditNotes(self.block, dict.fromkeys(self._cells(sel)), what="cut"))

    def _paste_cells(self, row: int, step: int) -> tuple[dict, int]:
        """The clipboard laid at (row, step): the cells it covers (empties included) and
        how many of its notes fall outside the block or below the last row."""
        rows, steps, notes = self.clipboard
        hids = self.hids()
        length = self.doc.song.blocks[self.block].length
        cells: dict = {}
        lost = 0
        for dr in range(rows):
            for ds in range(steps):
                r, s = row + dr, step + ds
                n = notes.get((dr, ds))
                if r >= len(hids) or s >= length:
                    lost += n is not None
                    continue
                cells[(hids[r], s)] = copy.copy(n) if n is not None else None
        return cells, lost

    def action_paste(self) -> None:
        if self.clipboard is None:
            self.app.status("nothing copied yet: select with shift+arrows, then y", error=True)
            return
        cells, lost = self._paste_cells(self.row, self.step)
        if self.app.apply(EditNotes(self.block, cells, what="pasted")) and lost:
            self.app.status(f"{self.app.message}; {lost} note(s) fell outside the block")

    def action_duplicate(self) -> None:
        """The selection again right after itself (the block again, without one)."""
        sel = self.selection()
        if sel is None:
            self.action_copy_block()
            return
        r0, r1, s0, s1 = sel
        saved = self.clipboard
        self._copy(sel)
        cells, lost = self._paste_cells(r0, s1 + 1)
        self.clipboard = saved
        if not cells:
            self.app.status("no room after the selection in this block", error=True)
            return
        if self.app.apply(EditNotes(self.block, cells, what="duplicated")):
            width = s1 - s0 + 1
            self.anchor = (r0, min(s0 + width, s1 + width))
            self.row, self.step = r1, s1 + width
            self._moved()
            if lost:
                self.app.status(f"{self.app.message}; {lost} note(s) fell outside the block")

    def action_fill(self) -> None:
        """Every Nth step of the row (from the cursor), or of the selection's rows and
        steps, gets a note at the current velocity (other notes stay)."""
        from drumtutor.tui.prompts import TextScreen

        sel = self.selection()
        r0, r1, s0, s1 = sel or (self.row, self.row, self.step,
                                 self.doc.song.blocks[self.block].length - 1)
        hids = self.hids()
        if not hids:
            return

        def check(text: str) -> str | None:
            try:
                n = int(text.strip())
            except ValueError:
                return f"{text.strip()!r}: a whole number of steps, e.g. 4 for eighths"
            return None if 1 <= n <= 32 else "every 1..32 steps"

        def entered(text: str | None) -> None:
            if text is None:
                return
            n = int(text.strip())
            cells = {(hids[r], s): Note(self.velocity, self.note_offset)
                     for r in range(r0, r1 + 1) for s in range(s0, s1 + 1, n)}
            self.app.apply(EditNotes(self.block, cells, what=f"filled every {n} steps"))

        rows = hids[r0] if r0 == r1 else f"{r1 - r0 + 1} rows"
        self.app.push_screen(TextScreen(
            f"fill {rows}, steps {s0 + 1}..{s1 + 1}, velocity {self.velocity}: every N "
            "steps (4 = eighths, 8 = quarters)", "4", "4", check=check), entered)

    # ---- what a note says: hand, grace, hi-hat -------------------------------------------
    def _change_notes(self, sel, change, what: str) -> None:
        block = self.doc.song.blocks[self.block]
        cells = {c: change(n) for c in self._cells(sel) if (n := block.note(*c)) is not None}
        if not cells:
            self.app.status("no note here: write one first (Space)", error=True)
            return
        self.app.apply(EditNotes(self.block, cells, what=what))

    def _first_note(self, sel) -> Note | None:
        block = self.doc.song.blocks[self.block]
        return next((n for c in self._cells(sel) if (n := block.note(*c)) is not None), None)

    def action_hand(self, hand: str) -> None:
        """Sets the note's hand (R or L, kept by the planner); again: automatic."""
        sel = self._targets()
        first = self._first_note(sel)
        new = None if first is not None and first.hand == hand else hand
        word = {"R": "right hand (set)", "L": "left hand (set)", None: "hand automatic"}[new]
        self._change_notes(sel, lambda n: replace(n, hand=new), word)

    def action_grace(self) -> None:
        """None -> flam -> drag -> none."""
        sel = self._targets()
        first = self._first_note(sel)
        order = (None, *GRACES)
        new = order[(order.index(first.grace) + 1) % len(order)] if first else None
        self._change_notes(sel, lambda n: replace(n, grace=new), new or "no grace note")

    def action_hihat(self) -> None:
        """On a hi-hat stick row: as written -> open -> half -> closed -> as written."""
        sel = self._targets()
        first = self._first_note(sel)
        order = (None, *HIHAT_STATES)
        new = order[(order.index(first.hihat) + 1) % len(order)] if first else None
        self._change_notes(sel, lambda n: replace(n, hihat=new),
                           f"hi-hat {new}" if new else "hi-hat as the hitpoint plays")

    # ---- blocks -------------------------------------------------------------------------
    def action_add_block(self) -> None:
        # The new block goes on in this block's own meter and tempo (a section goes on).
        b = self.doc.song.blocks[self.block]
        if self.app.apply(AddBlock(self.block + 1, meter=b.meter, tempo=b.tempo)):
            self.block += 1
            self.anchor = None
            self._rebuild_sticking()
            self._moved()

    def action_copy_block(self) -> None:
        if self.app.apply(CopyBlock(self.block)):
            self.block += 1
            self.anchor = None
            self._rebuild_sticking()
            self._moved()

    def action_move_block(self, delta: int) -> None:
        """The cursor's block one place earlier or later in the song (the cursor goes with
        it): sections can be put in order after they are written."""
        from drumtutor.core.edit.document import MoveBlock

        to = self.block + delta
        if not 0 <= to < len(self.doc.song.blocks):
            self.app.status("the first block" if delta < 0 else "the last block")
            return
        if self.app.apply(MoveBlock(self.block, to)):
            self.block = to
            self.anchor = None
            self._rebuild_sticking()
            self._moved()

    def action_copy_block_times(self) -> None:
        """The block copied N times after itself (16 bars of a groove in one go); one
        undo step."""
        from drumtutor.core.edit.document import CopyBlocks
        from drumtutor.tui.prompts import TextScreen

        def check(text: str) -> str | None:
            try:
                n = int(text.strip())
            except ValueError:
                return f"{text.strip()!r}: how many copies, e.g. 15"
            return None if 1 <= n <= 256 else "1..256 copies"

        def entered(text: str | None) -> None:
            if text is not None and self.app.apply(CopyBlocks(self.block, int(text))):
                self.anchor = None
                self._moved()

        self.app.push_screen(TextScreen(f"copies of block {self.block + 1} after it:", "15",
                                        "15", check=check), entered)

    def action_delete_block(self) -> None:
        if self.app.apply(DeleteBlock(self.block)):
            self.anchor = None
            self._rebuild_sticking()
            self._moved()

    def action_block_length(self) -> None:
        """The block's length: steps (1..a bar) or beats ("3b")."""
        from drumtutor.tui.prompts import TextScreen

        meter = self.meter
        bar = meter.bar_steps

        def steps_of(text: str) -> int | None:
            t = text.strip().lower()
            try:
                if t.endswith("b"):
                    n = int(t[:-1])
                    beats = [*meter.beats, bar]
                    return beats[n] if 1 <= n < len(beats) else None
                return int(t)
            except ValueError:
                return None

        def check(text: str) -> str | None:
            n = steps_of(text)
            if n is None:
                return (f"{text.strip()!r}: steps (1..{bar}) or beats (1b..{len(meter.beats)}b)")
            return None if 1 <= n <= bar else f"a block is 1..{bar} steps (a bar of {meter})"

        def entered(text: str | None) -> None:
            if text is not None:
                n = steps_of(text)
                if n != self.doc.song.blocks[self.block].length:
                    self.app.apply(ResizeBlock(self.block, n))

        length = self.doc.song.blocks[self.block].length
        self.app.push_screen(TextScreen(
            f"block {self.block + 1} length: 1/32 steps (a bar of {meter} is {bar}) or "
            f"beats, e.g. 2b", str(bar), str(length), check=check), entered)

    # ---- song settings ------------------------------------------------------------------
    def action_tempo(self, sign: int) -> None:
        self.app.apply(SetTempo(self.doc.song.tempo + sign))

    def action_tempo_prompt(self) -> None:
        from drumtutor.tui.prompts import TextScreen

        lo, hi = TEMPO_RANGE

        def check(text: str) -> str | None:
            try:
                bpm = float(text.strip())
            except ValueError:
                return f"{text.strip()!r} is not a number of beats per minute"
            return None if lo <= bpm <= hi else f"the tempo is {lo:g}..{hi:g} BPM"

        def entered(text: str | None) -> None:
            if text is not None and float(text) != self.doc.song.tempo:
                self.app.apply(SetTempo(float(text)))

        own = sum(b.tempo is not None for b in self.doc.song.blocks)
        also = (f"; {own} block(s) with a tempo of their own keep it (B)" if own else "")
        self.app.push_screen(TextScreen(f"the song's tempo (BPM), e.g. 72{also}", "72",
                                        f"{self.doc.song.tempo:g}", check=check), entered)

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

    def action_choose_meter(self) -> None:
        """One of the supported meters (a refusal, such as triplet offsets in 6/8, says
        why and changes nothing)."""
        from drumtutor.tui.prompts import ChoiceScreen

        now = self.doc.song.meter
        options = [(f"{n}/{d}", ("● " if (n, d) == (now.numerator, now.denominator)
                                 else "  ") + meter_label(Meter(n, d)))
                   for n, d in SUPPORTED_METERS]

        def chosen(oid: str | None) -> None:
            if oid is None or oid == str(self.doc.song.meter):
                return
            m = Meter.parse(oid)
            self.app.apply(SetMeter(m.numerator, m.denominator))

        self.app.push_screen(ChoiceScreen(f"the song's meter (now {now}; a block's own: B):",
                                          options), chosen)

    def action_toggle_meter(self) -> None:
        self.action_choose_meter()

    def action_block_settings(self) -> None:
        """The block's own meter and tempo (drumtutor/tui/block_settings.py)."""
        from drumtutor.tui import block_settings

        block_settings.ask(self)

    def action_import_file(self) -> None:
        """A MIDI groove, a Hydrogen song or a Hydrogen kit (drumtutor/tui/importer.py)."""
        from drumtutor.tui import importer

        importer.ask(self.app)

    def action_edit_title(self) -> None:
        from drumtutor.tui.prompts import TextScreen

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
    def _label_width(self) -> int:
        return label_width(self.hids())

    def _columns(self, length: int) -> list[int]:
        """The column (after the labels) of each step: a separator before each beat."""
        return step_columns(self.meter, length)

    def cell_at(self, x: int, y: int) -> tuple[int, int] | None:
        """(row, step) under content offset (x, y), or None off the note cells."""
        hids = self.hids()
        row = y - 2  # under the block line and the beat numbers
        if not 0 <= row < len(hids):
            return None
        col = x - (self._label_width() + 3)
        cols = self._columns(self.doc.song.blocks[self.block].length)
        return (row, cols.index(col)) if col in cols else None

    def on_click(self, event) -> None:
        at = event.get_content_offset(self)
        cell = self.cell_at(at.x, at.y) if at is not None else None
        if cell is None:
            return
        self.focus()
        self.anchor = None
        self.row, self.step = cell
        self._moved()
        if event.button == 3:
            self.action_delete_note()
        elif event.button == 1:
            self.action_strike()

    # ---- drawing ------------------------------------------------------------------------
    # The picture is ``drumtutor/tui/grid_render.py``'s lines of styled runs. Each line becomes
    # strips through Textual's own conversion (so the picture is exactly Textual's), once:
    # the strips are cached by the line's runs. A repaint of the grid compares the new
    # lines with those drawn before and refreshes only the cells that differ, through
    # Textual's public ``refresh(*regions)`` as its DataTable does (Textual then renders
    # again only those lines); the playhead is laid over the cached strips of one column
    # (``render_line``).
    def get_content_height(self, container, viewport, width: int) -> int:
        return len(self.hids()) + 7

    def get_content_width(self, container, viewport) -> int:
        cols = self._columns(self.doc.song.blocks[self.block].length)
        return self._label_width() + 3 + (cols[-1] + 1 if cols else 0)

    def _state(self) -> GridState:
        self.clamp()
        return GridState(self.doc.song, self.block, tuple(self.hids()), self.row, self.step,
                         self.selection(), self.velocity, self.note_offset, self.edit_step,
                         self.sticking, self.doc.revision)

    def _lines(self) -> GridLines:
        """The grid's lines now (drawn again after any change but the playhead's)."""
        if self._stale or self._grid is None:
            self._grid = grid_render.draw(self._state())
            self._stale = False
        return self._grid

    def render(self) -> Text:
        return grid_render.grid_text(self._lines())

    @property
    def _cell_lines(self) -> list[tuple[int, int]]:
        """(screen line, x of step 0) of each line of cells, as last drawn."""
        grid, rows = self._grid, self._rows
        if grid is None or not rows:
            return []
        return [(rows[i], grid.x0) for i in grid.cell_lines]

    def _convert(self, line, y: int, width: int) -> list[Strip]:
        """Line ``y``'s strips by Textual's own conversion, cached by its runs (a line
        wider than the grid wraps as the whole text would). The line is converted below
        ``y`` blank lines: the strips carry the offsets (x, y) of their cells, as in the
        whole text's, for the mouse."""
        key = (line, y, width, self.visual_style)
        strips = self._strip_cache.get(key)
        if strips is None:
            if len(self._strip_cache) >= _STRIP_CACHE_LINES:
                self._strip_cache.clear()
            text = Text("\n" * y, no_wrap=True, overflow="crop")
            text.append_text(grid_render.line_text(line))
            strips = Visual.to_strips(self, visualize(self, text), width, None,
                                      self.visual_style)[y:]
            self._strip_cache[key] = strips
        return strips

    def _strips_now(self) -> list[Strip]:
        grid = self._lines()
        key = (grid, self.size, self.visual_style, self.text_selection)
        if key == self._strips_key:
            return self._strips
        width, height = self.size
        if self.text_selection is not None:
            # A mouse selection spans lines: Textual's conversion of the whole text.
            strips = Visual.to_strips(self, visualize(self, self.render()), width, height,
                                      self.visual_style)
            rows = list(range(len(grid.lines)))
        else:
            strips, rows = [], []
            for line in grid.lines:
                rows.append(len(strips))
                strips.extend(self._convert(line, len(strips), width))
            strips = strips[:height]
        self._strips, self._rows, self._strips_key = strips, rows, key
        self._cell_rows = {rows[i] for i in grid.cell_lines if i < len(rows)}
        return strips

    def _changed_regions(self, drawn: GridLines | None) -> list[Region] | None:
        """The cells (content regions) that differ between the lines ``drawn`` before and
        the lines now; None where all of the grid must be painted again."""
        drawn_key = self._strips_key
        if drawn is None or drawn_key is None:
            return None
        if drawn_key[1:] != (self.size, self.visual_style, None):
            return None  # resized, refocused, a mouse selection: all of it
        width = self.size.width
        new = self._lines()
        if (len(new.lines) != len(drawn.lines) or len(new.lines) > self.size.height
                or max(new.widths + drawn.widths) > width):
            return None  # lines come or go or wrap: all of it
        changed = []
        for y, (old, line) in enumerate(zip(drawn.lines, new.lines)):
            span = grid_render.changed_span(old, line)
            if span is not None:
                x0, x1 = span
                changed.append(Region(x0, y, x1 - x0, 1))
        # The playhead is laid over the strips, not drawn in the lines: when it moved since
        # it was painted (into the next block, say), the column it was painted on and the
        # one it is on now are repainted too, or the old one stays lit where the blocks do
        # not differ. When it did not, a key's repaint is the cells the key changed only.
        cells = self._cell_lines
        shown, now = self._shown_playhead_x, self._playhead_x(self.play_at)
        if cells and shown != now:
            top, bottom = cells[0][0], cells[-1][0]
            for x in {shown, now} - {None}:
                changed.append(Region(x, top, 1, bottom - top + 1))
        return changed

    # ---- the playhead, drawn over the cached lines ---------------------------------------
    def set_play_at(self, at: tuple[int, int] | None) -> None:
        """Move the playhead: only its old and new columns are repainted (unless the
        block changes: then only the cells that differ from the old block's)."""
        if at == self.play_at:
            return
        old, self.play_at = self.play_at, at
        if at is not None and at[0] != self.block:
            self.block = at[0]  # follow the music, as trackers do
            self.anchor = None
            self._rebuild_sticking()
            self.redraw()
            return
        regions = [r for r in (self._playhead_region(old), self._playhead_region(at)) if r]
        if regions:
            super().refresh(*regions)  # the lines stay as drawn: only the playhead moved

    def _playhead_x(self, at: tuple[int, int] | None) -> int | None:
        grid = self._grid
        if at is None or at[0] != self.block or grid is None or not self._rows:
            return None
        if not 0 <= at[1] < len(grid.step_columns):
            return None
        return grid.x0 + grid.step_columns[at[1]]

    def _playhead_region(self, at: tuple[int, int] | None) -> Region | None:
        x = self._playhead_x(at)
        cells = self._cell_lines
        if x is None or not cells:
            return None
        top, bottom = cells[0][0], cells[-1][0]
        return Region(x, top, 1, bottom - top + 1)

    def repaint(self, layout: bool = False) -> None:
        """Repaint after a change to what the grid shows: the lines are drawn again now
        and only the cells that differ from those drawn before are refreshed (a key that
        changed three cells renders one or two lines again, not the grid's ~20: Textual's
        whole-widget ``refresh()`` cost ~8 ms a key)."""
        drawn = self._grid
        self._stale = True
        regions = self._changed_regions(drawn)
        if regions is None:
            super().refresh(layout=layout)
        elif regions:
            super().refresh(*regions, layout=layout)
        elif layout:
            # Nothing to paint; should the layout give the grid another size, Textual
            # repaints all of it then.
            super().refresh(repaint=False, layout=True)

    def refresh(self, *regions: Region, repaint: bool = True, layout: bool = False,
                recompose: bool = False) -> SongGrid:
        """Textual's refresh; a refresh of the whole grid (Textual's own, after a resize
        or a change of focus, say) draws the lines again too."""
        if not regions:
            self._stale = True
        return super().refresh(*regions, repaint=repaint, layout=layout,
                               recompose=recompose)

    def render_line(self, y: int) -> Strip:
        strips = self._strips_now()
        try:
            line = strips[y]
        except IndexError:
            return Strip.blank(self.size.width, self.visual_style.rich_style)
        x = self._playhead_x(self.play_at)
        if y not in self._cell_rows:
            return line
        self._shown_playhead_x = x
        if x is None:
            return line
        return grid_render.with_playhead(line, x)

