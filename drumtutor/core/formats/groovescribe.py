"""GrooveScribe grooves (its share URL) <-> songs.

    from drumtutor.core.formats import groovescribe
    song, report = groovescribe.read(url_or_query, kit)
    url, problems = groovescribe.write(song, kit, stickings="set")   # or "planned", "none"

The URL's query holds ``TimeSig`` (4/4), ``Div`` (notes per whole note: 4 8 16 32, or the
triplet divisions 12 24 48), ``Tempo``, ``Swing`` (%), ``Measures``, ``Title`` and one line
per voice, ``|``-separated measures of one letter per note (``-`` a rest):

* ``H`` (cymbals): x hi-hat, X accented, o open, + closed, r ride, b ride bell, c crash,
  m cowbell, s stacker (a china here), n / N metronome (not a drum: reported);
* ``S``: o snare, O accented, g ghost, x cross-stick (our rim), f flam, d drag, b buzz (a
  single stroke here, reported);
* ``K``: o kick, x hi-hat foot, X both;
* ``T1`` .. ``T4``: toms from high to low (o, or x on T1 / T4);
* ``Stickings``: R, L, B (both), c (a count: ignored).

Velocities: accent 120, normal 90, ghost 40 (written back as X/O for >= 110 and g for
<= 50). A triplet division in a meter without triplet thirds cannot be placed: reported.

Export picks one division for the whole groove (GrooveScribe has one): the coarsest that
holds every note; a song with both 1/32 notes and triplet thirds has none (that needs 96 a
whole note), so the one that moves the fewest notes by a single tick (1/96 of a whole
note: 24 ms at 105 BPM, the size of a triplet third's offset) onto its grid, reported in
one line; only what would share a cell with another note of its line is left out.
"""
from __future__ import annotations

import re
import urllib.parse

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.formats.builder import TICKS_PER_QUARTER, Issue, Placing, Report, build_song
from drumtutor.core.formats.drummap import KitMap, Sound
from drumtutor.core.song.model import SUPPORTED_METERS, TEMPO_RANGE, Meter, Song

GROOVESCRIBE_URL = "https://www.mikeslessons.com/gscribe"
DIVISIONS = (4, 8, 12, 16, 24, 32, 48)
ACCENT, NORMAL, GHOST = 120, 90, 40
MAX_MEASURES = 256  # a groove is a few bars; this bounds a hostile URL
SNAP_TICKS = 1  # export: a note this many of our ticks off the division moves onto it


class GrooveError(DrumtutorError):
    """A groove URL that cannot be read."""


def div_ticks(div: int, meter: Meter) -> float:
    """Our ticks (24 a quarter) per note of division ``div`` (a 1/div of a whole note)."""
    return 4 * TICKS_PER_QUARTER / div


def notes_per_measure(div: int, meter: Meter) -> float:
    return div / 4 * meter.numerator * 4 / meter.denominator


# letter -> (sound, velocity, grace, hihat state); a sound None: not a drum of a kit
H_LETTERS = {"x": (Sound("hihat", art="bow", hihat="closed", name="hi-hat"), NORMAL, None, None),
             "X": (Sound("hihat", art="bow", hihat="closed", name="hi-hat accent"), ACCENT,
                   None, None),
             "o": (Sound("hihat", art="edge", hihat="open", name="open hi-hat"), NORMAL, None,
                   None),
             "+": (Sound("hihat", art="bow", hihat="closed", name="closed hi-hat"), NORMAL,
                   None, "closed"),
             "r": (Sound("ride", 0, "bow", name="ride"), NORMAL, None, None),
             "b": (Sound("ride", 0, "bell", name="ride bell"), NORMAL, None, None),
             "c": (Sound("crash", 0, "edge", name="crash"), NORMAL, None, None),
             "m": (Sound("cowbell", art="body", name="cowbell"), NORMAL, None, None),
             "s": (Sound("china", art="edge", name="stacker"), NORMAL, None, None)}
