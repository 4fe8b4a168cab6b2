"""MIDI drum pitches <-> the hitpoints of a kit, by role.

A pitch names a *sound* (``Sound``: a role, which instance of it, an articulation and, for
a hi-hat, its state); a kit plays a sound on one of its hitpoints, found by role, never by
name. Two pitch maps are known:

* ``gm``: General MIDI percussion (channel 10), notes 35..81;
* ``td11``: the Roland TD-11 module as recorded in the Groove MIDI Dataset, which splits
  the GM notes into head/rim and bow/edge (22 and 26 are its hi-hat edge notes, 58 the
  floor tom's rim, 40 the snare's rim shot, 55/52 the crashes' edges).

Toms: GM numbers six toms from high to low (50 48 47 45 43 41); a kit's toms are ordered
the same way (rack toms small to big, then floor toms small to big) and each kit tom
owns the GM slot ``TOM_SLOTS[n]`` gives for a kit of n toms; a pitch goes to the tom whose
slot is nearest. The same table names a kit tom's pitch on export, so export then import
gives each note back on its own tom.
"""
from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from drumtutor.core.kit.catalog import FOOT_KINDS, STICK_KINDS

GM_TOMS = (50, 48, 47, 45, 43, 41)  # high tom .. low floor tom
TOM_SLOTS = {1: (3,), 2: (1, 4), 3: (1, 3, 4), 4: (0, 1, 3, 4), 5: (0, 1, 2, 3, 4),
             6: (0, 1, 2, 3, 4, 5)}


@dataclass(frozen=True)
class Sound:
    role: str  # kick snare tom hihat ride crash splash china cowbell
    which: int = 0  # 2nd crash, 2nd ride; for toms the GM tom slot 0..5
    art: str = ""  # head rim xstick bow edge bell pedal
    hihat: str | None = None  # open / closed / half, for hi-hat sticks
    name: str = ""  # how a report names it
    exact: bool = False  # ``art`` is where the stick met it (our own files say so)


def _gm() -> dict[int, Sound]:
    m = {35: Sound("kick", name="acoustic bass drum"), 36: Sound("kick", name="bass drum"),
         37: Sound("snare", art="rim", name="side stick"),
         38: Sound("snare", art="head", name="snare"),
         40: Sound("snare", art="head", name="electric snare"),
         42: Sound("hihat", art="bow", hihat="closed", name="closed hi-hat"),
         44: Sound("hihat", art="pedal", name="pedal hi-hat"),
         46: Sound("hihat", art="edge", hihat="open", name="open hi-hat"),
         49: Sound("crash", 0, "edge", name="crash 1"),
         57: Sound("crash", 1, "edge", name="crash 2"),
         51: Sound("ride", 0, "bow", name="ride 1"), 59: Sound("ride", 1, "bow", name="ride 2"),
         53: Sound("ride", 0, "bell", name="ride bell"),
         55: Sound("splash", art="edge", name="splash"),
         52: Sound("china", art="edge", name="chinese cymbal"),
         56: Sound("cowbell", art="body", name="cowbell")}
    for slot, pitch in enumerate(GM_TOMS):
        m[pitch] = Sound("tom", slot, "head", name=f"tom {pitch}")
    return m


GM = _gm()
TD11 = {**GM,
        40: Sound("snare", art="rim", name="snare rim"),
        37: Sound("snare", art="rim", name="snare cross-stick"),
        48: Sound("tom", 1, "head", name="tom 1"), 50: Sound("tom", 1, "rim", name="tom 1 rim"),
        45: Sound("tom", 3, "head", name="tom 2"), 47: Sound("tom", 3, "rim", name="tom 2 rim"),
        43: Sound("tom", 4, "head", name="floor tom"),
        58: Sound("tom", 4, "rim", name="floor tom rim"),
        46: Sound("hihat", art="bow", hihat="open", name="hi-hat open (bow)"),
        26: Sound("hihat", art="edge", hihat="open", name="hi-hat open (edge)"),
        42: Sound("hihat", art="bow", hihat="closed", name="hi-hat closed (bow)"),
        22: Sound("hihat", art="edge", hihat="closed", name="hi-hat closed (edge)"),
        49: Sound("crash", 0, "bow", name="crash 1 bow"),
        55: Sound("crash", 0, "edge", name="crash 1 edge"),
        57: Sound("crash", 1, "bow", name="crash 2 bow"),
        52: Sound("crash", 1, "edge", name="crash 2 edge"),
        51: Sound("ride", 0, "bow", name="ride bow"), 59: Sound("ride", 0, "edge", name="ride edge"),
        53: Sound("ride", 0, "bell", name="ride bell")}
MAPS = {"gm": GM, "td11": TD11}
TD11_ONLY = frozenset({22, 26})  # below GM's range: a file holding them is a TD-11 recording


def guess_map(pitches: Iterable[int]) -> str:
    return "td11" if TD11_ONLY & set(pitches) else "gm"


# When a kit lacks a role, the nearest one that a drummer would play instead.
ROLE_FALLBACK = {"splash": ("crash",), "china": ("crash",), "crash": ("ride", "splash", "china"),
                 "ride": ("crash",)}
CATALOG_ROLES = {"tom": ("rack-tom", "floor-tom")}


@dataclass(frozen=True)
class Target:
    """Where a sound lands on a kit: a hitpoint, the hi-hat state to write (None: the
    hitpoint's own meaning), and a note when it is not the sound itself."""

    hitpoint: str
    hihat: str | None = None
    substitute: str = ""


