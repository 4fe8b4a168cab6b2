"""The open document: one kit and the song that belongs to it, edited only through
commands so that every edit can be undone and redone.

A command's ``run(doc)`` performs a validated edit (raising ``DrumtutorError`` with the
reason when it is refused, leaving nothing changed). ``Document.apply`` records the state
before and after (a memento: kits and songs are small), so undo and redo are exact whatever
the command did, including the rows it re-derived and the notes it removed.

Every kit edit re-derives the song's rows at once (auto-update); notes on hitpoints that no
longer exist are removed and reported in the result's message.
"""
from __future__ import annotations

import copy
import math
import threading
from dataclasses import dataclass, field
from pathlib import Path

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.kit import ops
from drumtutor.core.kit.model import DynamicLevel, Hitpoint, Kit
from drumtutor.core.song.model import SUPPORTED_METERS, TEMPO_RANGE, Block, Meter, Note, Song
from drumtutor.core.song.rules import check_note
from drumtutor.core.song.sync import part_rename_mapping, rename_hitpoints, sync_rows


class EditRefused(DrumtutorError):
    """An edit the rules refuse; the message says why."""


@dataclass
class Result:
    message: str = ""
    dropped: list[str] = field(default_factory=list)  # reports of removed notes

    def __str__(self) -> str:
        return "; ".join(x for x in [self.message, *self.dropped] if x)


class Command:
    """Base of all edits. ``label`` names it in the undo history."""

    label = "edit"
    touches_kit = False

    def run(self, doc: Document) -> str:  # pragma: no cover - every subclass overrides
        raise TypeError(f"{type(self).__name__} does not define run()")


class Document:
    def __init__(self, kit: Kit, song: Song, song_path: Path | None = None):
        self.kit = kit
        self.song = song
        self.song_path = song_path
        self._undo: list[tuple[Command, tuple, tuple]] = []
        self._redo: list[tuple[Command, tuple, tuple]] = []
        self.revision = 0  # bumps on every change: caches of derived data compare it
        self.saved_revision = 0
        self.lock = threading.RLock()
        sync_rows(self.song, self.kit)

    def reset(self, kit: Kit, song: Song, song_path: Path | None = None,
              saved: bool = True) -> None:
        """Another document in the same place (a new or opened song): a fresh history; the
        revision still grows, so derived data of the old one is stale. ``saved=False``: the
        document exists in no file yet (an import), so it counts as unsaved work."""
        with self.lock:
            self.kit, self.song, self.song_path = kit, song, song_path
            sync_rows(self.song, self.kit)
            self._undo.clear()
            self._redo.clear()
            self.revision += 1
            self.saved_revision = self.revision if saved else self.revision - 1

    # ---- editing ------------------------------------------------------------------------
    def _state(self) -> tuple:
        return copy.deepcopy((self.kit, self.song))

    def _restore(self, state: tuple) -> None:
        self.kit, self.song = copy.deepcopy(state)

    def apply(self, cmd: Command) -> Result:
        """Runs an edit; on refusal raises and leaves the document as it was."""
        with self.lock:
            before = self._state()
            try:
                message = cmd.run(self) or ""
                dropped = [str(d) for d in sync_rows(self.song, self.kit)]
            except DrumtutorError:
                self._restore(before)
                raise
            self._undo.append((cmd, before, self._state()))
            self._redo.clear()
            self.revision += 1
            return Result(message, dropped)

    def undo(self) -> str | None:
        """Undoes the last edit; returns its label, or None when there is nothing to undo."""
        with self.lock:
            if not self._undo:
                return None
            entry = self._undo.pop()
            self._restore(entry[1])
            self._redo.append(entry)
            self.revision += 1
            return entry[0].label

    def redo(self) -> str | None:
        with self.lock:
            if not self._redo:
                return None
            entry = self._redo.pop()
            self._restore(entry[2])
            self._undo.append(entry)
            self.revision += 1
            return entry[0].label

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    @property
    def dirty(self) -> bool:
        return self.revision != self.saved_revision

    def snapshot(self) -> tuple[Kit, Song]:
        """A private copy for a worker thread (the timeline, the renderer)."""
        with self.lock:
            return copy.deepcopy((self.kit, self.song))


# ---- kit commands -------------------------------------------------------------------------


@dataclass
class AddPart(Command):
    parent: str
    type: str
    id: str | None = None
    size: tuple[float, float] | None = None
    label = "add part"

    def run(self, doc):
        part = ops.add_part(doc.kit, self.parent, self.type, self.id, self.size, place=True)
        self.id = part.id  # so a redo-by-rerun gives the same id
        return f"added {part.id} ({part.spec.label})"


