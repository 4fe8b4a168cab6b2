"""Hydrogen drumkits (``drumkit.xml``) -> our kits.

    from drumtutor.core.formats import h2kit
    imp = h2kit.read("GMRockKit")          # a name, a kit folder or its drumkit.xml
    save_kit(imp.kit, "rock.toml")         # copies the samples into rock-sounds/
    imp.close()                            # removes converted AIFF samples

Each instrument becomes the hitpoint of the part whose role it plays (from its name:
``h2common.role_of``); the parts stand where the default kit (a standard right-handed
5-piece) has them, and a second crash, a splash or a china are added with the catalog's
operations (``drumtutor.core.kit.ops.add_part``) on the kick's cymbal arms, a cowbell on a clamp on
a cymbal stand where it fits (``add_cowbell``). Parts and stick hitpoints that no instrument plays are removed. Toms beyond the
default kit's three, and hand drums a stick can play (``h2common.hand_drum_of``: djembes,
duns, congas ... ranked by pitch among the toms; their bells on the cowbell), are added
where they fit beside the others (``add_tom``: the kit editor's placement), the
approximation said in one line. An instrument's
layers become its dynamic levels (Hydrogen's velocity 0..1 times 128). Its volume x gain
becomes the hitpoint's force.

Mute groups: our model chokes only inside a hi-hat (its open sounds are choked by its
closed strokes and pedal, see ``drumtutor.core.audio.mixer``); a Hydrogen mute group that holds only
hi-hat instruments is exactly that; any other is reported as not kept.
"""
from __future__ import annotations

import copy
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from drumtutor.core.base import confine, limits
from drumtutor.core.formats.h2common import (
    H2Instrument,
    HydrogenError,
    hand_drum_of,
    instruments,
    parse_xml,
    role_of,
    text,
    tom_rank,
)
from drumtutor.core.kit.catalog import STICK_KINDS
from drumtutor.core.kit.model import DynamicLevel, Kit

SEARCH_DIRS = ("~/.hydrogen/data/drumkits", "~/.local/share/hydrogen/data/drumkits",
               "/usr/share/hydrogen/data/drumkits", "/usr/local/share/hydrogen/data/drumkits")
# Role and articulation -> hitpoint of the default kit (rack toms and the floor tom apart).
SLOTS = {("kick", "pedal"): "kick/pedal", ("snare", "head"): "snare/head",
         ("snare", "rim"): "snare/rim", ("hihat", "closed"): "hihat/bow",
         ("hihat", "open"): "hihat/edge", ("hihat", "pedal"): "hihat/pedal",
         ("ride", "bow"): "ride/bow", ("ride", "bell"): "ride/bell"}
RACK_TOMS = ("tom1/head", "tom2/head")
FLOOR_TOM = "floortom1/head"
EXTRA_CYMBALS = ("crash", "splash", "china")  # on the kick's two cymbal arms


def search_dirs() -> list[Path]:
    extra = os.environ.get("DRUMTUTOR_HYDROGEN_KITS")
    dirs = [Path(extra)] if extra else []
    return dirs + [Path(d).expanduser() for d in SEARCH_DIRS]


def installed_kits() -> dict[str, Path]:
    """Hydrogen kits on this machine: name -> drumkit.xml (the user's own first)."""
    out: dict[str, Path] = {}
    for d in search_dirs():
        if d.is_dir():
            for xml in sorted(d.glob("*/drumkit.xml")):
                out.setdefault(xml.parent.name, xml)
    return out


def kit_xml(p: Path) -> Path | None:
    """The drumkit.xml of ``p`` when ``p`` is a Hydrogen kit: a folder holding a regular
    ``drumkit.xml``, or that file itself. Any other file is not a kit, whatever it holds:
    taking a named file's folder as the kit's let a song make ``~`` a kit."""
    xml = p if p.name == "drumkit.xml" else p / "drumkit.xml"
    try:
        if xml.is_file():
            return xml
    except OSError:
        pass
    return None


