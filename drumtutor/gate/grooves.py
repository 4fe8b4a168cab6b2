"""Seeded grooves for the motion gate (material the motion was not tuned to): one to four bars in any meter the
song model supports, 40..200 BPM, using every stroke kind the kit offers -- rimshots
(the snare rim's shoulder stroke), the ride bell, the hi-hat's and crashes' edges, open,
half and closed hi-hat under the stick and the hi-hat foot, flams, drags, doubles (two
strokes of one hand in a row), 16ths on the hi-hat with both hands, a fill round every
tom, crashes with the kick, ghost notes after accents, triplets where the meter has them.

Every note goes through the editor's own rule (``drumtutor.core.song.rules.check_note``)
before it is written; a refused note is left out and counted (``GateGroove.filtered``, with
the reasons), so the song passes ``song_violations`` and ``drumtutor check``.

Cross-sticks: no hitpoint kind of the catalog is a cross-stick, so no kit offers one.
Tempo: the song model plays 1..200 BPM (``TEMPO_RANGE``); the issue's 240 is out of it.
"""
from __future__ import annotations

import random
from collections import Counter
from dataclasses import dataclass, field

from drumtutor.core.kit.model import Kit
from drumtutor.core.song.model import SUPPORTED_METERS, TEMPO_RANGE, Block, Meter, Note, Song
from drumtutor.core.song.rules import check_note

TEMPO = (40.0, min(200.0, TEMPO_RANGE[1]))
BARS = (1, 4)
# Every kind a groove can hold; GateGroove.kinds says which one did.
KINDS = ("rimshot", "ride_bell", "ride_bow", "hihat_edge", "crash_edge", "hihat_open",
         "hihat_half", "hihat_closed", "hihat_foot", "flam", "drag", "double",
         "hihat_16ths_both_hands", "tom_fill_every_tom", "crash_with_kick",
         "ghost_after_accent", "triplet", "splash", "china", "cowbell")
ACCENT = (112, 127)
GHOST = (18, 38)
NORMAL = (70, 100)


@dataclass
class GateGroove:
    song: Song
    seed: int
    kinds: set[str] = field(default_factory=set)
    filtered: int = 0
    reasons: Counter = field(default_factory=Counter)

    def describe(self) -> str:
        s = self.song
        return (f"groove seed {self.seed}: {len(s.blocks)} bars of {s.meter} at {s.tempo:g} BPM, "
                f"{sum(len(b.notes) for b in s.blocks)} notes ({self.filtered} refused by the "
                f"song rules), {', '.join(sorted(self.kinds))}")


class _Writer:
    """Adds notes to a song through the song rules, remembering what was refused."""

    def __init__(self, kit: Kit, song: Song, g: GateGroove):
        self.kit, self.song, self.g = kit, song, g
        self.hids = set(kit.hitpoint_ids())

    def add(self, block: int, hid: str | None, step: int, velocity: int, kind: str | None = None,
            offset: int = 0, hand: str | None = None, grace: str | None = None,
            hihat: str | None = None) -> bool:
        if hid is None or hid not in self.hids:
            return False
        b = self.song.blocks[block]
        if not 0 <= step < b.length:
            return False
        v = check_note(self.kit, self.song, block, hid, step, offset, velocity, hand, grace, hihat)
        if not v:
            self.g.filtered += 1
            self.g.reasons[v.reason.split(" (")[0][:60]] += 1
            return False
        b.notes[(hid, step)] = Note(velocity, offset, hand, grace, hihat)
        if kind:
            self.g.kinds.add(kind)
        return True


