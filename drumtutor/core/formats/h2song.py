"""Hydrogen songs (``.h2song``) -> our songs.

    from drumtutor.core.formats import h2song
    song, kit_import, report = h2song.read("GM_kit_demo1.h2song")        # on its own kit
    song, _, report = h2song.read("GM_kit_demo1.h2song", kit=my_kit)    # on one of ours

The pattern sequence is unrolled: each column of the sequence (the patterns that play
together) lasts as long as its longest pattern and becomes bar-long blocks; bars that
repeat become the same block. Hydrogen counts 48 ticks to a quarter note, so a 1/32 step
is 6 of them and a third of a step 2: triplets land exactly. A note off that grid goes to
the nearest place on it and is reported (as are notes whose instrument the kit cannot
play, note-offs, and what of Hydrogen's playing we do not model: humanize, swing,
lead/lag, probability).

Without ``kit``, the song's own instruments become the kit (``h2kit.from_root``): their
samples are found in the drumkit the song names (``<drumkit>``), by name among the
installed Hydrogen kits.
"""
from __future__ import annotations

from collections import Counter
from pathlib import Path

from drumtutor.core.base.limits import MAX_BLOCKS, MAX_NOTES
from drumtutor.core.formats.builder import Issue, Placing, Report, TooLong, build_song
from drumtutor.core.formats.drummap import KitMap, Sound
from drumtutor.core.formats.h2common import (
    H2_TICKS_PER_QUARTER,
    HydrogenError,
    instruments,
    number,
    parse_xml,
    role_of,
    text,
    tom_rank,
)
from drumtutor.core.song.model import SUPPORTED_METERS, TEMPO_RANGE, Meter

TICKS_PER_QUARTER = 24
H2_PER_TICK = H2_TICKS_PER_QUARTER // TICKS_PER_QUARTER  # 2
TOM_SLOT = {0.0: 1, 1.0: 2, 1.5: 2, 2.0: 3, 3.0: 4}


def sound_of(name: str) -> Sound | None:
    """The drum-map sound a Hydrogen instrument plays (for songs put on one of our kits)."""
    role, art = role_of(name)
    if role is None:
        return None
    if role == "tom":
        return Sound("tom", TOM_SLOT.get(tom_rank(name), 2), "head", name=name)
    if role == "hihat":
        return {"closed": Sound("hihat", art="bow", hihat="closed", name=name),
                "open": Sound("hihat", art="edge", hihat="open", name=name),
                "half": Sound("hihat", art="edge", hihat="half", name=name),
                "pedal": Sound("hihat", art="pedal", name=name)}[art]
    return Sound(role, 0, art, name=name)