@dataclass
class RemovePart(Command):
    id: str
    label = "remove part"

    def run(self, doc):
        part = ops.remove_part(doc.kit, self.id)
        n = sum(1 for _ in _subtree(part)) - 1
        return f"removed {part.id}" + (f" and {n} part(s) on it" if n else "")


def _subtree(part):
    yield part
    for c in part.children:
        yield from _subtree(c)


@dataclass
class MovePart(Command):
    """Moves along one axis by ``delta`` metres (or to ``value`` when ``absolute``)."""

    id: str
    axis: str
    amount: float
    absolute: bool = False
    label = "move part"

    def run(self, doc):
        f = ops.set_position if self.absolute else ops.move_part
        v, clamped = f(doc.kit, self.id, self.axis, self.amount)
        return f"{self.id} {self.axis} = {v * 100:.1f} cm" + (" (at its limit)" if clamped else "")


@dataclass
class RotatePart(Command):
    """Rotates about one axis by ``amount`` radians (or to it when ``absolute``)."""

    id: str
    axis: str
    amount: float
    absolute: bool = False
    label = "rotate part"

    def run(self, doc):
        f = ops.set_rotation if self.absolute else ops.rotate_part
        v, clamped = f(doc.kit, self.id, self.axis, self.amount)
        return (f"{self.id} rotation {self.axis} = {math.degrees(v):.1f}°"
                + (" (at its limit)" if clamped else ""))


@dataclass
class ChangeBody(Command):
    id: str
    type: str | None = None
    size: tuple[float, float] | None = None
    label = "change body"

    def run(self, doc):
        part = ops.change_body(doc.kit, self.id, self.type, self.size)
        return f"{part.id} is now a {part.spec.label}" + (
            f' {part.size[0]:g}"' if part.size else "")


@dataclass
class RenamePart(Command):
    id: str
    new_id: str
    label = "rename part"

    def run(self, doc):
        mapping = part_rename_mapping(doc.kit.hitpoint_ids(), self.id, self.new_id)
        ops.rename_part(doc.kit, self.id, self.new_id)
        rename_hitpoints(doc.song, mapping)
        return f"renamed {self.id} to {self.new_id}"


@dataclass
class SetPriority(Command):
    id: str
    priority: int
    label = "set hand priority"

    def run(self, doc):
        ops.set_priority(doc.kit, self.id, self.priority)
        return f"{self.id} hand priority {self.priority:+d}"


@dataclass
class AddHitpoint(Command):
    part: str
    hitpoint: Hitpoint
    label = "add hitpoint"

    def run(self, doc):
        ops.add_hitpoint(doc.kit, self.part, copy.deepcopy(self.hitpoint))
        return f"added hitpoint {self.part}/{self.hitpoint.name}"


@dataclass
class EditHitpoint(Command):
    hid: str
    changes: dict
    label = "edit hitpoint"

    def run(self, doc):
        h = ops.edit_hitpoint(doc.kit, self.hid, **copy.deepcopy(self.changes))
        pid = self.hid.split("/", 1)[0]
        new_hid = f"{pid}/{h.name}"
        if new_hid != self.hid:
            rename_hitpoints(doc.song, {self.hid: new_hid})
        return f"changed hitpoint {new_hid}"


@dataclass
class RemoveHitpoint(Command):
    hid: str
    label = "remove hitpoint"

    def run(self, doc):
        ops.remove_hitpoint(doc.kit, self.hid)
        return f"removed hitpoint {self.hid}"


@dataclass
class AddLevel(Command):
    hid: str
    level: DynamicLevel
    label = "add dynamic level"

    def run(self, doc):
        ops.add_level(doc.kit, self.hid, copy.deepcopy(self.level))
        return f"{self.hid}: added level {self.level.vmin}..{self.level.vmax}"


@dataclass
class EditLevel(Command):
    hid: str
    index: int
    changes: dict
    label = "edit dynamic level"

    def run(self, doc):
        ops.edit_level(doc.kit, self.hid, self.index, **self.changes)
        return f"{self.hid}: changed level {self.index + 1}"


@dataclass
class RemoveLevel(Command):
    hid: str
    index: int
    label = "remove dynamic level"

    def run(self, doc):
        ops.remove_level(doc.kit, self.hid, self.index)
        return f"{self.hid}: removed level {self.index + 1}"