def _roles(kit: Kit) -> dict[str, list[str]]:
    """Role -> the kit's hitpoint ids (tree order), and a few names of our own: the snare
    rim, the ride bell and bow, the hi-hat bow, edge and pedal."""
    out: dict[str, list[str]] = {}
    for r in kit.hitpoints():
        role, name = r.part.role, r.hitpoint.name
        key = {("snare", "rim"): "rim", ("ride", "bell"): "bell", ("ride", "bow"): "ride",
               ("hihat", "edge"): "hh_edge", ("hihat", "pedal"): "hh_foot",
               ("hihat", "bow"): "hh"}.get((role, name), role)
        out.setdefault(key, []).append(r.id)
    # Toms in the order a fill goes round them: rack toms left to right as the drummer
    # sees them (+X is the left; mirrored kits too), then the floor toms.
    m = kit.world_matrices()
    side = -1.0 if any(h.endswith("/pedal") and kit.hitpoint_ref(h).hitpoint.kind == "left-foot"
                       and kit.hitpoint_ref(h).part.role == "kick" for h in out.get("kick", [])) \
        else 1.0
    for role in ("rack-tom", "floor-tom"):
        out[role] = sorted(out.get(role, []), key=lambda h: -side * kit.hitpoint_world(h, m)[0])
    return out


def _one(rng: random.Random, ids: list[str] | None) -> str | None:
    return rng.choice(ids) if ids else None


def generate_groove(seed: int, kit: Kit) -> GateGroove:
    """The groove of ``seed`` on ``kit``: the same song for the same seed and kit."""
    rng = random.Random(f"drumtutor-gate-groove:{seed}")
    meter = Meter(*rng.choice(SUPPORTED_METERS))
    tempo = float(round(rng.uniform(*TEMPO)))
    bars = rng.randint(*BARS)
    song = Song(title=f"gate-groove-{seed}", meter=meter, tempo=tempo,
                blocks=[Block(length=meter.bar_steps, name=f"bar {i + 1}") for i in range(bars)])
    g = GateGroove(song, seed)
    w = _Writer(kit, song, g)
    roles = _roles(kit)
    fast = tempo > 150.0
    # A fill in the last bar of a longer groove (or the only bar, now and then).
    fill_bar = bars - 1 if bars > 1 or rng.random() < 0.3 else None
    for bi in range(bars):
        _bar(rng, w, roles, meter, bi, fast, fill=bi == fill_bar, first=bi == 0)
    return g