def locate(spec: str | Path) -> Path:
    """A kit name, a kit folder or a drumkit.xml -> the drumkit.xml."""
    xml = kit_xml(Path(spec).expanduser())
    if xml is not None:
        return xml
    kits = installed_kits()
    if str(spec) in kits:
        return kits[str(spec)]
    names = ", ".join(kits) or "none installed"
    raise HydrogenError(f"no Hydrogen drumkit {str(spec)!r} (a folder holding drumkit.xml, or "
                        f"an installed kit's name: {names})")


def locate_for_song(spec: str, song: Path, where: str = "<drumkit>") -> Path:
    """The drumkit.xml of the kit a song names in ``<drumkit>``: an installed kit's name,
    or a path (``~`` expanded, relative to the song's folder) to a kit folder that lies in
    the song's folder tree or in Hydrogen's kit folders, like any other reference a file
    makes (``confine``). Anything else is refused, naming the song and the place."""
    installed = installed_kits()
    if "/" not in spec and "\\" not in spec and not spec.startswith("~"):
        if spec in installed:
            return installed[spec]
        names = ", ".join(installed) or "none installed"
        raise HydrogenError(f"no installed Hydrogen drumkit {spec!r} (installed: {names}): "
                            "give one of ours with --kit", song, where)
    p = Path(spec).expanduser()
    if not p.is_absolute():
        p = song.parent / p
    xml = kit_xml(p)
    if xml is None:
        raise HydrogenError(f"{spec!r} is not a Hydrogen drumkit (a folder holding drumkit.xml, "
                            "or an installed kit's name): nothing imported", song, where)
    roots = [confine.song_root(song), *search_dirs()]
    if not any(confine.inside(xml.parent, r) for r in roots):
        real = os.path.realpath(xml.parent)
        raise HydrogenError(f"the drumkit {real} lies outside the song's folder tree "
                            f"({roots[0]}) and Hydrogen's kit folders: nothing imported",
                            song, where)
    return xml


def is_hydrogen_kit(spec: str | Path) -> bool:
    p = Path(spec).expanduser()
    if p.name == "drumkit.xml" or (p.is_dir() and (p / "drumkit.xml").is_file()):
        return True
    return p.suffix == "" and not p.exists() and str(spec) in installed_kits()


@dataclass
class KitImport:
    kit: Kit
    source: Path
    lines: list[str] = field(default_factory=list)
    # Hydrogen instrument id -> our hitpoint (and the hi-hat state its sound means)
    hitpoints: dict[str, tuple[str, str | None]] = field(default_factory=dict)
    names: dict[str, str] = field(default_factory=dict)  # instrument id -> its name
    approximated: list[str] = field(default_factory=list)  # "instrument -> part"
    _tmp: tempfile.TemporaryDirectory | None = None

    def close(self) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None


def levels_of(ins: H2Instrument, folder: Path, imp: KitImport) -> list[DynamicLevel]:
    """Layers -> contiguous velocity ranges 1..128 (sorted by their lower bound)."""
    out: list[DynamicLevel] = []
    layers = sorted(ins.layers, key=lambda ly: (ly.vmin, ly.vmax))
    for ly in layers:
        # A drumkit's samples lie in its folder (docs/decisions/0011): a name with '..',
        # an absolute one, a link leading out (links resolved) or anything but a regular
        # file is not read, nor later copied.
        try:
            src = confine.sound_file(folder, ly.filename)
        except confine.Outside:
            imp.lines.append(f"{ins.name}: sample {ly.filename!r} lies outside the drumkit's "
                             "folder: layer left out")
            continue
        if src is None:
            imp.lines.append(f"{ins.name}: sample {ly.filename!r} not found: layer left out")
            continue
        if src.suffix.lower() in (".aif", ".aiff", ".aifc"):
            # by its size before it is read: a sparse 1 GiB .aif was read whole (1-2 GB)
            if src.stat().st_size > limits.MAX_SOUND_BYTES:
                imp.lines.append(f"{ins.name}: sample {ly.filename!r} is larger than "
                                 f"{limits.MAX_SOUND_BYTES // limits.MiB} MiB: layer left out")
                continue
            src = _converted(src, imp)
            if src is None:
                imp.lines.append(f"{ins.name}: sample {ly.filename!r} is an AIFF we cannot "
                                 "read: layer left out")
                continue
        lo = out[-1].vmax + 1 if out else 1
        hi = max(lo, min(128, round(ly.vmax * 128)))
        if out and (lo > 128 or round(ly.vmax * 128) < lo):
            # Hydrogen may pick among layers sharing one range; a level is one range here
            imp.lines.append(f"{ins.name}: layer {ly.filename!r} shares its velocities with "
                             f"{Path(out[-1].sound).name!r}: left out")
            continue
        out.append(DynamicLevel(str(src.resolve()), lo, hi))
        # the user asked for this import: saving copies these files into the kit's folder
        imp.kit.accepted_outside = imp.kit.accepted_outside | {out[-1].sound}
    if out:
        out[-1].vmax = 128  # the loudest level takes every velocity above it
    return out


