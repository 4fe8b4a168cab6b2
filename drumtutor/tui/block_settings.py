"""The block's own meter and tempo (key ``B``): one line such as ``6/8``, ``90``, ``6/8 90``
or ``song`` (the song's meter and tempo again); ``song`` in place of either sets only that
one back (``6/8 song``, ``song 90``).

The typed line is checked before the prompt closes: a wrong word, an unsupported meter, a
tempo out of range, or an edit the song refuses (triplet offsets in the block when 6/8 is
asked for, notes past the new bar) is said under the line, which is kept to be fixed.
"""
from __future__ import annotations

import copy

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.edit.document import KEEP, Document, SetBlock
from drumtutor.core.song.model import SUPPORTED_METERS, TEMPO_RANGE, Meter

SONG_WORD = "song"


def parse(text: str) -> tuple[Meter | None | str, float | None | str]:
    """(meter, tempo) from the typed line, each a value, None (the song's) or ``KEEP``;
    raises ValueError with what is wrong."""
    words = text.split()
    if not words:
        raise ValueError("type a meter (6/8), a tempo (90), both, or `song`")
    if words == [SONG_WORD]:
        return None, None
    if len(words) > 2:
        raise ValueError("at most a meter and a tempo, e.g. `6/8 90`")
    meter: Meter | None | str = KEEP
    tempo: float | None | str = KEEP
    for i, w in enumerate(words):
        if w == SONG_WORD:
            if len(words) == 1:
                return None, None
            if i == 0:
                meter = None
            else:
                tempo = None
        elif "/" in w:
            if meter != KEEP:
                raise ValueError("two meters")
            try:
                m = Meter.parse(w)
            except ValueError:
                raise ValueError(f"{w!r} is not a meter like 6/8") from None
            if (m.numerator, m.denominator) not in SUPPORTED_METERS:
                ok = " ".join(f"{a}/{b}" for a, b in SUPPORTED_METERS)
                raise ValueError(f"{m} is not supported (use {ok})")
            meter = m
        else:
            if tempo != KEEP:
                raise ValueError("two tempos")
            try:
                bpm = float(w)
            except ValueError:
                raise ValueError(f"{w!r} is neither a meter (6/8) nor a tempo (90)") from None
            lo, hi = TEMPO_RANGE
            if not lo <= bpm <= hi:
                raise ValueError(f"the tempo is {lo:g}..{hi:g} BPM")
            tempo = bpm
    return meter, tempo


def refusal(doc: Document, command: SetBlock) -> str | None:
    """What the song would say against ``command`` (tried on a copy), or None."""
    trial = Document(copy.deepcopy(doc.kit), copy.deepcopy(doc.song))
    try:
        trial.apply(command)
    except DrumtutorError as exc:
        return str(exc)
    return None


def current_text(song, index: int) -> str:
    """The block's settings as they would be typed: ``6/8 90``, ``6/8 song``, ``song``."""
    b = song.blocks[index]
    if b.meter is None and b.tempo is None:
        return SONG_WORD
    return " ".join([str(b.meter) if b.meter is not None else SONG_WORD,
                     f"{b.tempo:g}" if b.tempo is not None else SONG_WORD])


def ask(grid) -> None:
    """Prompt for the grid's block's meter and tempo, then apply them as one edit."""
    from drumtutor.tui.prompts import TextScreen

    app, index = grid.app, grid.block
    song = app.doc.song

    def command(text: str) -> SetBlock:
        meter, tempo = parse(text)
        return SetBlock(index, meter, tempo)

    def check(text: str) -> str | None:
        try:
            cmd = command(text)
        except ValueError as exc:
            return str(exc)
        return refusal(app.doc, cmd)

    def entered(text: str | None) -> None:
        if text is None:
            return
        if app.apply(command(text)):
            grid.clamp()
            grid._rebuild_sticking()
            grid._moved()

    app.push_screen(TextScreen(
        f"block {index + 1}: its meter and tempo (quarter-note BPM), e.g. 6/8 90, 7/8 or 90; "
        f"song = the song's ({song.meter}, {song.tempo:g} BPM)",
        "6/8 90", current_text(song, index), check=check), entered)