def _bar(rng: random.Random, w: _Writer, roles: dict, meter: Meter, bi: int, fast: bool,
         fill: bool, first: bool) -> None:
    n = meter.bar_steps
    beats = meter.beats
    eighth, sixteenth = 4, 2
    # --- time: hi-hat 8ths, hi-hat 16ths with both hands, or the ride (bow, bell on beats)
    keeper = rng.choice(("hh8", "hh16", "ride"))
    if fast and keeper == "hh16":
        keeper = "hh8"
    end = beats[-1] if fill else n  # the fill takes the last beat
    if keeper in ("hh8", "hh16"):
        step = sixteenth if keeper == "hh16" else eighth
        for i, s in enumerate(range(0, end, step)):
            state = rng.choices(("closed", "half", "open"), (6, 1, 1))[0]
            hid = roles["hh"][0] if rng.random() < 0.85 or not roles.get("hh_edge") \
                else roles["hh_edge"][0]
            hand = ("R" if i % 2 == 0 else "L") if keeper == "hh16" else None
            vel = rng.randint(*ACCENT) if s in beats else rng.randint(*NORMAL)
            if w.add(bi, hid, s, vel, "hihat_edge" if hid.endswith("edge") else None,
                     hand=hand, hihat=state):
                w.g.kinds.add(f"hihat_{state}")
        if keeper == "hh16" and any(h == roles["hh"][0] and n_.hand == "L"
                                    for (h, _), n_ in w.song.blocks[bi].notes.items()):
            w.g.kinds.add("hihat_16ths_both_hands")
    else:
        for s in range(0, end, eighth):
            bell = s in beats[1:] and rng.random() < 0.4
            w.add(bi, _one(rng, roles.get("bell" if bell else "ride")), s,
                  rng.randint(*NORMAL), "ride_bell" if bell else "ride_bow")
        for s in beats[1::2] if len(beats) > 2 else beats[1:]:  # the foot keeps 2 and 4
            w.add(bi, _one(rng, roles.get("hh_foot")), s, rng.randint(*NORMAL), "hihat_foot")
    # --- kick: the bar's first step, more on beats and off-beats
    w.add(bi, _one(rng, roles.get("kick")), 0, rng.randint(*ACCENT))
    for s in range(eighth, end, eighth):
        if rng.random() < (0.45 if s in beats else 0.2):
            w.add(bi, _one(rng, roles.get("kick")), s, rng.randint(*NORMAL))
    # --- a crash with the kick on the first step (and now and then on another beat)
    cym = roles.get("crash", []) + roles.get("splash", []) + roles.get("china", [])
    if first or rng.random() < 0.4:
        hid = _one(rng, cym)
        if hid and w.add(bi, hid, 0, rng.randint(*ACCENT), "crash_edge"):
            w.g.kinds.add("crash_with_kick")
            role = w.kit.hitpoint_ref(hid).part.role
            if role in ("splash", "china"):
                w.g.kinds.add(role)
    # --- snare: back-beats (a rimshot now and then), ghost notes after accents
    back = beats[1::2] if len(beats) >= 4 else beats[1:]
    for s in back:
        if s >= end:
            continue
        rim = rng.random() < 0.35 and roles.get("rim")
        hid = roles["rim"][0] if rim else _one(rng, roles.get("snare"))
        grace = rng.choices((None, "flam", "drag"), (6, 1, 1))[0]
        if w.add(bi, hid, s, rng.randint(*ACCENT), "rimshot" if rim else None, grace=grace) \
                and grace:
            w.g.kinds.add(grace)
        # the ghost note after the accent, a 16th later (the accent played as a downstroke)
        if not fast and rng.random() < 0.7:
            w.add(bi, _one(rng, roles.get("snare")), s + sixteenth + eighth * rng.randint(0, 1),
                  rng.randint(*GHOST), "ghost_after_accent")
    # --- a drag on a 16th between the hi-hat's 8ths, where the other hand is free
    if keeper == "hh8" and not fast and rng.random() < 0.4 and 6 < end \
            and w.add(bi, _one(rng, roles.get("snare")), 6, rng.randint(*NORMAL), grace="drag"):
        w.g.kinds.add("drag")
    # --- a double: two strokes of one hand in a row on the snare
    if not fast and rng.random() < 0.5:
        s = rng.choice(range(sixteenth, max(end - sixteenth, sixteenth + 1), sixteenth))
        hand = rng.choice("RL")
        if w.add(bi, _one(rng, roles.get("snare")), s, rng.randint(*NORMAL), hand=hand) \
                and w.add(bi, _one(rng, roles.get("snare")), s + sixteenth,
                          rng.randint(*NORMAL), hand=hand):
            w.g.kinds.add("double")
    # --- triplets where the meter has them: a triplet on the snare in a beat of its own
    if meter.allows_offsets and not fast and rng.random() < 0.3 and len(beats) > 2:
        s0 = beats[2] if not fill else beats[1]
        ok = [w.add(bi, _one(rng, roles.get("snare")), s0 + a, rng.randint(*NORMAL), offset=o)
              for a, o in ((0, 0), (3, -1), (5, 1))]  # 0, 2 2/3, 5 1/3 steps: thirds of a beat
        if all(ok):
            w.g.kinds.add("triplet")
    # --- cowbell on the beats, now and then
    if roles.get("cowbell") and rng.random() < 0.5:
        for s in beats:
            if s < end:
                w.add(bi, roles["cowbell"][0], s, rng.randint(*NORMAL), "cowbell")
    # --- the fill: 16ths round every tom over the last beat (and the bar's one before),
    # from the highest rack tom to the lowest floor tom, accented first, a flam now and then
    if fill:
        toms = roles.get("rack-tom", []) + roles.get("floor-tom", [])
        start = beats[-2] if len(beats) > 1 and len(toms) > 3 else beats[-1]
        steps = list(range(start, n, sixteenth))
        if toms and steps:
            played = set()
            for i, s in enumerate(steps):
                hid = toms[min(i * len(toms) // len(steps), len(toms) - 1)]
                grace = rng.choice(("flam", "drag")) if i == 0 and rng.random() < 0.6 else None
                if w.add(bi, hid, s, rng.randint(*ACCENT) if i == 0 else rng.randint(*NORMAL),
                         grace=grace):
                    played.add(hid)
                    if grace:
                        w.g.kinds.add(grace)
            w.add(bi, _one(rng, roles.get("kick")), start, rng.randint(*NORMAL))
            if played == set(toms):
                w.g.kinds.add("tom_fill_every_tom")