S_LETTERS = {"o": (Sound("snare", art="head", name="snare"), NORMAL, None, None),
             "O": (Sound("snare", art="head", name="snare accent"), ACCENT, None, None),
             "g": (Sound("snare", art="head", name="snare ghost"), GHOST, None, None),
             "x": (Sound("snare", art="rim", name="cross-stick"), NORMAL, None, None),
             "f": (Sound("snare", art="head", name="snare flam"), NORMAL, "flam", None),
             "d": (Sound("snare", art="head", name="snare drag"), NORMAL, "drag", None),
             "b": (Sound("snare", art="head", name="snare buzz"), NORMAL, None, None)}
K_KICK = Sound("kick", name="kick")
K_FOOT = Sound("hihat", art="pedal", name="hi-hat foot")
TOM_SLOTS = {"T1": 1, "T2": 2, "T3": 3, "T4": 4}  # GM tom slots (drumtutor.core.formats.drummap)


def query_of(text: str) -> dict[str, str]:
    """The groove's parameters from a URL, a bare query, or a file's text holding one
    (keys case-insensitive, as GrooveScribe reads them)."""
    text = text.strip()
    if "?" in text:
        text = text.split("?", 1)[1]
    out: dict[str, str] = {}
    for pair in text.split("&"):
        key, sep, val = pair.partition("=")
        if sep and key.strip():
            out.setdefault(key.strip().lower(), urllib.parse.unquote(val.strip()))
    if not any(k in out for k in ("h", "s", "k", "t1", "t2", "t3", "t4")):
        raise GrooveError("not a GrooveScribe groove (no H=, S=, K= or T1..T4= line)")
    return out


def _int(q: dict, key: str, default: int) -> int:
    try:
        return int(q.get(key, default))
    except ValueError:
        return default


def _letters(line: str) -> str:
    return re.sub(r"[:!()\[\]|]", "", line)


