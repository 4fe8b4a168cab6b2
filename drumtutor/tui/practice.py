"""Practising with the transport: play and stop (the cursor goes back where playing
started), loop the block, a range of blocks or the whole song, the metronome and the
count-in, a slower practice speed (100 / 75 / 50 %) and a tempo trainer (start at S BPM,
+N every K loops, up to T), all without stopping.

The practice tempo is the transport's; the song's own tempo (an edit, saved) stays as it
is. Blocks may have tempos of their own: practice scales every block by the same ratio
(drumtutor.core.timeline.tempomap), and a tempo typed for practice (the trainer's) is the tempo of the block
where practice starts (the loop's first block, else the cursor's), the others scaled with
it; the header shows that block's tempo as played.

The app calls ``tick()`` at its frame rate: that is where loop passes are counted and
a stop at the song's end is noticed.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.song.model import TEMPO_RANGE

SPEEDS = (1.0, 0.75, 0.5)


@dataclass
class Trainer:
    start: float
    step: float
    every: int  # loops
    target: float
    bpm: float = 0.0
    passes: int = 0  # loops played at the current tempo

    def __post_init__(self) -> None:
        self.bpm = self.bpm or self.start

    @property
    def done(self) -> bool:
        return self.bpm >= self.target if self.step > 0 else self.bpm <= self.target

    def passed(self) -> bool:
        """One loop played; True when the tempo moves on."""
        if self.done:
            return False
        self.passes += 1
        if self.passes < self.every:
            return False
        self.passes = 0
        nxt = self.bpm + self.step
        self.bpm = min(nxt, self.target) if self.step > 0 else max(nxt, self.target)
        return True

    def __str__(self) -> str:
        if self.done:
            return f"trainer at its target {self.target:g} BPM"
        return (f"trainer {self.bpm:g}→{self.target:g} BPM ({self.step:+g} every {self.every} "
                f"loop{'s' if self.every != 1 else ''}, {self.passes}/{self.every})")


def parse_trainer(text: str) -> Trainer:
    """``"60 5 2 100"``: start at 60 BPM, +5 every 2 loops, up to 100."""
    words = text.split()
    try:
        if len(words) != 4:
            raise ValueError
        start, step, every, target = float(words[0]), float(words[1]), int(words[2]), \
            float(words[3])
    except ValueError:
        raise ValueError(f"{text.strip()!r}: write START STEP LOOPS TARGET, e.g. 60 5 2 100"
                         ) from None
    lo, hi = TEMPO_RANGE
    for v in (start, target):
        if not lo <= v <= hi:
            raise ValueError(f"{v:g} BPM: tempos are {lo:g}..{hi:g}")
    if step == 0 or every < 1:
        raise ValueError("the step is a non-zero BPM and the loops at least 1")
    if (target - start) * step < 0:
        raise ValueError(f"from {start:g} to {target:g} the step must be "
                         f"{'positive' if target > start else 'negative'}")
    return Trainer(start, step, every, target)


def parse_blocks(text: str, n: int) -> tuple[int, int]:
    """``"3-5"``, ``"4"`` or ``"all"`` -> (first, last) 0-based, for a song of n blocks."""
    t = text.strip().lower()
    if t in ("all", "song", "*"):
        return 0, n - 1
    m = re.fullmatch(r"(\d+)\s*(?:-|\.\.|to)\s*(\d+)|(\d+)", t)
    if m is None:
        raise ValueError(f"{text.strip()!r}: blocks as 3-5, one block as 4, or all")
    first, last = (int(m[1]), int(m[2])) if m[1] else (int(m[3]), int(m[3]))
    if not (1 <= first <= last <= n):
        raise ValueError(f"the song has blocks 1..{n}" + (
            "; the first comes before the last" if first > last else ""))
    return first - 1, last - 1


class Practice:
    def __init__(self, app) -> None:
        self.app = app
        self.speed = 1.0
        self.trainer: Trainer | None = None
        self.play_from: tuple[int, int] | None = None  # (block, step) where play started
        self._was_playing = False
        self._last_ticks: float | None = None

    @property
    def tr(self):
        return self.app.transport

    def _no_sound(self) -> bool:
        if self.tr is None:
            self.app.status("no sound output: playing is off", error=True)
            return True
        return False

    # ---- the practice tempo -------------------------------------------------------------
    def reference_block(self) -> int:
        """The block a typed practice tempo is the tempo of: the loop's first, else the
        cursor's."""
        span = self.tr.loop_span if self.tr is not None else None
        n = len(self.app.doc.song.blocks)
        return min(max(span[0] if span else self.app.grid.block, 0), n - 1)

    def _ratio(self) -> float:
        """Song tempo / the reference block's tempo (1 where it has none of its own)."""
        song = self.app.doc.song
        ref = song.tempo_of(self.reference_block())
        return 1.0 if ref == song.tempo else song.tempo / ref

    def tempo_for(self, song_tempo: float) -> float:
        """The transport's tempo (of the song's tempo map, see drumtutor.core.timeline.tempomap)."""
        lo, hi = TEMPO_RANGE
        if self.trainer is not None:
            r = self._ratio()
            return self.trainer.bpm if r == 1.0 else min(max(self.trainer.bpm * r, lo), hi)
        return min(max(song_tempo * self.speed, lo), hi)

    def shown_tempo(self, transport_tempo: float | None = None) -> float:
        """The reference block's tempo as played (the song's, where no block has its own)."""
        t = self.tr.tempo if transport_tempo is None else transport_tempo
        r = self._ratio()
        return t if r == 1.0 else round(t / r, 2)

    def apply_tempo(self) -> None:
        tr = self.tr
        if tr is None:
            return
        bpm = self.tempo_for(self.app.doc.song.tempo)
        if tr.tempo != bpm:
            tr.set_tempo(bpm)

    def cycle_speed(self) -> None:
        if self._no_sound():
            return
        if self.trainer is not None:
            self.trainer = None
            self.app.status("tempo trainer off")
        i = SPEEDS.index(self.speed) if self.speed in SPEEDS else 0
        self.speed = SPEEDS[(i + 1) % len(SPEEDS)]
        self.apply_tempo()
        song = self.app.doc.song
        scaled = ("; blocks with their own tempo slow down alike"
                  if any(b.tempo is not None for b in song.blocks) else "")
        self.app.status(f"practice speed {self.speed * 100:g} % "
                        f"({self.tempo_for(song.tempo):g} BPM; the song keeps "
                        f"{song.tempo:g}{scaled})")
        self.app.refresh_header()

    # ---- play, stop, loops --------------------------------------------------------------
    def play_stop(self) -> None:
        if self._no_sound():
            return
        tr = self.tr
        try:
            if tr.playing:
                tr.stop()
                self.stopped("stopped")
                return
            grid = self.app.grid
            self.play_from = (grid.block, grid.step)
            self.apply_tempo()
            if tr.loop_span is None:
                tr.play(self.app.cursor_practice_seconds())
            else:
                tr.play()
            self._was_playing = True
            self._last_ticks = None
            self.app.status(self.playing_text())
        except DrumtutorError as exc:
            self.app.status(str(exc), error=True)
        self.app.refresh_header()

    def stopped(self, why: str) -> None:
        """After a stop (a key, or the end of the song): the cursor goes back where
        playing started."""
        self._was_playing = False
        grid = self.app.grid
        if self.play_from is not None:
            grid.block, grid.step = self.play_from
            grid.set_play_at(None)
            grid._rebuild_sticking()
            grid._moved()
        self.app.status(why + (f"; the cursor is back at block {grid.block + 1} step "
                               f"{grid.step + 1}" if self.play_from else ""))
        self.play_from = None
        self.app.refresh_header()

    def _start_loop(self, blocks: tuple[int, int] | None) -> None:
        tr = self.tr
        try:
            tr.loop_range(blocks)
            if blocks is not None and not tr.playing:
                grid = self.app.grid
                self.play_from = (grid.block, grid.step)
                self.apply_tempo()
                tr.play()
                self._was_playing = True
                self._last_ticks = None
        except (DrumtutorError, IndexError) as exc:
            self.app.status(str(exc), error=True)
            return
        self.app.status(self.playing_text() if tr.playing else "stopped looping")
        self.app.refresh_header()

    def loop_block(self) -> None:
        """The cursor's block, looped; again: back to playing the song on."""
        if self._no_sound():
            return
        block = self.app.grid.block
        if self.tr.loop_span == (block, block) and self.tr.playing:
            self._start_loop(None)
            self.app.status("playing on through the song")
        else:
            self._start_loop((block, block))

    def loop_prompt(self) -> None:
        """Blocks to loop: 3-5, 4 or all (the whole song, again and again)."""
        from drumtutor.tui.prompts import TextScreen

        if self._no_sound():
            return
        n = len(self.app.doc.song.blocks)

        def check(text: str) -> str | None:
            try:
                parse_blocks(text, n)
            except ValueError as exc:
                return str(exc)
            return None

        def entered(text: str | None) -> None:
            if text is not None:
                self._start_loop(parse_blocks(text, n))

        block = self.app.grid.block
        span = self.tr.loop_span
        suggest = f"{span[0] + 1}-{span[1] + 1}" if span else f"{block + 1}-{min(n, block + 2)}"
        self.app.push_screen(TextScreen(f"loop blocks (1..{n}): 3-5, 4, or all for the whole song",
                                        "3-5", suggest, check=check), entered)

    def toggle_metronome(self) -> None:
        if self._no_sound():
            return
        self.tr.set_metronome(not self.tr.metronome)
        self.app.status(f"metronome {'on' if self.tr.metronome else 'off'}")
        self.app.refresh_header()

    def toggle_count_in(self) -> None:
        if self._no_sound():
            return
        self.tr.count_in = not self.tr.count_in
        self.app.status(f"count-in {'on: a bar of clicks before playing starts' if self.tr.count_in else 'off'}")
        self.app.refresh_header()

    # ---- the trainer --------------------------------------------------------------------
    def trainer_prompt(self) -> None:
        from drumtutor.tui.prompts import TextScreen

        if self._no_sound():
            return
        if self.trainer is not None:
            self.trainer = None
            self.apply_tempo()
            self.app.status(f"tempo trainer off ({self.tempo_for(self.app.doc.song.tempo):g} BPM)")
            self.app.refresh_header()
            return

        def check(text: str) -> str | None:
            try:
                parse_trainer(text)
            except ValueError as exc:
                return str(exc)
            return None

        def entered(text: str | None) -> None:
            if text is None:
                return
            self.trainer = parse_trainer(text)
            if self.tr.loop_span is None:
                block = self.app.grid.block
                self._start_loop((block, block))
            elif not self.tr.playing:
                self._start_loop(self.tr.loop_span)
            self.apply_tempo()
            self.app.status(str(self.trainer))
            self.app.refresh_header()

        doc_song = self.app.doc.song
        ref = self.reference_block()
        song = doc_song.tempo_of(ref)
        start = max(TEMPO_RANGE[0], round(song * 0.6))
        whose = (f" — the tempo of block {ref + 1} (where the loop starts); the other blocks "
                 f"scale with it" if any(b.tempo is not None for b in doc_song.blocks) else "")
        self.app.push_screen(TextScreen(
            "tempo trainer: START STEP LOOPS TARGET (BPM), e.g. 60 5 2 100 = from 60, +5 every "
            f"2 loops, up to 100{whose}", "60 5 2 100", f"{start:g} 5 2 {song:g}",
            check=check), entered)

    # ---- every frame --------------------------------------------------------------------
    def tick(self) -> None:
        tr = self.tr
        if tr is None:
            return
        if self._was_playing and not tr.playing:
            self.stopped("stopped at the end of the song")
            return
        if not tr.playing or tr.loop_span is None:
            self._last_ticks = None
            return
        ticks = tr.position_ticks()
        if ticks < 0:
            return  # counting in
        last, self._last_ticks = self._last_ticks, ticks
        if last is not None and ticks < last - 1.0:  # wrapped to the loop's top
            if self.trainer is not None and self.trainer.passed():
                self.apply_tempo()
                self.app.status(str(self.trainer))
            self.app.refresh_header()

    def _what_plays(self, short: bool) -> str:
        """What the transport plays: the status line's words, or the header's."""
        span = self.tr.loop_span
        n = len(self.app.doc.song.blocks)
        if span is None:
            return "▶ playing" if short else "playing"
        if span == (0, n - 1) and n > 1:
            return "▶ loop all" if short else "looping the whole song"
        blocks = (f"{span[0] + 1}" if span[0] == span[1] else
                  f"{span[0] + 1}-{span[1] + 1}")
        if short:
            return f"▶ loop {blocks}"
        return f"looping block {blocks}" if span[0] == span[1] else f"looping blocks {blocks}"

    def playing_text(self) -> str:
        return f"{self._what_plays(short=False)} at {self.shown_tempo():g} BPM"

    def header_text(self) -> str:
        """Short, for the header: what plays, at what tempo, and the practice aids."""
        tr = self.tr
        if tr is None:
            return ""
        bits = []
        if tr.playing:
            bits.append(f"{self._what_plays(short=True)} {self.shown_tempo():g} BPM")
        t = self.trainer
        if t is not None:
            bits.append(f"trainer →{t.target:g}" if not t.done else "trainer done")
            if not t.done:
                bits[-1] += f" {t.step:+g}/{t.every} ({t.passes}/{t.every})"
        elif self.speed != 1.0:
            bits.append(f"{self.speed * 100:g} %")
        if tr.metronome:
            bits.append("click")
        if tr.count_in:
            bits.append("count-in")
        return " · ".join(bits)