def _meter(size: int, denominator: int) -> Meter | None:
    """A pattern's own bar: ``size`` ticks of 48 a quarter, counted in 1/denominator."""
    if denominator <= 0:
        return None
    per = H2_TICKS_PER_QUARTER * 4 // denominator
    if per <= 0 or size % per:
        return None
    m = (size // per, denominator)
    return Meter(*m) if m in SUPPORTED_METERS else None


def read(path: str | Path, kit=None):
    """(song, kit import or None, report)."""
    from drumtutor.core.formats import h2kit

    path = Path(path)
    root = parse_xml(path)
    if root.tag != "song":
        raise HydrogenError(f"not a Hydrogen song (root element <{root.tag}>)", path)
    report = Report(path.name)
    imp = None
    if kit is None:
        kit_name = next((text(i, "drumkit") for i in root.iter("instrument")
                         if text(i, "drumkit")), "")
        if not kit_name:
            raise HydrogenError("the song names no drumkit: give one of ours with --kit", path)
        folder = h2kit.locate_for_song(kit_name, path).parent
        imp = h2kit.from_root(root, path, folder, kit_name)
        kit = imp.kit
        report.remarks += [f"kit {kit_name}: {line}" for line in imp.lines]
    kmap = KitMap(kit)
    targets: dict[str, tuple[str, str | None]] = {}
    names = {}
    for ins in instruments(root, path):
        names[ins.id] = ins.name
        if imp is not None and ins.id in imp.hitpoints:
            targets[ins.id] = imp.hitpoints[ins.id]
            continue
        snd = sound_of(ins.name)
        tg = kmap.target(snd) if snd is not None else None
        if tg is not None:
            targets[ins.id] = (tg.hitpoint, tg.hihat)
    bpm = number(root, "bpm", 120.0, path)
    lo, hi = TEMPO_RANGE
    if not lo <= bpm <= hi:
        report.remarks.append(f"tempo {bpm:g} BPM is outside {lo:g}..{hi:g}: set to the limit")
        bpm = min(hi, max(lo, bpm))
    for key, what in (("humanize_time", "humanize time"), ("humanize_velocity",
                                                           "humanize velocity"),
                      ("swing_factor", "swing")):
        v = number(root, key, 0.0, path)
        if v:
            report.remarks.append(f"{what} {v:g} is not imported: the song plays as written")
    patterns = {}
    meters_seen: Counter = Counter()
    plist = root.find("patternList")
    for p in (plist.findall("pattern") if plist is not None else []):
        at = f"pattern {text(p, 'name')[:40]!r}"
        size = int(number(p, "size", 192, path, at))
        den = int(number(p, "denominator", 4, path, at))
        # Hydrogen >= 0.9.4: pattern/noteList; older: pattern/sequenceList/sequence/noteList.
        notes = [n for nl in [p.find("noteList"), *p.findall("sequenceList/sequence/noteList")]
                 if nl is not None for n in nl.findall("note")]
        patterns[text(p, "name")] = (max(1, size), notes)
        m = _meter(size, den)
        if m is not None:
            meters_seen[m] += 1
    meter = meters_seen.most_common(1)[0][0] if meters_seen else Meter(4, 4)
    seq = root.find("patternSequence")
    columns = [[(pid.text or "").strip() for pid in g.findall("patternID")]
               for g in (seq.findall("group") if seq is not None else [])]
    if not columns:
        raise HydrogenError("the song has no pattern sequence", path)
    # Counted before anything is built: 1,000 notes in a pattern played 20,000 times took
    # 1.9 GB; a song holds MAX_BLOCKS bars and MAX_NOTES notes.
    if len(columns) > MAX_BLOCKS:
        raise HydrogenError(f"the pattern sequence has {len(columns)} columns (a song holds "
                            f"at most {MAX_BLOCKS} blocks)", path)
    played = sum(len(patterns[c][1]) for col in columns for c in col if c in patterns)
    if played > MAX_NOTES:
        raise HydrogenError(f"the pattern sequence plays {played} notes (a song holds at most "
                            f"{MAX_NOTES})", path)
    placings: list[Placing] = []
    meters: list[tuple[int, Meter]] = []
    h2_at = 0  # Hydrogen ticks from the song's start
    sec_per_h2 = 60.0 / (bpm * H2_TICKS_PER_QUARTER)
    grid = 2 if meter.allows_offsets else 6  # a third of a step, or a whole step
    off_grid = Counter()
    for col in columns:
        known = [c for c in col if c in patterns]
        for c in col:
            if c not in patterns:
                report.remarks.append(f"pattern {c!r} of the sequence does not exist: skipped")
        length = max((patterns[c][0] for c in known), default=0)
        if length == 0:
            continue
        meters.append((h2_at // H2_PER_TICK, meter))
        for c in known:
            for n in patterns[c][1]:
                where = f"pattern {c!r} note"
                pos = int(number(n, "position", 0, path, where))
                if not 0 <= pos < length:
                    continue
                report.notes_in += 1
                at_s = (h2_at + pos) * sec_per_h2
                iid = text(n, "instrument")
                name = names.get(iid, f"instrument {iid}")
                where = f"pattern {c!r} tick {pos}"
                if text(n, "note_off") == "true":
                    report.issues.append(Issue(at_s, where, name, "a note-off (stops a sound)"))
                    continue
                if iid not in targets:
                    report.issues.append(Issue(at_s, where, name,
                                               "the kit has nothing to play it on"))
                    continue
                q = round(pos / grid) * grid
                if q != pos:
                    off_grid[c] += 1
                    report.remarks.append(f"{at_s:8.3f} s  {where}: {name} off the grid, moved "
                                          f"{(q - pos) * sec_per_h2 * 1000:+.1f} ms")
                report.errors_ms.append(abs(q - pos) * sec_per_h2 * 1000.0)
                vel = min(128, max(1, round(number(n, "velocity", 0.8, path, where) * 128)))
                hid, state = targets[iid]
                if number(n, "leadlag", 0.0, path, where) \
                        or number(n, "probability", 1.0, path, where) != 1.0:
                    report.remarks.append(f"{at_s:8.3f} s  {where}: {name}: lead/lag and "
                                          "probability are not imported")
                placings.append(Placing((h2_at + q) // H2_PER_TICK, hid, vel, state, None,
                                        at_s, name))
        h2_at += length
    if not meters:
        raise HydrogenError("the pattern sequence names no pattern the song has", path)
    try:
        song = build_song(kit, placings, meters, bpm, text(root, "name") or path.stem, report,
                          end_tick=h2_at // H2_PER_TICK)
    except TooLong as exc:
        raise HydrogenError(f"the song is too long: {exc}", path) from None
    if off_grid:
        report.remarks.append(f"{sum(off_grid.values())} notes off the 1/32 grid "
                              f"(with triplet thirds) moved to it")
    return song, imp, report