def read(text: str, kit, source: str = "groove") -> tuple[Song, Report]:
    q = query_of(text)
    num, _, den = q.get("timesig", "4/4").partition("/")
    try:
        meter = Meter(int(num), int(den))
    except ValueError:
        raise GrooveError(f"TimeSig {q.get('timesig')!r} is not a meter like 4/4") from None
    if (meter.numerator, meter.denominator) not in SUPPORTED_METERS:
        raise GrooveError(f"TimeSig {meter} is not supported (supported: "
                          f"{' '.join(f'{a}/{b}' for a, b in SUPPORTED_METERS)})")
    div = _int(q, "div", 16)
    if div not in DIVISIONS:
        raise GrooveError(f"Div {div} is not one of {', '.join(map(str, DIVISIONS))}")
    per = notes_per_measure(div, meter)
    if per != int(per):
        raise GrooveError(f"Div {div} does not divide a bar of {meter}")
    per = int(per)
    measures = min(MAX_MEASURES, max(1, _int(q, "measures", 1)))
    tempo = float(_int(q, "tempo", 80))
    report = Report(source)
    lo, hi = TEMPO_RANGE
    if not lo <= tempo <= hi:
        report.remarks.append(f"Tempo {tempo:g} is outside {lo:g}..{hi:g} BPM: set to the limit")
        tempo = min(hi, max(lo, tempo))
    swing = _int(q, "swing", 0)
    if swing:
        report.remarks.append(f"Swing {swing} % is not imported: the groove plays straight")
    unit = div_ticks(div, meter)
    kmap = KitMap(kit)
    total = per * measures
    placings: list[Placing] = []
    step_s = 60.0 / tempo / TICKS_PER_QUARTER

    def place(i: int, snd: Sound, vel: int, grace, state, letter: str, voice: str) -> None:
        report.notes_in += 1
        t = i * unit
        at = t * step_s
        where = f"measure {i // per + 1} note {i % per + 1}"
        if t != int(t) or (int(t) % 3 and not meter.allows_offsets):
            report.issues.append(Issue(at, where, f"{voice} {letter!r}",
                                       f"a triplet note in {meter}, which has no triplet "
                                       "thirds"))
            return
        tg = kmap.target(snd)
        if tg is None:
            report.issues.append(Issue(at, where, snd.name, "the kit has nothing to play it on"))
            return
        if tg.substitute:
            report.substitutions[tg.substitute] += 1
        placings.append(Placing(int(t), tg.hitpoint, vel, state or tg.hihat, grace, at,
                                snd.name, 1))

    for voice in ("h", "s", "k", "t1", "t2", "t3", "t4"):
        line = q.get(voice)
        if line is None:
            continue
        notes = _letters(line)
        if len(notes) > total:
            report.remarks.append(f"{voice.upper()}: {len(notes) - total} notes past "
                                  f"{measures} measures ignored")
        for i, letter in enumerate(notes[:total]):
            if letter == "-":
                continue
            if voice == "h":
                if letter in "nN":
                    report.notes_in += 1
                    report.issues.append(Issue(i * unit * step_s, f"note {i + 1}",
                                               "metronome", "not a drum"))
                    continue
                entry = H_LETTERS.get(letter)
            elif voice == "s":
                entry = S_LETTERS.get(letter)
                if letter == "b":
                    report.remarks.append(f"measure {i // per + 1}: a buzz roll is played as "
                                          "one stroke")
            elif voice == "k":
                if letter in "oX":
                    place(i, K_KICK, NORMAL, None, None, letter, "K")
                if letter in "xX":
                    place(i, K_FOOT, NORMAL, None, None, letter, "K")
                if letter not in "oxX":
                    report.notes_in += 1
                    report.issues.append(Issue(i * unit * step_s, f"note {i + 1}", "K",
                                               f"unknown letter {letter!r}"))
                continue
            else:
                entry = (Sound("tom", TOM_SLOTS[voice.upper()], "head", name=voice.upper()),
                         NORMAL, None, None) if letter in "oxO" else None
            if entry is None:
                report.notes_in += 1
                report.issues.append(Issue(i * unit * step_s, f"note {i + 1}", voice.upper(),
                                           f"unknown letter {letter!r}"))
                continue
            snd, vel, grace, state = entry
            place(i, snd, vel, grace, state, letter, voice.upper())
    title = q.get("title", "").replace("+", " ").strip() or "GrooveScribe groove"
    _stickings(placings, q.get("stickings"), unit, total, kit, report)
    meters = [(k * meter.bar_steps * 3, meter) for k in range(measures)]
    song = build_song(kit, placings, meters, tempo, title, report,
                      end_tick=measures * meter.bar_steps * 3)
    return song, report


def _stickings(placings: list[Placing], line: str | None, unit: float, total: int, kit,
               report: Report) -> None:
    """R / L set the hand of the one stick note at that place (B and a count set none)."""
    if not line:
        return
    from drumtutor.core.kit.catalog import STICK_KINDS

    kinds = {r.id: r.hitpoint.kind for r in kit.hitpoints()}
    at: dict[int, list[Placing]] = {}
    for p in placings:
        if kinds.get(p.hitpoint) in STICK_KINDS:
            at.setdefault(p.tick, []).append(p)
    skipped = 0
    for i, letter in enumerate(_letters(line)[:total]):
        if letter.upper() not in "RL":
            continue
        here = at.get(int(i * unit), []) if i * unit == int(i * unit) else []
        if len(here) == 1:
            here[0].hand = letter.upper()
        else:
            skipped += 1
    if skipped:
        report.remarks.append(f"{skipped} stickings not set (no single stick note there)")


# ---- export -----------------------------------------------------------------------------

def _h_letter(role: str, name: str, note) -> str | None:
    if role == "hihat":
        own_open = name in ("edge", "open")
        state = note.hihat or ("open" if own_open else "closed")
        if state in ("open", "half"):
            return "o"
        if note.hihat == "closed" and own_open:
            return "+"
        return "X" if note.velocity >= 110 else "x"
    if role == "ride":
        return "b" if name == "bell" else "r"
    if role in ("crash", "splash"):
        return "c"
    if role == "china":
        return "s"
    if role == "cowbell":
        return "m"
    return None


