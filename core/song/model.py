"""The song: a sequence of blocks, each a grid of 1/32 steps by the kit's hitpoints.

A note sits on a 1/32 step and may be shifted by a third of a step (``offset`` -1, 0, +1),
which is how triplets are written: 4 thirty-seconds become 3 strokes at 0, 1+1/3, 3-1/3.
Time inside the engine is counted in *ticks*, a third of a step (SPEC §4: 24 per quarter).
"""
from __future__ import annotations

from dataclasses import dataclass, field

STEPS_PER_QUARTER = 8  # 1/32 notes in a quarter note
TICKS_PER_STEP = 3
TEMPO_RANGE = (1.0, 200.0)
VELOCITY_RANGE = (1, 128)
OFFSETS = (-1, 0, 1)
# Meters the product supports now; the model stores numerator/denominator so more can follow.
SUPPORTED_METERS = ((4, 4), (3, 4))
OFFSET_METERS = ((4, 4),)  # triplet offsets exist in 4/4 only (SPEC §3)


@dataclass(frozen=True)
class Meter:
    numerator: int = 4
    denominator: int = 4

    @property
    def bar_steps(self) -> int:
        """1/32 steps in one bar."""
        return self.numerator * 32 // self.denominator

    @property
    def allows_offsets(self) -> bool:
        return (self.numerator, self.denominator) in OFFSET_METERS

    def __str__(self) -> str:
        return f"{self.numerator}/{self.denominator}"

    @classmethod
    def parse(cls, text: str) -> Meter:
        num, _, den = text.partition("/")
        return cls(int(num), int(den))


@dataclass
class Note:
    velocity: int = 100
    offset: int = 0  # thirds of a 1/32 step: -1, 0, +1


@dataclass
class RowSettings:
    volume: float = 1.0  # 0..1
    mute: bool = False
    solo: bool = False

    def is_default(self) -> bool:
        return self.volume == 1.0 and not self.mute and not self.solo


@dataclass
class Block:
    """A grid ``length`` steps long. ``notes[(hitpoint id, step)]``; all blocks share the
    song's rows (the kit's hitpoints)."""

    length: int = 32
    name: str = ""
    notes: dict[tuple[str, int], Note] = field(default_factory=dict)

    def note(self, hid: str, step: int) -> Note | None:
        return self.notes.get((hid, step))

    def notes_at(self, step: int) -> dict[str, Note]:
        return {h: n for (h, s), n in self.notes.items() if s == step}

    def sorted_notes(self) -> list[tuple[str, int, Note]]:
        return sorted(((h, s, n) for (h, s), n in self.notes.items()), key=lambda x: (x[1], x[0]))


@dataclass
class Song:
    title: str = "untitled"
    kit_ref: str = ""  # the kit's path as written in the song file (relative to it)
    meter: Meter = field(default_factory=Meter)
    tempo: float = 100.0
    blocks: list[Block] = field(default_factory=lambda: [Block()])
    rows: dict[str, RowSettings] = field(default_factory=dict)
    planner: str | None = None  # one of PLANNERS chosen for this song; None = the default

    def row(self, hid: str) -> RowSettings:
        return self.rows.get(hid) or RowSettings()

    @property
    def length_steps(self) -> int:
        return sum(b.length for b in self.blocks)

    def block_start_step(self, index: int) -> int:
        return sum(b.length for b in self.blocks[:index])

    def step_seconds(self, tempo: float | None = None) -> float:
        """Duration of one 1/32 step at ``tempo`` BPM (the beat is the quarter note)."""
        return 60.0 / (tempo or self.tempo) / STEPS_PER_QUARTER

    def duration(self, tempo: float | None = None) -> float:
        return self.length_steps * self.step_seconds(tempo)


# The hand planners a song may name (core.motion.planner implements them); here, below the
# motion code, so a song file can be checked without importing it.
PLANNERS = ("natural", "thesis")