def _converted(src: Path, imp: KitImport) -> Path | None:
    from drumtutor.core.formats.aiff import AiffError, to_wav

    if imp._tmp is None:
        imp._tmp = tempfile.TemporaryDirectory(prefix="drumtutor-h2kit-")
    dst = Path(imp._tmp.name) / (src.stem + ".wav")
    try:
        dst.write_bytes(to_wav(src.read_bytes()))
    except (AiffError, OSError):
        return None
    return dst


def read(spec: str | Path) -> KitImport:
    xml = locate(spec)
    root = parse_xml(xml)
    if root.tag != "drumkit_info":
        raise HydrogenError(f"not a Hydrogen drumkit (root element <{root.tag}>)", xml)
    return from_root(root, xml, xml.parent, text(root, "name") or xml.parent.name)


def from_root(root, xml: Path, folder: Path, name: str) -> KitImport:
    """A kit from the instruments under ``root`` (a drumkit's, or a song's own copy of
    its kit's), their samples in ``folder``."""
    from drumtutor.core.base.paths import DEFAULT_KIT
    from drumtutor.core.kit import ops
    from drumtutor.core.kit.files import load_kit

    kit = copy.deepcopy(load_kit(DEFAULT_KIT))
    kit.path = None
    kit.name = name
    who = ", ".join(x for x in (text(root, "author"), text(root, "license")
                                or text(root, "licence")) if x)
    kit.info = f"Imported from Hydrogen's drumkit {name}" + (f" ({who})" if who else "")
    imp = KitImport(kit, xml)
    inst = [i for i in instruments(root, xml) if i.layers]
    for i in instruments(root, xml):
        imp.names[i.id] = i.name
    taken: dict[str, str] = {}  # our hitpoint -> the instrument name playing it
    placed: list[tuple[H2Instrument, str, str | None]] = []
    toms, extras, unplaced = [], [], []
    hand: list[tuple[H2Instrument, float]] = []  # hand drums played as toms
    for ins in inst:
        role, art = role_of(ins.name)
        if role is None and isinstance(hand_drum_of(ins.name), float):
            hand.append((ins, hand_drum_of(ins.name)))
        elif role is None and hand_drum_of(ins.name) == "bell":
            extras.append((ins, "cowbell"))
            imp.approximated.append(f"{ins.name} -> a cowbell")
        elif role is None:
            unplaced.append(f"{ins.name} (no drum-kit part)")
        elif role == "tom":
            toms.append(ins)
        elif role in EXTRA_CYMBALS and not (role == "crash" and "crash1/edge" not in taken):
            extras.append((ins, role))
        elif role == "crash":
            taken["crash1/edge"] = ins.name
            placed.append((ins, "crash1/edge", None))
        elif role == "cowbell":
            extras.append((ins, role))
        elif role == "hihat" and art == "half":
            # No hitpoint of its own: its notes are half-open strokes of the open sound.
            hid = "hihat/edge"
            imp.hitpoints[ins.id] = (hid, "half")
            imp.lines.append(f"{ins.name}: half-open strokes on hihat/edge (the open sound, "
                             "shortened); its own samples are not used")
        else:
            hid = SLOTS[(role, art)]
            if hid in taken:
                imp.hitpoints.setdefault(ins.id, (hid, None))
                unplaced.append(f"{ins.name} (its notes play {hid}, which {taken[hid]} sounds)")
                continue
            taken[hid] = ins.name
            placed.append((ins, hid, None))
    # Toms: highest first onto tom1, tom2; those named floor (or the lowest of three or
    # more) onto floor toms; hand drums after the kit's own toms, by how high they sound.
    # Toms beyond the default kit's are added where they fit (``add_tom``).
    rank = {i.id: tom_rank(i.name) for i in toms} | {i.id: r for i, r in hand}
    toms.sort(key=lambda i: rank[i.id])
    floor = [t for t in toms if rank[t.id] >= 3.0]
    hand.sort(key=lambda x: x[1])
    drums = toms + [i for i, _ in hand]
    if not floor and len(drums) >= 3:
        low = max(drums, key=lambda i: (rank[i.id], drums.index(i)))
        floor = [low]
    racks = [t for t in drums if t not in floor]
    extra_toms: list[tuple[H2Instrument, str]] = []
    for ins, hid in [*zip(racks, RACK_TOMS), *zip(floor, (FLOOR_TOM,))]:
        taken[hid] = ins.name
        placed.append((ins, hid, None))
    extra_toms += [(i, "rack-tom") for i in racks[len(RACK_TOMS):]]
    extra_toms += [(i, "floor-tom") for i in floor[1:]]
    for ins, _ in hand:
        where = next((h for i, h, _ in placed if i is ins), None)
        imp.approximated.append(f"{ins.name} -> " + (where.split("/")[0] if where
                                                    else "an added tom"))
    # Extra cymbals and the cowbell, added with the catalog's operations.
    arms = 0
    bell = None
    for ins, role in extras:
        try:
            if role == "cowbell" and bell is not None:
                imp.hitpoints[ins.id] = (bell, None)
                unplaced.append(f"{ins.name} (a second cowbell: its notes play {bell})")
                continue
            if role == "cowbell":
                part = add_cowbell(kit)
            else:
                if arms >= 2:
                    raise ops.KitEditError("both cymbal arms are taken")
                arm = ops.add_part(kit, "kick", "cymbal-arm")
                arms += 1
                part = ops.add_part(kit, arm.id, role)
        except ops.KitEditError as exc:
            unplaced.append(f"{ins.name} ({exc})")
            continue
        sticks = [h for h in part.hitpoints if h.kind in STICK_KINDS]
        placed.append((ins, f"{part.id}/{sticks[0].name}", None))
        if role == "cowbell":
            bell = placed[-1][1]
    # Levels from the layers; every other level of the default kit goes.
    for ref in list(kit.hitpoints()):
        ref.hitpoint.levels = []
    for ins, hid, state in placed:
        _, hp = ops.get_hitpoint(kit, hid)
        hp.levels = levels_of(ins, folder, imp)
        hp.force = max(0.0, min(400.0, round(100.0 * ins.volume * ins.gain, 1)))
        imp.hitpoints[ins.id] = (hid, state)
    _prune(kit)
    # More toms than the default kit holds: each where it fits beside the others (the
    # kit editor's placement), after the unplayed parts are gone and left their room.
    for ins, kind in extra_toms:
        hid = add_tom(kit, kind)
        if hid is None:
            fallback = RACK_TOMS[-1] if kind == "rack-tom" else FLOOR_TOM
            if fallback not in {r.id for r in kit.hitpoints()}:
                fallback = next((r.id for r in kit.hitpoints()
                                 if r.part.role in ("rack-tom", "floor-tom")), None)
            if fallback is not None:
                imp.hitpoints[ins.id] = (fallback, None)
            unplaced.append(f"{ins.name} (a tom more than there is room for"
                            + (f": its notes play {fallback})" if fallback else ")"))
            continue
        _, hp = ops.get_hitpoint(kit, hid)
        hp.levels = levels_of(ins, folder, imp)
        hp.force = max(0.0, min(400.0, round(100.0 * ins.volume * ins.gain, 1)))
        imp.hitpoints[ins.id] = (hid, None)
        imp.approximated[:] = [a.replace(f"{ins.name} -> an added tom",
                                         f"{ins.name} -> {hid.split('/')[0]}")
                               for a in imp.approximated]
    if not any(r.hitpoint.levels for r in kit.hitpoints()):
        imp.close()
        raise HydrogenError("no instrument of this kit is a drum-kit part (kick, snare, "
                            "toms, hi-hat, cymbals, cowbell)", xml)
    live = {r.id for r in kit.hitpoints()}
    imp.hitpoints = {k: v for k, v in imp.hitpoints.items() if v[0] in live}
    groups: dict[int, list[str]] = {}
    for ins in inst:
        if ins.mute_group >= 0:
            groups.setdefault(ins.mute_group, []).append(ins.id)
    for g, ids in sorted(groups.items()):
        parts = {imp.hitpoints.get(i, ("?/",))[0].split("/")[0] for i in ids}
        if parts == {"hihat"}:
            imp.lines.append(f"mute group {g}: the hi-hat's own choke")
        else:
            imp.lines.append(f"mute group {g} ({', '.join(imp.names[i] for i in ids)}): not "
                             "kept (chokes exist only inside a hi-hat)")
    if imp.approximated:
        imp.lines.append("approximated: hand percussion played with sticks on drum-kit parts "
                         f"({', '.join(imp.approximated)})")
    for u in unplaced:
        imp.lines.append(f"not imported: {u}")
    return imp