@dataclass
class MirrorKit(Command):
    label = "mirror kit"

    def run(self, doc):
        path = doc.kit.path
        doc.kit = ops.mirror_kit(doc.kit)
        doc.kit.path = path
        return "mirrored the kit for the other hand"


@dataclass
class ReplaceKit(Command):
    """Switches the song to another kit (loaded elsewhere); rows re-derive at once."""

    kit: Kit
    label = "load kit"

    def run(self, doc):
        doc.kit = copy.deepcopy(self.kit)
        return f"kit {doc.kit.name}"


# ---- song commands ------------------------------------------------------------------------


def _block(doc: Document, index: int) -> Block:
    if not 0 <= index < len(doc.song.blocks):
        raise EditRefused(f"there is no block {index + 1}")
    return doc.song.blocks[index]


@dataclass
class SetNote(Command):
    block: int
    hid: str
    step: int
    velocity: int = 100
    offset: int = 0
    hand: str | None = None  # "R" / "L" set by the user; None: the planner chooses
    grace: str | None = None  # "flam" / "drag"
    hihat: str | None = None  # "open" / "half" / "closed"
    label = "set note"

    def run(self, doc):
        v = check_note(doc.kit, doc.song, self.block, self.hid, self.step, self.offset,
                       self.velocity, self.hand, self.grace, self.hihat)
        if not v:
            raise EditRefused(v.reason)
        doc.song.blocks[self.block].notes[(self.hid, self.step)] = Note(
            self.velocity, self.offset, self.hand, self.grace, self.hihat)
        return f"{self.hid} step {self.step + 1}: velocity {self.velocity}"


@dataclass
class EditNotes(Command):
    """Many cells of one block in one edit (paste, cut, clear, fill, a velocity or a hand
    for a selection): ``cells[(hid, step)]`` is the new note, or None to empty the cell.
    The cells are emptied first, then each note is checked against the rules in step
    order, so a refusal names the first note that cannot go where it was meant to."""

    block: int
    cells: dict[tuple[str, int], Note | None]
    label = "edit notes"
    what: str = "edited"

    def run(self, doc):
        block = _block(doc, self.block)
        hids = set(doc.kit.hitpoint_ids())
        for (hid, step) in self.cells:
            if hid not in hids:
                raise EditRefused(f"the kit has no hitpoint {hid}")
            if not 0 <= step < block.length:
                raise EditRefused(f"step {step + 1} is outside the block (1..{block.length})")
            block.notes.pop((hid, step), None)
        put = sorted(((s, h, n) for (h, s), n in self.cells.items() if n is not None),
                     key=lambda x: (x[0], x[1]))
        for step, hid, n in put:
            v = check_note(doc.kit, doc.song, self.block, hid, step, n.offset, n.velocity,
                           n.hand, n.grace, n.hihat)
            if not v:
                raise EditRefused(f"{hid} step {step + 1}: {v.reason}")
            block.notes[(hid, step)] = copy.copy(n)
        cleared = sum(1 for n in self.cells.values() if n is None)
        parts = []
        if put:
            parts.append(f"{len(put)} note(s)")
        if cleared:
            parts.append(f"{cleared} cell(s) emptied")
        return f"{self.what}: " + (", ".join(parts) or "nothing")


@dataclass
class DeleteNote(Command):
    block: int
    hid: str
    step: int
    label = "delete note"

    def run(self, doc):
        if _block(doc, self.block).notes.pop((self.hid, self.step), None) is None:
            raise EditRefused("no note there")
        return f"{self.hid} step {self.step + 1}: deleted"


@dataclass
class StrikeCell(Command):
    """The thesis's click on a cell, for the keyboard: an empty cell gets a note with the
    current velocity and offset; striking it again lowers the velocity by 20, and at zero
    the note is deleted."""

    block: int
    hid: str
    step: int
    velocity: int = 100
    offset: int = 0
    label = "strike cell"
    STEP_DOWN = 20

    def run(self, doc):
        block = _block(doc, self.block)
        note = block.note(self.hid, self.step)
        if note is None:
            return SetNote(self.block, self.hid, self.step, self.velocity, self.offset).run(doc)
        v = note.velocity - self.STEP_DOWN
        if v <= 0:
            del block.notes[(self.hid, self.step)]
            return f"{self.hid} step {self.step + 1}: deleted"
        note.velocity = v
        return f"{self.hid} step {self.step + 1}: velocity {v}"


