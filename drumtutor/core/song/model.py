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
# The meters drummers play every day. A bar of n/d is n * 32 / d steps of 1/32.
SUPPORTED_METERS = ((2, 4), (3, 4), (4, 4), (5, 4), (7, 4), (5, 8), (6, 8), (7, 8), (9, 8),
                    (12, 8))
# Triplet offsets (thirds of a 1/32 step) exist where the quarter-note beat divides in two.
# SPEC §3 keeps the thesis's rule as the minimum: 4/4 yes, 3/4 no; compound and odd eighth
# meters are already grouped in threes, so they have none either.
OFFSET_METERS = ((2, 4), (4, 4), (5, 4), (7, 4))
# Beat groups of the /8 meters, in eighth notes: compound meters in dotted quarters, the odd
# ones as they are most often counted: 5/8 as 3+2 (merengue, Balkan and prog grooves), 7/8
# as 2+2+3.
EIGHTH_GROUPS = {5: (3, 2), 6: (3, 3), 7: (2, 2, 3), 9: (3, 3, 3), 12: (3, 3, 3, 3)}
STEPS_PER_EIGHTH = STEPS_PER_QUARTER // 2

HANDS = ("R", "L")
GRACES = ("flam", "drag")
HIHAT_STATES = ("open", "half", "closed")
# Grace notes sound a fixed time before their main note, whatever the tempo (a flam is
# 5-45 ms wide in real playing); a drag is a soft double by the other hand.
GRACE_LEADS = {"flam": (0.030,), "drag": (0.055, 0.030)}
GRACE_VELOCITY = 0.45  # a grace note's velocity, as a fraction of its main note's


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

    @property
    def is_compound(self) -> bool:
        """6/8, 9/8, 12/8: beats of a dotted quarter, each dividing in three."""
        return self.denominator == 8 and self.numerator % 3 == 0

    @property
    def beats(self) -> tuple[int, ...]:
        """The step where each beat of one bar starts: quarters in x/4, dotted quarters in
        the compound meters, 3+2 eighths in 5/8, 2+2+3 in 7/8."""
        if self.denominator == 8 and self.numerator in EIGHTH_GROUPS:
            out, at = [], 0
            for g in EIGHTH_GROUPS[self.numerator]:
                out.append(at)
                at += g * STEPS_PER_EIGHTH
            return tuple(out)
        beat = 32 // self.denominator
        return tuple(range(0, self.bar_steps, beat))

    def beat_of(self, step: int) -> int:
        """Index of the beat (inside its bar) that ``step`` falls in."""
        pos = step % self.bar_steps
        return max(i for i, b in enumerate(self.beats) if b <= pos)

    def beat_span(self, step: int) -> tuple[int, int]:
        """(first step, length in steps) of the beat ``step`` falls in, inside its bar."""
        i = self.beat_of(step)
        beats = self.beats
        end = beats[i + 1] if i + 1 < len(beats) else self.bar_steps
        return beats[i], end - beats[i]

    def accent(self, step: int) -> int:
        """2 on the bar's first step, 1 on another beat, 0 between beats."""
        pos = step % self.bar_steps
        if pos == 0:
            return 2
        return 1 if pos in self.beats else 0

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
    hand: str | None = None  # "R" / "L" set by the user (kept by every planner); None = auto
    grace: str | None = None  # "flam" / "drag": grace note(s) just before, by the other hand
    hihat: str | None = None  # "open" / "half" / "closed" on a hi-hat stick hitpoint

    @property
    def tags(self) -> tuple[str, ...]:
        return tuple(t for t in (self.hand, self.grace, self.hihat) if t)


@dataclass
class RowSettings:
    volume: float = 1.0  # 0..1
    mute: bool = False
    solo: bool = False

    def is_default(self) -> bool:
        return self.volume == 1.0 and not self.mute and not self.solo


@dataclass
class Block:
    """A grid ``length`` steps long (at most one bar of its meter). ``notes[(hitpoint id,
    step)]``; all blocks share the song's rows (the kit's hitpoints). ``meter`` and
    ``tempo``: the block's own, where it changes them (a 6/8 section in a 4/4 song, a
    ritardando); None = the song's. Read them through ``Song.meter_of``/``tempo_of``."""

    length: int = 32
    name: str = ""
    notes: dict[tuple[str, int], Note] = field(default_factory=dict)
    meter: Meter | None = None
    tempo: float | None = None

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

    def meter_of(self, index: int) -> Meter:
        """Block ``index``'s meter: its own, else the song's."""
        return self.blocks[index].meter or self.meter

    def tempo_of(self, index: int) -> float:
        """Block ``index``'s tempo (quarter-note BPM): its own, else the song's."""
        t = self.blocks[index].tempo
        return float(self.tempo if t is None else t)

    @property
    def has_block_settings(self) -> bool:
        """Does any block carry its own meter or tempo (a file of format_version 3)?"""
        return any(b.meter is not None or b.tempo is not None for b in self.blocks)

    def block_changes_text(self) -> str:
        """What the blocks change, for a one-line summary: "" when none does, else e.g.
        "; blocks in their own meter: 2 × 6/8, 1 × 7/8; tempos 90..120 BPM"."""
        from collections import Counter

        meters = Counter(str(b.meter) for b in self.blocks
                         if b.meter is not None and b.meter != self.meter)
        tempos = sorted({self.tempo_of(i) for i in range(len(self.blocks))})
        out = ""
        if meters:
            out += "; blocks in their own meter: " + ", ".join(
                f"{n} × {m}" for m, n in sorted(meters.items()))
        if len(tempos) > 1:
            out += f"; tempos {tempos[0]:g}..{tempos[-1]:g} BPM"
        return out

    def step_seconds(self, tempo: float | None = None) -> float:
        """Duration of one 1/32 step at ``tempo`` BPM (the beat is the quarter note); a song
        whose blocks have tempos of their own is timed by ``drumtutor.core.timeline.tempomap`` instead."""
        return 60.0 / (tempo or self.tempo) / STEPS_PER_QUARTER

    def duration(self, tempo: float | None = None) -> float:
        return self.length_steps * self.step_seconds(tempo)


# The hand planners a song may name (drumtutor.core.motion.planner implements them); here, below the
# motion code, so a song file can be checked without importing it.
PLANNERS = ("natural", "thesis")
