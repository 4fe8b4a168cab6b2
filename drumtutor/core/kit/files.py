"""Kit files: ``NAME.toml`` plus the ``NAME-sounds/`` folder beside it.

Loading checks everything (every key known, every value typed and in range, every catalog
rule) and reports each problem as ``FILE: where: message``. Saving is atomic and copies the
sounds the kit uses into its sounds folder, so a kit folder is self-contained.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

from drumtutor.core.base import confine, limits
from drumtutor.core.base.atomic import (
    AtomicFile,
    SaveError,
    check_writable,
    clean_stale_temps,
    fsync_dir,
    staging_dir,
)
from drumtutor.core.base.errors import DrumtutorError, FileProblems, KitError, Problems
from drumtutor.core.base.tomlio import Reader, key_path, load_toml, value
from drumtutor.core.kit import ops
from drumtutor.core.kit.catalog import AXES, HITPOINT_KINDS
from drumtutor.core.kit.model import ROOT_ID, DynamicLevel, Hitpoint, Kit, sounds_dir_for

FORMAT_VERSION = 1


class KitFileError(FileProblems, KitError):
    """A kit file with problems; ``problems`` holds every one."""

    @property
    def outside(self) -> list[OutsidePath]:
        """The problems that are paths leading outside where they may lie."""
        return [p for p in self.problems if isinstance(p, OutsidePath)]

    @property
    def only_outside(self) -> bool:
        """Every problem is an outside path: accepting them would load the kit."""
        return bool(self.problems) and len(self.outside) == len(self.problems)


class OutsidePath(KitError):
    """A path in a kit that leads outside the kit's sounds folder; ``path`` is its target."""

    def __init__(self, message: str, file=None, where=None, path: Path | None = None,
                 sound: str = ""):
        super().__init__(message, file, where)
        self.path = path
        self.sound = sound


@dataclass
class KitLoad:
    kit: Kit
    warnings: list[DrumtutorError] = field(default_factory=list)


def load_kit(path: str | Path, accept_outside: bool = False) -> Kit:
    return load_kit_report(path, accept_outside).kit


def load_kit_report(path: str | Path, accept_outside: bool = False) -> KitLoad:
    """Loads and validates a kit; raises ``KitFileError`` listing every problem.
    Missing sound files are warnings: the kit still loads. A sound outside the kit's sounds
    folder (absolute, ``..``, a link leading out, not a regular file) is a problem
    (``OutsidePath``), unless ``accept_outside`` (the user accepted the paths shown)."""
    path = Path(path)
    bad_name = confine.name_problem(str(path))
    if bad_name:
        raise KitFileError([KitError(bad_name, path)])
    try:
        data = load_toml(path, KitError)
    except KitError as exc:
        raise KitFileError([exc]) from None
    problems = Problems(str(path))
    kit = parse_kit(data, problems)
    if problems:
        raise KitFileError(problems.items)
    kit.path = path.resolve()
    outside: list[OutsidePath] = []
    accepted: set[str] = set()
    folder_problem = _sounds_folder_problem(kit)
    real_dir = os.path.realpath(kit.sounds_dir)
    for ref in kit.hitpoints():
        for i, lv in enumerate(ref.hitpoint.levels):
            where = f"{ref.id}: levels[{i}].sound"
            try:
                if folder_problem:
                    raise confine.Outside(folder_problem, Path(kit.sounds_dir).resolve())
                found = confine.sound_file(kit.sounds_dir, lv.sound, real_dir)
            except confine.Outside as exc:
                target = exc.path
                if accept_outside and target is not None and _readable_file(target):
                    accepted.add(lv.sound)
                    problems.warn(where, f"{exc.message} (accepted)")
                else:
                    outside.append(OutsidePath(exc.message, str(path), where, target, lv.sound))
                continue
            if found is None:
                problems.warn(where, f"sound file {lv.sound!r} not found in {kit.sounds_dir}")
    if outside:
        raise KitFileError(outside)
    kit.accepted_outside = frozenset(accepted)
    return KitLoad(kit, problems.warnings)