@dataclass
class SetTempo(Command):
    tempo: float
    label = "set tempo"

    def run(self, doc):
        lo, hi = TEMPO_RANGE
        if not lo <= self.tempo <= hi:
            raise EditRefused(f"tempo must be {lo:g}..{hi:g} BPM")
        doc.song.tempo = float(self.tempo)
        return f"tempo {self.tempo:g} BPM"


@dataclass
class SetTitle(Command):
    title: str
    label = "set title"

    def run(self, doc):
        doc.song.title = self.title
        return f"title {self.title!r}"


@dataclass
class SetMeter(Command):
    numerator: int
    denominator: int = 4
    label = "set meter"

    def run(self, doc):
        meter = Meter(self.numerator, self.denominator)
        if (meter.numerator, meter.denominator) not in SUPPORTED_METERS:
            raise EditRefused(f"{meter} is not supported")
        song = doc.song
        # Blocks with a meter of their own keep it; the others follow the song's.
        follow = [(i, b) for i, b in enumerate(song.blocks) if b.meter is None]
        if not meter.allows_offsets and any(n.offset for _, b in follow for n in b.notes.values()):
            raise EditRefused(f"{meter} has no triplet offsets: remove them first")
        for i, b in follow:
            if b.length > meter.bar_steps:
                if any(s >= meter.bar_steps for (_, s) in b.notes):
                    raise EditRefused(f"block {i + 1} has notes past a bar of {meter}")
                b.length = meter.bar_steps
            elif b.length == song.meter.bar_steps:
                b.length = meter.bar_steps
        song.meter = meter
        return f"meter {meter}"


def _check_meter(meter: Meter) -> None:
    if (meter.numerator, meter.denominator) not in SUPPORTED_METERS:
        supported = ", ".join(f"{a}/{b}" for a, b in SUPPORTED_METERS)
        raise EditRefused(f"{meter} is not supported (use {supported})")


def _check_tempo(tempo: float) -> None:
    lo, hi = TEMPO_RANGE
    if not (math.isfinite(tempo) and lo <= tempo <= hi):
        raise EditRefused(f"tempo must be {lo:g}..{hi:g} BPM")


@dataclass
class AddBlock(Command):
    """A new empty block before ``index``, a bar of its meter long unless ``length``;
    ``meter``/``tempo``: its own (None: the song's), so a section goes on in its meter."""

    index: int  # insert before this index (len = append)
    length: int | None = None
    meter: Meter | None = None
    tempo: float | None = None
    label = "add block"

    def run(self, doc):
        if self.meter is not None:
            _check_meter(self.meter)
        if self.tempo is not None:
            _check_tempo(self.tempo)
        bar = (self.meter or doc.song.meter).bar_steps
        n = self.length or bar
        if not 1 <= n <= bar:
            raise EditRefused(f"a block is 1..{bar} steps (one bar) long")
        if not 0 <= self.index <= len(doc.song.blocks):
            raise EditRefused("no such place for a block")
        doc.song.blocks.insert(self.index, Block(length=n, meter=self.meter,
                                                 tempo=None if self.tempo is None
                                                 else float(self.tempo)))
        return f"added block {self.index + 1}"


@dataclass
class SetBlockMeter(Command):
    """Block ``index`` in ``meter`` (None: the song's again). A block a whole bar long
    stays a whole bar; a longer one than the new bar is cut only where it has no notes."""

    index: int
    meter: Meter | None
    label = "set block meter"

    def run(self, doc):
        b = _block(doc, self.index)
        song = doc.song
        meter = self.meter or song.meter
        if self.meter is not None:
            _check_meter(self.meter)
        if not meter.allows_offsets and any(n.offset for n in b.notes.values()):
            raise EditRefused(f"{meter} has no triplet offsets: remove block {self.index + 1}'s "
                              f"first")
        bar = meter.bar_steps
        if b.length > bar and any(s >= bar for (_, s) in b.notes):
            raise EditRefused(f"block {self.index + 1} has notes past a bar of {meter}")
        if b.length > bar or b.length == song.meter_of(self.index).bar_steps:
            b.length = bar
        b.meter = self.meter
        own = "" if self.meter is not None else " (the song's)"
        return f"block {self.index + 1}: meter {meter}{own}"


KEEP = "keep"  # SetBlock: leave this setting as it is


