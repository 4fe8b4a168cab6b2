"""The editor's automatic constraints (SPEC §3): a note is refused when the rhythm would
become unplayable. One change from the thesis: the hi-hat pedal and a stick stroke on the
hi-hat at one instant are allowed (a foot "chick" under the stick, as drummers play). One function, ``check_note``, says whether a note may go somewhere and
why not; ``song_violations`` finds every violation in a whole song (for file checks).

An *instant* is a (step, offset) pair inside a block: notes on the same step with different
offsets sound at different times and do not collide.
"""
from __future__ import annotations

from dataclasses import dataclass

from drumtutor.core.kit.catalog import STICK_KINDS
from drumtutor.core.kit.model import Kit
from drumtutor.core.song.model import (
    GRACES,
    HANDS,
    HIHAT_STATES,
    OFFSETS,
    VELOCITY_RANGE,
    Block,
    Note,
    Song,
)


@dataclass(frozen=True)
class Verdict:
    ok: bool
    reason: str = ""

    def __bool__(self) -> bool:
        return self.ok


OK = Verdict(True)


def _instant_notes(block: Block, step: int, offset: int, skip: str | None
                   ) -> list[tuple[str, Note]]:
    return [
        (h, n) for (h, s), n in block.notes.items()
        if s == step and n.offset == offset and h != skip
    ]


def hihat_stick_hitpoints(kit: Kit) -> set[str]:
    """The hitpoints a stick plays on a hi-hat: the ones that take open/half/closed."""
    return {r.id for r in kit.hitpoints()
            if r.part.role == "hihat" and r.hitpoint.kind in STICK_KINDS}


def check_instant(kit: Kit, hits: list[str], notes: dict[str, Note] | None = None) -> Verdict:
    """Whether these hitpoints can all be struck at one instant. ``notes`` (by hitpoint)
    adds what the notes say: a grace note takes the other hand, a set hand is that hand."""
    notes = notes or {}
    refs = {r.id: r for r in kit.hitpoints()}
    sticks = [h for h in hits if h in refs and refs[h].hitpoint.kind in STICK_KINDS]
    graced = [h for h in sticks if h in notes and notes[h].grace]
    if len(sticks) + len(graced) > 2:
        if graced:
            return Verdict(False, f"a {notes[graced[0]].grace} on {graced[0]} needs the other "
                                  f"hand, which plays {', '.join(h for h in sticks if h != graced[0])}")
        return Verdict(False, f"more than two stick strokes at once ({', '.join(sticks)}): "
                              "a drummer has two hands")
    set_hands = [(h, notes[h].hand) for h in sticks if h in notes and notes[h].hand]
    if len(set_hands) == 2 and set_hands[0][1] == set_hands[1][1]:
        return Verdict(False, f"{set_hands[0][0]} and {set_hands[1][0]} are both set to the "
                              f"{'right' if set_hands[0][1] == 'R' else 'left'} hand at once")
    by_part: dict[str, list[str]] = {}
    for h in hits:
        if h in refs:
            by_part.setdefault(refs[h].part.id, []).append(h)
    for hs in by_part.values():
        if len(hs) < 2:
            continue
        part = refs[hs[0]].part
        if part.role == "hihat":
            feet = [h for h in hs if refs[h].hitpoint.kind not in STICK_KINDS]
            stick = [h for h in hs if refs[h].hitpoint.kind in STICK_KINDS]
            if len(feet) == 1 and len(stick) == 1:
                # The foot's "chick" under a stick stroke is played all the time (the thesis
                # refused it; real grooves are full of it), in whatever state the stick
                # finds the cymbals as the foot brings them together.
                continue
        return Verdict(False, f"two hitpoints of the same drum at once ({', '.join(hs)})")
    return OK


def check_note(kit: Kit, song: Song, block_index: int, hid: str, step: int,
               offset: int = 0, velocity: int = 100, hand: str | None = None,
               grace: str | None = None, hihat: str | None = None) -> Verdict:
    """May a note on ``hid`` go at ``step`` (+ ``offset`` thirds) of block ``block_index``,
    with the given set hand, grace note and hi-hat state? An existing note in the same cell
    is being replaced, so it does not count."""
    if not 0 <= block_index < len(song.blocks):
        return Verdict(False, f"there is no block {block_index + 1}")
    block = song.blocks[block_index]
    if hid not in set(kit.hitpoint_ids()):
        return Verdict(False, f"the kit has no hitpoint {hid}")
    if not 0 <= step < block.length:
        return Verdict(False, f"step {step + 1} is outside the block (1..{block.length})")
    if offset not in OFFSETS:
        return Verdict(False, "an offset is -1, 0 or +1 third of a 1/32 step")
    meter = song.meter_of(block_index)
    if offset and not meter.allows_offsets:
        return Verdict(False, f"triplet offsets exist where the beat divides in two "
                              f"(2/4, 4/4, 5/4, 7/4), not in {meter}")
    if step == 0 and offset < 0:
        return Verdict(False, "a note cannot sound before its block starts")
    lo, hi = VELOCITY_RANGE
    if not (isinstance(velocity, int) and lo <= velocity <= hi):
        return Verdict(False, f"velocity must be {lo}..{hi}")
    if hand not in (None, *HANDS):
        return Verdict(False, "a note's hand is R, L or automatic")
    if grace not in (None, *GRACES):
        return Verdict(False, f"a grace note is {' or '.join(GRACES)}")
    if hihat is not None:
        if hihat not in HIHAT_STATES:
            return Verdict(False, f"a hi-hat state is {', '.join(HIHAT_STATES)}")
        if hid not in hihat_stick_hitpoints(kit):
            return Verdict(False, f"{hid} is not a stick hitpoint of a hi-hat: no open/closed")
    others = _instant_notes(block, step, offset, skip=hid)
    note = Note(velocity, offset, hand, grace, hihat)
    return check_instant(kit, [*(h for h, _ in others), hid], {**dict(others), hid: note})


def song_violations(kit: Kit, song: Song) -> list[tuple[int, int, int, str]]:
    """Every unplayable instant: (block index, step, offset, reason)."""
    out = []
    for bi, block in enumerate(song.blocks):
        instants: dict[tuple[int, int], dict[str, Note]] = {}
        for (h, s), n in block.notes.items():
            instants.setdefault((s, n.offset), {})[h] = n
        for (s, off), notes in sorted(instants.items()):
            v = check_instant(kit, sorted(notes), notes)
            if not v:
                out.append((bi, s, off, v.reason))
    return out