def _sounds_folder_problem(kit: Kit) -> str | None:
    """The sounds folder itself may be a link, as long as it stays in the kit's folder."""
    d = Path(kit.sounds_dir)
    if d.is_symlink() and not confine.inside(d, d.parent):
        return f"the sounds folder {d.name} is a link leading out of the kit's folder"
    return None


def _readable_file(p: Path) -> bool:
    try:
        return p.is_file()
    except OSError:
        return False


def parse_kit(data: dict, problems: Problems) -> Kit:
    r = Reader(problems, KitError)
    r.keys(data, "", {"format_version", "name"}, {"version", "info", "throne", "parts"})
    fv = r.get(data, "format_version", "", int)
    if fv is not None and fv != FORMAT_VERSION:
        r.error("format_version", f"unsupported version {fv} (this program reads {FORMAT_VERSION})")
    kit = Kit(
        name=r.get(data, "name", "", str, "untitled"),
        version=str(r.get(data, "version", "", (str, int, float), "1")),
        info=r.get(data, "info", "", str, ""),
    )
    throne = r.get(data, "throne", "", dict, {})
    if throne:
        r.keys(throne, "throne", set(), {"position", "height"})
        pos = r.vector(throne, "position", "throne", default=(0.0, 0.0, 0.0))
        if pos[1] != 0.0:
            r.error("throne.position", "the throne stands on the floor: its y must be 0")
        kit.throne_position = pos
        kit.throne_height = r.number(throne, "height", "throne", 0.35, 0.85, 0.55)
    parts = r.get(data, "parts", "", list, [])
    if len(parts) > limits.MAX_PARTS:
        r.error("parts", f"too many parts: {len(parts)} (at most {limits.MAX_PARTS})")
        return kit
    for i, pt in enumerate(parts):
        where = key_path("parts", i)
        if not isinstance(pt, dict):
            r.error(where, "must be a table")
            continue
        _parse_part(kit, pt, where, r)
    return kit