@dataclass
class SetBlock(Command):
    """Block ``index``'s meter and tempo in one edit (one undo step): each a value, None
    (the song's again) or ``KEEP``."""

    index: int
    meter: Meter | None | str = KEEP
    tempo: float | None | str = KEEP
    label = "block meter / tempo"

    def run(self, doc):
        if self.meter != KEEP:
            SetBlockMeter(self.index, self.meter).run(doc)
        if self.tempo != KEEP:
            SetBlockTempo(self.index, self.tempo).run(doc)
        song, b = doc.song, doc.song.blocks[self.index]
        if b.meter is None and b.tempo is None:
            return (f"block {self.index + 1}: the song's {song.meter} at {song.tempo:g} BPM")
        return (f"block {self.index + 1}: {song.meter_of(self.index)} at "
                f"{song.tempo_of(self.index):g} BPM"
                + ("" if b.meter is not None else " (the song's meter)")
                + ("" if b.tempo is not None else " (the song's tempo)"))


@dataclass
class SetBlockTempo(Command):
    """Block ``index`` at ``tempo`` quarter-note BPM (None: the song's again)."""

    index: int
    tempo: float | None
    label = "set block tempo"

    def run(self, doc):
        b = _block(doc, self.index)
        if self.tempo is not None:
            _check_tempo(float(self.tempo))
        b.tempo = None if self.tempo is None else float(self.tempo)
        if self.tempo is None:
            return f"block {self.index + 1}: the song's tempo ({doc.song.tempo:g} BPM)"
        return f"block {self.index + 1}: tempo {self.tempo:g} BPM"


@dataclass
class DeleteBlock(Command):
    index: int
    label = "delete block"

    def run(self, doc):
        _block(doc, self.index)
        if len(doc.song.blocks) == 1:
            raise EditRefused("a song keeps at least one block")
        del doc.song.blocks[self.index]
        return f"deleted block {self.index + 1}"


@dataclass
class CopyBlock(Command):
    """Inserts a copy of block ``index`` right after it (or before ``to`` when given)."""

    index: int
    to: int | None = None
    label = "copy block"

    def run(self, doc):
        b = copy.deepcopy(_block(doc, self.index))
        to = self.index + 1 if self.to is None else self.to
        doc.song.blocks.insert(to, b)
        return f"copied block {self.index + 1} to {to + 1}"


@dataclass
class CopyBlocks(Command):
    """``times`` copies of block ``index`` right after it."""

    index: int
    times: int
    label = "copy block"

    def run(self, doc):
        b = _block(doc, self.index)
        if not 1 <= self.times <= 256:
            raise EditRefused("1..256 copies")
        for _ in range(self.times):
            doc.song.blocks.insert(self.index + 1, copy.deepcopy(b))
        return f"block {self.index + 1} copied {self.times} times ({len(doc.song.blocks)} blocks)"


@dataclass
class MoveBlock(Command):
    index: int
    to: int
    label = "move block"

    def run(self, doc):
        b = _block(doc, self.index)
        if not 0 <= self.to < len(doc.song.blocks):
            raise EditRefused("no such place for a block")
        del doc.song.blocks[self.index]
        doc.song.blocks.insert(self.to, b)
        return f"moved block {self.index + 1} to {self.to + 1}"


@dataclass
class ResizeBlock(Command):
    index: int
    length: int
    label = "resize block"

    def run(self, doc):
        b = _block(doc, self.index)
        bar = doc.song.meter_of(self.index).bar_steps
        if not 1 <= self.length <= bar:
            raise EditRefused(f"a block is 1..{bar} steps (one bar) long")
        cut = [(h, s) for (h, s) in b.notes if s >= self.length]
        for k in cut:
            del b.notes[k]
        b.length = self.length
        return f"block {self.index + 1}: {self.length} steps" + (
            f", {len(cut)} note(s) past the end removed" if cut else "")


@dataclass
class SetRow(Command):
    hid: str
    volume: float | None = None
    mute: bool | None = None
    solo: bool | None = None
    label = "row settings"

    def run(self, doc):
        if self.hid not in doc.kit.hitpoint_ids():
            raise EditRefused(f"the kit has no hitpoint {self.hid}")
        row = copy.copy(doc.song.row(self.hid))
        if self.volume is not None:
            if not 0.0 <= self.volume <= 1.0:
                raise EditRefused("row volume is 0..100 %")
            row.volume = float(self.volume)
        if self.mute is not None:
            row.mute = self.mute
        if self.solo is not None:
            row.solo = self.solo
        doc.song.rows[self.hid] = row
        return f"{self.hid}: volume {row.volume * 100:.0f} %" + (
            ", muted" if row.mute else "") + (", solo" if row.solo else "")