# Where an added tom may go, in order: a rack tom in a snare-basket stand of its own or on
# a clamp on a cymbal stand's tube; a floor tom on legs of its own.
TOM_CARRIERS = {"rack-tom": (("root", "snare-stand"), ("cymbal-stand", "tom-clamp"),
                             ("cymbal-boom-stand", "tom-clamp")),
                "floor-tom": (("root", "floortom-legs"),)}


def add_cowbell(kit: Kit):
    """A cowbell where the drummer reaches it: on a clamp on a cymbal stand's tube where it
    fits (the kit editor's placement), else on the kick's mount as the catalog has it."""
    from drumtutor.core.kit import ops

    for parent in [p for p in kit.parts() if p.type in ("cymbal-stand", "cymbal-boom-stand")]:
        if "cowbell-mount" not in ops.allowed_children(kit, parent.id):
            continue
        mount = ops.add_part(kit, parent.id, "cowbell-mount", place=True)
        try:
            return ops.add_part(kit, mount.id, "cowbell", place=True)
        except ops.KitEditError:
            ops.remove_part(kit, mount.id)
    mount = ops.add_part(kit, "kick", "cowbell-mount")
    return ops.add_part(kit, mount.id, "cowbell")


def add_tom(kit: Kit, kind: str) -> str | None:
    """Adds a tom of ``kind`` where it fits beside the others (``drumtutor.core.kit.placement``
    through ``ops.add_part(place=True)``); returns its head hitpoint, or None when no
    carrier has room."""
    from drumtutor.core.kit import ops

    for parent_type, carrier in TOM_CARRIERS[kind]:
        parents = [kit.root] if parent_type == "root" else [
            p for p in kit.parts() if p.type == parent_type]
        for parent in parents:
            if carrier not in ops.allowed_children(kit, parent.id):
                continue
            holder = ops.add_part(kit, parent.id, carrier, place=True)
            try:
                tom = ops.add_part(kit, holder.id, kind, place=True)
            except ops.KitEditError:
                ops.remove_part(kit, holder.id)
                continue
            head = next(h for h in tom.hitpoints if h.kind in STICK_KINDS)
            return f"{tom.id}/{head.name}"
    return None


def _prune(kit: Kit) -> None:
    """Remove stick hitpoints without sound, then parts with no sound and nothing kept
    under them (a stand goes with its drum). A kept part's pedal stays: it is where a
    foot rests."""
    from drumtutor.core.kit import ops

    for ref in list(kit.hitpoints()):
        if not ref.hitpoint.levels and ref.hitpoint.kind in STICK_KINDS:
            ops.remove_hitpoint(kit, ref.id)

    def keep(part) -> bool:
        kept = [c for c in list(part.children) if keep(c)]
        for c in list(part.children):
            if c not in kept:
                ops.remove_part(kit, c.id)
        return bool(kept) or any(h.levels for h in part.hitpoints)

    for top in list(kit.root.children):
        if not keep(top):
            ops.remove_part(kit, top.id)


def save(imp: KitImport, path: str | Path) -> list[str]:
    """Save the imported kit (samples copied into its sounds folder)."""
    from drumtutor.core.kit.files import save_kit

    return save_kit(imp.kit, path)