def _parse_part(kit: Kit, pt: dict, where: str, r: Reader) -> None:
    r.keys(pt, where, {"id", "type", "parent"},
           {"size", "position", "rotation", "priority", "mount", "hitpoints"})
    pid = r.get(pt, "id", where, str)
    type_name = r.get(pt, "type", where, str)
    parent_id = r.get(pt, "parent", where, str)
    if pid is None or type_name is None or parent_id is None:
        return
    if type_name not in kit.catalog.types:
        r.error(key_path(where, "type"), f"unknown part type {type_name!r}")
        return
    parent = kit.find(parent_id)
    if parent is None:
        r.error(key_path(where, "parent"),
                f"no part {parent_id!r} before this one (parents come before their children)")
        return
    try:
        ops.check_new_id(kit, pid)
    except ops.KitEditError as exc:
        r.error(key_path(where, "id"), exc.message)
        return
    try:
        part = ops.add_part(kit, parent_id, type_name, pid)
    except ops.KitEditError as exc:
        r.error(key_path(where, "type"), exc.message)
        return
    spec = part.spec
    if "size" in pt:
        size = r.vector(pt, "size", where, n=2)
        if size is not None:
            if not spec.sizes:
                r.error(key_path(where, "size"), f"a {spec.label} has no size")
            elif size not in spec.sizes:
                offered = ", ".join(f"[{a:g}, {b:g}]" for a, b in spec.sizes)
                r.error(key_path(where, "size"), f"a {spec.label} comes in {offered}")
            else:
                part.size = size
    pos = r.vector(pt, "position", where, default=(0.0, 0.0, 0.0))
    for axis, v in zip(AXES, pos):
        rng = spec.move.get(axis)
        if rng is None:
            if abs(v) > 1e-9:
                r.error(key_path(where, "position"), f"a {spec.label} cannot move along {axis}")
        elif not rng[0] - 1e-9 <= v <= rng[1] + 1e-9:
            r.error(key_path(where, "position"),
                    f"{axis} = {v:g} m is outside {rng[0]:g}..{rng[1]:g} for a {spec.label}")
    part.position = pos
    if "rotation" in pt:
        rot = r.vector(pt, "rotation", where)
        if rot is not None:
            rad = tuple(math.radians(a) for a in rot)
            for axis, v, deg in zip(AXES, rad, rot):
                rng = spec.rotate.get(axis)
                if rng is None:
                    if abs(v) > 1e-9:
                        r.error(key_path(where, "rotation"),
                                f"a {spec.label} cannot rotate about {axis}")
                elif not rng[0] - 1e-9 <= v <= rng[1] + 1e-9:
                    r.error(key_path(where, "rotation"),
                            f"{axis} = {deg:g}° is outside {math.degrees(rng[0]):g}.."
                            f"{math.degrees(rng[1]):g}° for a {spec.label}")
            part.rotation = rad
    part.priority = r.number(pt, "priority", where, -3, 3, spec.priority, integer=True)
    parent = kit.parent_of(part)
    rule = parent.spec.children[type_name]
    mount = r.number(pt, "mount", where, 0, len(rule.mounts) - 1, part.mount, integer=True)
    if mount != part.mount and any(
        c is not part and c.type == type_name and c.mount == mount for c in parent.children
    ):
        r.error(key_path(where, "mount"), f"mount {mount} of {parent.id} is already taken")
    part.mount = mount
    if "hitpoints" in pt:
        hps = r.get(pt, "hitpoints", where, list, [])
        part.hitpoints = []
        if len(hps) > limits.MAX_HITPOINTS_PER_PART:
            r.error(key_path(where, "hitpoints"), f"too many hitpoints: {len(hps)} (at most "
                    f"{limits.MAX_HITPOINTS_PER_PART} on one part)")
            return
        total = sum(len(p.hitpoints) for p in kit.parts()) + len(hps)
        if total > limits.MAX_HITPOINTS:
            r.error(key_path(where, "hitpoints"),
                    f"too many hitpoints in the kit (at most {limits.MAX_HITPOINTS})")
            return
        for j, h in enumerate(hps):
            hw = key_path(key_path(where, "hitpoints"), j)
            hp = _parse_hitpoint(h, hw, r)
            if hp is None:
                continue
            if part.hitpoint(hp.name) is not None:
                r.error(key_path(hw, "name"), f"duplicate hitpoint {hp.name!r} on {part.id}")
                continue
            part.hitpoints.append(hp)


def _parse_hitpoint(h, where: str, r: Reader) -> Hitpoint | None:
    if not isinstance(h, dict):
        r.error(where, "must be a table")
        return None
    r.keys(h, where, {"name", "kind"}, {"position", "force", "anchor", "levels"})
    name = r.get(h, "name", where, str)
    kind = r.get(h, "kind", where, str)
    if name is None or kind is None:
        return None
    if not ops.ID_RE.match(name):
        r.error(key_path(where, "name"), f"invalid hitpoint name {name!r}")
        return None
    if kind not in HITPOINT_KINDS:
        r.error(key_path(where, "kind"), f"must be one of {', '.join(HITPOINT_KINDS)}")
        return None
    anchor = r.get(h, "anchor", where, str, "self")
    if anchor not in ("self", "parent"):
        r.error(key_path(where, "anchor"), "must be 'self' or 'parent'")
        anchor = "self"
    hp = Hitpoint(
        name=name,
        kind=kind,
        position=r.vector(h, "position", where, default=(0.0, 0.0, 0.0)),
        force=float(r.number(h, "force", where, 0, 400, 100)),
        anchor=anchor,
    )
    levels = r.get(h, "levels", where, list, [])
    if len(levels) > limits.MAX_LEVELS_PER_HITPOINT:
        r.error(key_path(where, "levels"), f"too many levels: {len(levels)} (at most "
                f"{limits.MAX_LEVELS_PER_HITPOINT})")
        levels = []
    for k, lv in enumerate(levels):
        lw = key_path(key_path(where, "levels"), k)
        if not isinstance(lv, dict):
            r.error(lw, "must be a table")
            continue
        r.keys(lv, lw, {"sound", "velocity"}, set())
        sound = r.get(lv, "sound", lw, str)
        vel = r.get(lv, "velocity", lw, list)
        if sound is None or vel is None:
            continue
        bad = confine.name_problem(sound)
        if bad:
            r.error(key_path(lw, "sound"), bad)
            continue
        if (len(vel) != 2 or not all(isinstance(v, int) and not isinstance(v, bool) for v in vel)
                or not 1 <= vel[0] <= vel[1] <= 128):
            r.error(key_path(lw, "velocity"), "must be [min, max] with 1 <= min <= max <= 128")
            continue
        hp.levels.append(DynamicLevel(sound, vel[0], vel[1]))
    return hp