def write(song: Song, kit, stickings: str = "set", base: str = GROOVESCRIBE_URL
          ) -> tuple[str, list[str]]:
    """The groove's URL, and what it could not say (one line each)."""
    from drumtutor.core.kit.catalog import FOOT_KINDS

    meter = song.meter
    refs = {r.id: r for r in kit.hitpoints()}
    kmap = KitMap(kit)
    bar_ticks = meter.bar_steps * 3
    problems: list[str] = []
    notes = []  # (tick of the groove, hid, note, block, tick of the song)
    start = 0
    # One TimeSig and one Tempo per groove: blocks with their own are written in the song's
    # (said in one line); notes past a bar of the song's meter cannot be written at all.
    own: list[int] = []
    past = 0
    for bi, b in enumerate(song.blocks):
        if b.meter is not None and b.meter != meter or b.tempo is not None \
                and b.tempo != song.tempo:
            own.append(bi)
        elif b.length != meter.bar_steps:
            problems.append(f"block {bi + 1} is {b.length} steps, not a bar: padded with rests")
        for (hid, step), n in b.notes.items():
            if step * 3 + n.offset >= bar_ticks:
                past += 1
                continue
            notes.append((bi * bar_ticks + step * 3 + n.offset, hid, n, bi,
                          (start + step) * 3 + n.offset))
        start += b.length
    if own:
        which = sorted({f"{song.meter_of(i)} at {song.tempo_of(i):g} BPM" for i in own})
        problems.append(
            f"{len(own)} block(s) ({_block_list(own)}) have their own meter or tempo "
            f"({', '.join(which)}): GrooveScribe has one TimeSig and Tempo per groove, written "
            f"as {meter} at {round(song.tempo)} BPM"
            + (f"; {past} note(s) past a bar of {meter} left out" if past else ""))
    # The division that holds every note, the coarsest such. When none does (1/32 steps
    # and triplet thirds in one song need 96 a whole note; GrooveScribe's finest are 32
    # and 48), the one that moves the fewest notes by one tick (a 1/96 note: a triplet
    # third onto its 1/32 step, or a 1/32 onto the 1/48 grid) and drops none it can move.
    places = [t % bar_ticks for t, *_ in notes]
    fits = [d for d in DIVISIONS if notes_per_measure(d, meter) == int(notes_per_measure(d, meter))]

    def misses(d: int) -> tuple[int, int, int]:
        u = int(div_ticks(d, meter))
        off = [min(t % u, u - t % u) for t in places if t % u]
        return sum(1 for x in off if x > SNAP_TICKS), len(off), d

    div = min(fits, key=misses)
    unit = int(div_ticks(div, meter))
    moved: list[int] = []  # ticks each moved note went
    per = int(notes_per_measure(div, meter))
    measures = max(1, len(song.blocks))
    total = per * measures
    lines = {v: ["-"] * total for v in ("H", "S", "K", "T1", "T2", "T3", "T4", "Stickings")}
    planned = _planned_hands(song, kit) if stickings == "planned" else {}
    for t, hid, n, bi, song_t in sorted(notes, key=lambda x: (x[0], x[1])):
        ref = refs.get(hid)
        if ref is None:
            continue
        r = t % unit
        if r and min(r, unit - r) > SNAP_TICKS:
            problems.append(f"block {bi + 1}: {hid} at tick {t % bar_ticks} is off the "
                            f"{div}-division grid: left out")
            continue
        i = t // unit
        if r:  # one tick off: the nearer cell (a tie: the earlier, unless it is taken)
            i = i + 1 if unit - r < r else i
            voice = _voice_of(ref, kmap)
            if unit - r == r and voice and lines[voice][i] != "-" and i + 1 < total:
                i += 1
            if i >= total:  # past the song's last cell
                problems.append(f"block {bi + 1}: {hid} at tick {t % bar_ticks} is off the "
                                f"{div}-division grid at the song's end: left out")
                continue
            moved.append(t)
        role, name = ref.part.role, ref.hitpoint.name
        voice, letter = None, None
        if role == "kick":
            voice, letter = "K", "o"
        elif role == "hihat" and ref.hitpoint.kind in FOOT_KINDS:
            voice, letter = "K", "x"
        elif role == "snare":
            voice = "S"
            if ref.hitpoint.kind == "shoulder" or name == "rim":
                letter = "x"
            elif n.grace:
                letter = "f" if n.grace == "flam" else "d"
            else:
                letter = "O" if n.velocity >= 110 else "g" if n.velocity <= 50 else "o"
        elif role in ("rack-tom", "floor-tom"):
            slot = kmap.tom_slot[ref.part.id]
            voice, letter = ("T1", "T1", "T2", "T3", "T4", "T4")[slot], "o"
        else:
            voice, letter = "H", _h_letter(role, name, n)
        if letter is None:
            problems.append(f"block {bi + 1}: {hid} has no GrooveScribe letter: left out")
            continue
        cur = lines[voice][i]
        if voice == "K" and cur != "-" and cur != letter:
            letter = "X"  # kick and hi-hat foot together
        elif cur != "-":
            problems.append(f"block {bi + 1}: {hid} shares one {voice} note with another "
                            f"at tick {t % bar_ticks}: left out")
            continue
        lines[voice][i] = letter
        hand = (n.hand if stickings == "set" else planned.get((song_t, hid)) if stickings ==
                "planned" else None)
        if hand and ref.hitpoint.kind not in FOOT_KINDS:
            prev = lines["Stickings"][i]
            lines["Stickings"][i] = hand if prev in ("-", hand) else "B"

    if moved:
        ms = 60000.0 / song.tempo / TICKS_PER_QUARTER * SNAP_TICKS
        problems.append(f"{len(moved)} notes moved by one tick (1/96 of a whole note, "
                        f"{ms:.1f} ms) onto the Div={div} grid: GrooveScribe has no division "
                        "for 1/32 notes and triplets together")

    def joined(cells: list[str]) -> str:
        return "|" + "|".join("".join(cells[k:k + per]) for k in range(0, total, per)) + "|"

    q = [f"TimeSig={meter}", f"Div={div}"]
    if song.title:
        q.append("Title=" + urllib.parse.quote(song.title))
    q += [f"Tempo={round(song.tempo)}", f"Measures={measures}"]
    if song.tempo != round(song.tempo):
        problems.append(f"tempo {song.tempo:g} written as {round(song.tempo)} (whole BPM only)")
    for v in ("H", "S", "K"):
        q.append(f"{v}={joined(lines[v])}")
    for v in ("T1", "T2", "T3", "T4"):
        if any(c != "-" for c in lines[v]):
            q.append(f"{v}={joined(lines[v])}")
    if any(c != "-" for c in lines["Stickings"]):
        q.append(f"Stickings={joined(lines['Stickings'])}")
    return base + "?" + "&".join(q), problems


