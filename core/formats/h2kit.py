"""Hydrogen drumkits (``drumkit.xml``) -> our kits.

    from core.formats import h2kit
    imp = h2kit.read("GMRockKit")          # a name, a kit folder or its drumkit.xml
    save_kit(imp.kit, "rock.toml")         # copies the samples into rock-sounds/
    imp.close()                            # removes converted AIFF samples

Each instrument becomes the hitpoint of the part whose role it plays (from its name:
``h2common.role_of``); the parts stand where the default kit (a standard right-handed
5-piece) has them, and a second crash, a splash, a china or a cowbell are added with the
catalog's operations (``core.kit.ops.add_part``) on the kick's cymbal arms and cowbell
mount. Parts and stick hitpoints that no instrument plays are removed. An instrument's
layers become its dynamic levels (Hydrogen's velocity 0..1 times 128). Its volume x gain
becomes the hitpoint's force.

Mute groups: our model chokes only inside a hi-hat (its open sounds are choked by its
closed strokes and pedal, see ``core.audio.mixer``); a Hydrogen mute group that holds only
hi-hat instruments is exactly that; any other is reported as not kept.
"""
from __future__ import annotations

import copy
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from core import confine
from core.formats.h2common import (
    H2Instrument,
    HydrogenError,
    instruments,
    parse_xml,
    role_of,
    text,
    tom_rank,
)
from core.kit.catalog import STICK_KINDS
from core.kit.model import DynamicLevel, Kit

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


def locate(spec: str | Path) -> Path:
    """A kit name, a kit folder or a drumkit.xml -> the drumkit.xml."""
    p = Path(spec).expanduser()
    if p.is_file():
        return p
    if p.is_dir() and (p / "drumkit.xml").is_file():
        return p / "drumkit.xml"
    kits = installed_kits()
    if str(spec) in kits:
        return kits[str(spec)]
    names = ", ".join(kits) or "none installed"
    raise HydrogenError(f"no Hydrogen drumkit {str(spec)!r} (installed: {names})")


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
        src = folder / ly.filename
        # A drumkit's samples lie in its folder (docs/decisions/0011): a name with '..',
        # an absolute one or a link leading out is not read, nor later copied.
        if confine.name_problem(ly.filename) or not confine.inside(src, folder):
            imp.lines.append(f"{ins.name}: sample {ly.filename!r} lies outside the drumkit's "
                             "folder: layer left out")
            continue
        if not src.is_file():
            imp.lines.append(f"{ins.name}: sample {ly.filename!r} not found: layer left out")
            continue
        if src.suffix.lower() in (".aif", ".aiff", ".aifc"):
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
    from core.formats.aiff import AiffError, to_wav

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
    from core.kit import ops
    from core.kit.files import load_kit
    from core.paths import DEFAULT_KIT

    kit = copy.deepcopy(load_kit(DEFAULT_KIT))
    kit.path = None
    kit.name = name
    who = ", ".join(x for x in (text(root, "author"), text(root, "license")
                                or text(root, "licence")) if x)
    kit.info = f"Imported from Hydrogen's drumkit {name}" + (f" ({who})" if who else "")
    imp = KitImport(kit, xml)
    inst = [i for i in instruments(root) if i.layers]
    for i in instruments(root):
        imp.names[i.id] = i.name
    taken: dict[str, str] = {}  # our hitpoint -> the instrument name playing it
    placed: list[tuple[H2Instrument, str, str | None]] = []
    toms, extras, unplaced = [], [], []
    for ins in inst:
        role, art = role_of(ins.name)
        if role is None:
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
    # Toms: highest first onto tom1, tom2; one named floor (or the lowest of three or
    # more) onto the floor tom.
    toms.sort(key=lambda i: tom_rank(i.name))
    floor = [t for t in toms if tom_rank(t.name) >= 3.0][:1]
    if not floor and len(toms) >= 3:
        floor = [toms[-1]]
    racks = [t for t in toms if t not in floor]
    for ins, hid in [*zip(racks, RACK_TOMS), *zip(floor, (FLOOR_TOM,))]:
        taken[hid] = ins.name
        placed.append((ins, hid, None))
    for ins in racks[len(RACK_TOMS):]:
        imp.hitpoints[ins.id] = (RACK_TOMS[-1], None)
        unplaced.append(f"{ins.name} (a tom more than the kit holds: its notes play "
                        f"{RACK_TOMS[-1]})")
    # Extra cymbals and the cowbell, added with the catalog's operations.
    arms = 0
    for ins, role in extras:
        try:
            if role == "cowbell":
                mount = ops.add_part(kit, "kick", "cowbell-mount")
                part = ops.add_part(kit, mount.id, "cowbell")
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
    # Levels from the layers; every other level of the default kit goes.
    for ref in list(kit.hitpoints()):
        ref.hitpoint.levels = []
    for ins, hid, state in placed:
        _, hp = ops.get_hitpoint(kit, hid)
        hp.levels = levels_of(ins, folder, imp)
        hp.force = max(0.0, min(400.0, round(100.0 * ins.volume * ins.gain, 1)))
        imp.hitpoints[ins.id] = (hid, state)
    _prune(kit)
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
    for u in unplaced:
        imp.lines.append(f"not imported: {u}")
    return imp


def _prune(kit: Kit) -> None:
    """Remove stick hitpoints without sound, then parts with no sound and nothing kept
    under them (a stand goes with its drum). A kept part's pedal stays: it is where a
    foot rests."""
    from core.kit import ops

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
    from core.kit.files import save_kit

    return save_kit(imp.kit, path)