# ---- writing ----------------------------------------------------------------------------


def kit_to_toml(kit: Kit) -> str:
    out = [
        f"format_version = {FORMAT_VERSION}",
        f"name = {value(kit.name)}",
        f"version = {value(kit.version)}",
        f"info = {value(kit.info)}",
        "",
        "[throne]",
        f"position = {value(list(kit.throne_position))}",
        f"height = {value(kit.throne_height)}",
    ]
    for part in kit.parts():
        parent = kit.parent_of(part)
        out += ["", "[[parts]]", f"id = {value(part.id)}", f"type = {value(part.type)}",
                f"parent = {value(parent.id if parent else ROOT_ID)}"]
        if part.mount:
            out.append(f"mount = {part.mount}")
        if part.size is not None:
            out.append(f"size = {value([_num(s) for s in part.size])}")
        out.append(f"position = {value(list(part.position))}")
        out.append(f"rotation = {value([round(math.degrees(a), 3) for a in part.rotation])}")
        out.append(f"priority = {part.priority}")
        for h in part.hitpoints:
            out += ["", "[[parts.hitpoints]]", f"name = {value(h.name)}",
                    f"kind = {value(h.kind)}", f"position = {value(list(h.position))}",
                    f"force = {value(_num(h.force))}"]
            if h.anchor != "self":
                out.append(f"anchor = {value(h.anchor)}")
            out.append("levels = [")
            for lv in h.levels:
                out.append(f"    {{ sound = {value(lv.sound)}, velocity = [{lv.vmin}, {lv.vmax}] }},")
            out.append("]")
    return "\n".join(out) + "\n"


def _num(x: float):
    return int(x) if float(x).is_integer() else float(x)