def _block_list(blocks: list[int]) -> str:
    """0-based indices as "3, 5-7" (1-based)."""
    runs: list[list[int]] = []
    for i in blocks:
        if runs and i == runs[-1][1] + 1:
            runs[-1][1] = i
        else:
            runs.append([i, i])
    return ", ".join(f"{a + 1}" if a == b else f"{a + 1}-{b + 1}" for a, b in runs)


def _voice_of(ref, kmap) -> str | None:
    """The GrooveScribe line a hitpoint's notes go on (as ``write`` chooses it)."""
    from drumtutor.core.kit.catalog import FOOT_KINDS

    role = ref.part.role
    if role == "kick" or (role == "hihat" and ref.hitpoint.kind in FOOT_KINDS):
        return "K"
    if role == "snare":
        return "S"
    if role in ("rack-tom", "floor-tom"):
        return ("T1", "T1", "T2", "T3", "T4", "T4")[kmap.tom_slot[ref.part.id]]
    return "H"


def _planned_hands(song: Song, kit) -> dict[tuple[int, str], str]:
    """(song tick, hitpoint) -> R / L as the hand planner plays the song."""
    from drumtutor.core.motion.plan import planned_strokes

    out = {}
    for s in planned_strokes(kit, song):
        if s.grace == 0 and s.limb in ("RH", "LH"):
            out[(s.tick, s.hitpoint)] = s.limb[0]
    return out