class KitMap:
    """A kit's hitpoints by role, for import (sound -> hitpoint) and export (back)."""

    def __init__(self, kit) -> None:
        self.kit = kit
        self.parts: dict[str, list] = {}
        for part in self._parts(kit):
            role = part.role
            role = "tom" if role in CATALOG_ROLES["tom"] else role
            self.parts.setdefault(role, []).append(part)
        toms = self.parts.get("tom", [])
        toms.sort(key=lambda p: (p.role != "rack-tom", p.diameter, p.id))
        self.tom_slot = {p.id: TOM_SLOTS[min(len(toms), 6)][min(i, 5)]
                         for i, p in enumerate(toms)}
        for role in ("crash", "ride"):
            self.parts.get(role, []).sort(key=lambda p: p.id)

    @staticmethod
    def _parts(kit) -> list:
        seen, out = set(), []
        for ref in kit.hitpoints():
            if ref.part.id not in seen:
                seen.add(ref.part.id)
                out.append(ref.part)
        return out

    # --- import --------------------------------------------------------------------------
    def target(self, snd: Sound) -> Target | None:
        """The hitpoint for ``snd`` on this kit; None when the kit has nothing for it."""
        role, note = snd.role, ""
        parts = self.parts.get(role, [])
        if not parts:
            for alt in ROLE_FALLBACK.get(role, ()):
                if self.parts.get(alt):
                    parts, note = self.parts[alt], f"{snd.name or role} played on the {alt}"
                    break
        if not parts:
            return None
        if role == "tom":
            part = min(parts, key=lambda p: (abs(self.tom_slot[p.id] - snd.which),
                                             self.tom_slot[p.id]))
        else:
            part = parts[min(snd.which, len(parts) - 1)]
            if snd.which >= len(parts):
                note = note or f"{snd.name} played on {part.id}"
        if role == "kick" or snd.art == "pedal":
            hp = next((h for h in part.hitpoints if h.kind in FOOT_KINDS), None)
            return Target(f"{part.id}/{hp.name}", None, note) if hp else None
        sticks = [h for h in part.hitpoints if h.kind in STICK_KINDS]
        if not sticks:
            return None
        if part.role == "hihat":
            return self._hihat(part, sticks, snd, note)
        hp = self._pick(sticks, snd.art)
        if hp.name != snd.art and snd.art in ("rim", "bell") and not note:
            note = f"{snd.name} played on {part.id}/{hp.name}"
        return Target(f"{part.id}/{hp.name}", None, note)

    @staticmethod
    def _pick(sticks: list, art: str):
        by_name = {h.name: h for h in sticks}
        if art in by_name:
            return by_name[art]
        if art in ("rim", "xstick"):
            shoulder = [h for h in sticks if h.kind == "shoulder"]
            if shoulder:
                return shoulder[0]
        return next((h for h in sticks if h.kind == "tip"), sticks[0])

    def _hihat(self, part, sticks: list, snd: Sound, note: str) -> Target:
        """Open sounds go to the edge (an edge rings open by itself), closed ones to the
        bow; a TD-11 edge note that is closed, or a half-open one, keeps its state tag."""
        names = {h.name: h for h in sticks}
        bow = names.get("bow") or next((h for h in sticks if h.kind == "tip"), sticks[0])
        edge = names.get("edge") or names.get("open")
        state = snd.hihat or "closed"
        if snd.exact:  # the place as written: a tag only where it is not the place's own
            hp, own = (edge, "open") if snd.art == "edge" and edge is not None else (
                bow, "closed")
            return Target(f"{part.id}/{hp.name}", None if state == own else state, note)
        if snd.art == "edge" and edge is not None:
            tag = {"open": None}.get(state, state)
            return Target(f"{part.id}/{edge.name}", tag, note)
        if state == "closed":
            return Target(f"{part.id}/{bow.name}", None, note)
        if edge is not None:
            return Target(f"{part.id}/{edge.name}", None if state == "open" else state, note)
        return Target(f"{part.id}/{bow.name}", state, note)

    # --- export --------------------------------------------------------------------------
    def hihat_place(self, hid: str) -> str | None:
        """"bow" or "edge" for a hi-hat stick hitpoint (the place ``pitch`` cannot say)."""
        part_id, _, name = hid.partition("/")
        part = next((p for p in self.parts.get("hihat", []) if p.id == part_id), None)
        hp = part.hitpoint(name) if part is not None else None
        if hp is None or hp.kind not in STICK_KINDS:
            return None
        return "edge" if name in ("edge", "open") else "bow"

    def pitch(self, hid: str, hihat: str | None = None) -> int | None:
        """The GM note of a hitpoint (with a hi-hat state), or None for an unknown role."""
        part_id, _, name = hid.partition("/")
        part = next((p for ps in self.parts.values() for p in ps if p.id == part_id), None)
        if part is None:
            return None
        hp = part.hitpoint(name)
        role = part.role
        if role == "kick":
            return 36
        if role == "snare":
            return 37 if hp is not None and hp.kind == "shoulder" or name == "rim" else 38
        if role in CATALOG_ROLES["tom"]:
            return GM_TOMS[self.tom_slot[part.id]]
        if role == "hihat":
            if hp is not None and hp.kind in FOOT_KINDS:
                return 44
            own = "open" if name in ("edge", "open") else "closed"
            return 42 if (hihat or own) == "closed" else 46
        if role == "ride":
            if name == "bell":
                return 53
            return 59 if self.parts["ride"].index(part) else 51
        if role == "crash":
            return 57 if self.parts["crash"].index(part) else 49
        return {"splash": 55, "china": 52, "cowbell": 56}.get(role)