def save_kit(kit: Kit, path: str | Path, source_dir: str | Path | None = None,
             replace_readonly: bool = False) -> list[str]:
    """Writes ``path`` and copies every sound the kit uses into ``<stem>-sounds/`` beside
    it. Sounds are read from ``source_dir`` (default: the kit's own sounds folder), each
    confined to it unless the user accepted it (``kit.accepted_outside``); copies never
    follow links nor widen permissions. All-or-nothing as far as a disk allows: the kit
    text and the new sounds are written to temp files first (sounds into a staging folder),
    then switched in by renames, the kit file last; a failure before leaves the old files
    and no partial folder. Updates ``kit.path`` and the level names. Returns warnings
    (sounds that could not be found)."""
    path = Path(path)
    bad = confine.name_problem(str(path))
    if bad:
        raise SaveError(bad, str(path))
    path = path.resolve()
    check_writable(path, replace_readonly)
    src_dir = Path(source_dir) if source_dir is not None else kit.sounds_dir
    dest_dir = sounds_dir_for(path)
    clean_stale_temps(path.parent)
    warnings: list[str] = []
    renames: dict[int, str] = {}
    used: dict[str, Path | str] = {}
    copies: dict[str, Path] = {}
    for ref in kit.hitpoints():
        for i, lv in enumerate(ref.hitpoint.levels):
            src = _save_source(kit, src_dir, lv.sound, path, f"{ref.id}: levels[{i}].sound")
            name = Path(lv.sound.replace("\\", "/")).name
            stem, suffix = Path(name).stem, Path(name).suffix
            key = src.resolve() if src is not None else lv.sound
            n = 2
            while name in used and used[name] != key:
                name = f"{stem}-{n}{suffix}"
                n += 1
            used[name] = key
            renames[id(lv)] = name
            dst = dest_dir / name
            if src is not None:
                if name not in copies and not _same_file(src, dst):
                    copies[name] = src
            elif not dst.is_file():
                warnings.append(f"{ref.id}: sound file {lv.sound!r} not found; kept its name")
    new_names = {id(lv): renames[id(lv)] for ref in kit.hitpoints() for lv in ref.hitpoint.levels}
    old_names = {}
    for ref in kit.hitpoints():
        for lv in ref.hitpoint.levels:
            old_names[id(lv)] = lv.sound
            lv.sound = new_names[id(lv)]
    text = kit_to_toml(kit)
    for ref in kit.hitpoints():  # unchanged until the save succeeds
        for lv in ref.hitpoint.levels:
            lv.sound = old_names[id(lv)]
    kit_file = AtomicFile(path, replace_readonly)
    kit_file.write(text.encode("utf-8"))
    try:
        if copies:
            _switch_in_sounds(copies, dest_dir, path)
        kit_file.commit()
    finally:
        kit_file.abort()
    for ref in kit.hitpoints():
        for lv in ref.hitpoint.levels:
            lv.sound = new_names[id(lv)]
    kit.path = path
    kit.accepted_outside = frozenset()
    return warnings


def _save_source(kit: Kit, src_dir: Path | None, sound: str, path: Path,
                 where: str) -> Path | None:
    """The file a sound is copied from, confined; None when it is missing."""
    if sound in kit.accepted_outside and Path(sound).is_absolute():
        return Path(sound) if _readable_file(Path(sound)) else None  # an import's file
    if src_dir is None:
        return None
    try:
        found = confine.sound_file(Path(src_dir), sound)
    except confine.Outside as exc:
        if sound in kit.accepted_outside and exc.path is not None and _readable_file(exc.path):
            return exc.path
        raise SaveError(f"not saved: {exc.message}", str(path), where) from None
    # A link inside the sounds folder (confined above) is copied as the file it names:
    # copies never follow links (copy_file), so the copy is made from the file itself.
    return Path(os.path.realpath(found)) if found is not None else None


def _switch_in_sounds(copies: dict[str, Path], dest_dir: Path, kit_path: Path) -> None:
    """Copies into a staging folder beside ``dest_dir``, then renames: the whole folder
    when it is new, else file by file (renames need no space)."""
    with staging_dir(dest_dir) as stage:
        for name, src in copies.items():
            try:
                confine.copy_file(src, stage / name)
            except confine.Outside as exc:
                raise SaveError(f"not saved: {exc.message}", str(kit_path)) from None
        if not dest_dir.exists():
            os.rename(stage, dest_dir)
        else:
            for name in copies:
                os.replace(stage / name, dest_dir / name)
        fsync_dir(dest_dir)
        fsync_dir(dest_dir.parent)


def _same_file(a: Path, b: Path) -> bool:
    """Whether ``b`` already holds what ``a`` holds (compared in chunks: no whole read)."""
    try:
        if not b.is_file() or b.is_symlink():
            return False
        if a.samefile(b):
            return True
        sa, sb = a.stat(), b.stat()
        if sa.st_size != sb.st_size or sa.st_size > limits.MAX_SOUND_BYTES:
            return False
        with open(a, "rb") as fa, open(b, "rb") as fb:
            while True:
                x, y = fa.read(1 << 20), fb.read(1 << 20)
                if x != y:
                    return False
                if not x:
                    return True
    except OSError:
        return False
