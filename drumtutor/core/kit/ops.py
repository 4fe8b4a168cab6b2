"""Validated kit operations. Each either does what it says or raises ``KitEditError`` with a
reason the editor shows as is; none leaves the kit half-changed.

These mutate the kit in place; ``drumtutor.core.edit.document`` wraps them as undoable commands.
"""
from __future__ import annotations

import copy
import math
import re

from drumtutor.core.base.errors import KitError
from drumtutor.core.kit.catalog import AXES, HITPOINT_KINDS, PartType
from drumtutor.core.kit.model import ROOT_ID, DynamicLevel, Hitpoint, Kit, Part

ID_RE = re.compile(r"^[a-z][a-z0-9_-]{0,31}$")
PRIORITY_RANGE = (-3, 3)
VELOCITY_RANGE = (1, 128)


class KitEditError(KitError):
    """An edit the catalog rules refuse; the message says why."""

    def __init__(self, message: str):
        super().__init__(message)


# ---- ids --------------------------------------------------------------------------------


def new_part_id(kit: Kit, spec: PartType) -> str:
    """``tom1``, ``tom2`` for numbered types; ``snare``, then ``snare2`` for the others."""
    taken = kit.ids()
    if not spec.numbered and spec.id_prefix not in taken:
        return spec.id_prefix
    n = 1 if spec.numbered else 2
    while f"{spec.id_prefix}{n}" in taken:
        n += 1
    return f"{spec.id_prefix}{n}"


def check_new_id(kit: Kit, new_id: str) -> None:
    if not ID_RE.match(new_id):
        raise KitEditError(
            f"invalid id {new_id!r}: use lower-case letters, digits, '-' or '_', starting "
            "with a letter (at most 32)"
        )
    if new_id == ROOT_ID:
        raise KitEditError("'root' is reserved for the kit's root")
    if new_id in kit.ids():
        raise KitEditError(f"id {new_id!r} is already used in this kit")


# ---- adding and removing ----------------------------------------------------------------


def check_child_allowed(kit: Kit, parent: Part, type_name: str) -> None:
    """Raises with the reason when ``type_name`` may not be added under ``parent``."""
    cat = kit.catalog
    if type_name not in cat.types:
        raise KitEditError(f"unknown part type {type_name!r}")
    pspec = parent.spec
    rule = pspec.children.get(type_name)
    label = cat.types[type_name].label
    where = "the kit's floor" if parent.id == ROOT_ID else f"{parent.id} ({pspec.label})"
    if rule is None:
        allowed = ", ".join(cat.types[c].label for c in pspec.children) or "nothing"
        raise KitEditError(f"a {label} cannot be added to {where}; it takes: {allowed}")
    same = sum(1 for c in parent.children if c.type == type_name)
    if same >= rule.max:
        raise KitEditError(f"{where} already holds {rule.max} × {label} (its maximum)")
    capped = [c for c in parent.children if getattr(pspec.children.get(c.type), "capped", True)]
    if rule.capped and pspec.max_children is not None and len(capped) >= pspec.max_children:
        raise KitEditError(
            f"{where} holds at most {pspec.max_children} part(s) and is full"
        )


def allowed_children(kit: Kit, parent_id: str) -> list[str]:
    """The types that could be added under ``parent_id`` now."""
    parent = kit.part(parent_id)
    out = []
    for t in parent.spec.children:
        try:
            check_child_allowed(kit, parent, t)
        except KitEditError:
            continue
        out.append(t)
    return out


def _free_mount(parent: Part, type_name: str) -> int:
    rule = parent.spec.children[type_name]
    used = {c.mount for c in parent.children if c.type == type_name}
    for i in range(len(rule.mounts)):
        if i not in used:
            return i
    return 0


def default_hitpoints(spec: PartType, size) -> list[Hitpoint]:
    return [
        Hitpoint(
            name=h.name,
            kind=h.kind,
            position=spec.scale_point(h.position, size),
            force=h.force,
            anchor=h.anchor,
            levels=[DynamicLevel(lv.sound, lv.vmin, lv.vmax) for lv in h.levels],
        )
        for h in spec.hitpoints
    ]


def add_part(
    kit: Kit,
    parent_id: str,
    type_name: str,
    part_id: str | None = None,
    size: tuple[float, float] | None = None,
    place: bool = False,
) -> Part:
    """Adds a part of ``type_name`` under ``parent_id``, snapped to its mount point, with
    the type's default priority, rotation and hitpoints. ``place``: when the mount point
    is taken (it overlaps another part, the drummer, or its hitpoints are out of reach),
    move it -- and an empty carrier holding only it -- to the nearest place beside its
    siblings within their move limits (``drumtutor.core.kit.placement``); refuse when none fits."""
    try:
        parent = kit.part(parent_id)
    except KeyError:
        raise KitEditError(f"no part {parent_id!r} in the kit") from None
    from drumtutor.core.base import limits  # the same limit as a kit file

    if sum(1 for _ in kit.parts()) >= limits.MAX_PARTS:
        raise KitEditError(f"the kit has {limits.MAX_PARTS} parts: no more")
    check_child_allowed(kit, parent, type_name)
    spec = kit.catalog.types[type_name]
    if part_id is None:
        part_id = new_part_id(kit, spec)
    else:
        check_new_id(kit, part_id)
    if size is not None:
        size = _check_size(spec, size)
    elif spec.sizes:
        size = spec.default_size
    part = Part(
        id=part_id,
        type=type_name,
        rotation=spec.default_rotation,
        size=size,
        priority=spec.priority,
        mount=_free_mount(parent, type_name),
        hitpoints=default_hitpoints(spec, size),
    )
    parent.children.append(part)
    if place:
        from drumtutor.core.kit import placement

        try:
            placement.place_part(kit, part.id)
        except placement.NoRoom as exc:
            parent.children.remove(part)
            raise KitEditError(str(exc)) from None
    return part


def remove_part(kit: Kit, part_id: str) -> Part:
    """Removes a part with its whole subtree; returns it."""
    if part_id == ROOT_ID:
        raise KitEditError("the kit's root cannot be removed")
    parent = kit.parent_of(part_id)
    if parent is None:
        raise KitEditError(f"no part {part_id!r} in the kit")
    part = next(c for c in parent.children if c.id == part_id)
    parent.children.remove(part)
    return part


# ---- transforms -------------------------------------------------------------------------


def _axis_index(axis: str) -> int:
    if axis not in AXES:
        raise KitEditError(f"unknown axis {axis!r} (x, y or z)")
    return AXES.index(axis)


def _set_axis(kit: Kit, part_id: str, axis: str, value: float, field_name: str
              ) -> tuple[float, bool]:
    """Sets one component of ``position`` or ``rotation``, clamped to the type's range
    along/about that axis. Returns (the value set, whether it was clamped)."""
    part = _part(kit, part_id)
    i = _axis_index(axis)
    moving = field_name == "position"
    ranges = part.spec.move if moving else part.spec.rotate
    rng = ranges.get(axis)
    if rng is None:
        allowed = ", ".join(ranges) or "no axis"
        verb, prep = ("move", "along") if moving else ("rotate", "about")
        raise KitEditError(f"{part.id} ({part.spec.label}) cannot {verb} {prep} {axis}; "
                           f"it {verb}s {prep} {allowed}")
    v = min(max(float(value), rng[0]), rng[1])
    values = list(getattr(part, field_name))
    values[i] = v
    setattr(part, field_name, tuple(values))
    return v, not math.isclose(v, value, abs_tol=1e-12)


def set_position(kit: Kit, part_id: str, axis: str, value: float) -> tuple[float, bool]:
    """Sets one coordinate (metres, relative to the mount), clamped to the type's range."""
    return _set_axis(kit, part_id, axis, value, "position")


def move_part(kit: Kit, part_id: str, axis: str, delta: float) -> tuple[float, bool]:
    part = _part(kit, part_id)
    return set_position(kit, part_id, axis, part.position[_axis_index(axis)] + delta)


def set_rotation(kit: Kit, part_id: str, axis: str, value: float) -> tuple[float, bool]:
    """Sets one rotation angle (radians), clamped to the type's range."""
    return _set_axis(kit, part_id, axis, value, "rotation")


def rotate_part(kit: Kit, part_id: str, axis: str, delta: float) -> tuple[float, bool]:
    part = _part(kit, part_id)
    return set_rotation(kit, part_id, axis, part.rotation[_axis_index(axis)] + delta)


# ---- body, name, priority ---------------------------------------------------------------


def _check_size(spec: PartType, size) -> tuple[float, float]:
    size = (float(size[0]), float(size[1]))
    if not spec.sizes:
        raise KitEditError(f"a {spec.label} has no sizes to choose from")
    if size not in spec.sizes:
        offered = ", ".join(_fmt_size(s) for s in spec.sizes)
        raise KitEditError(f"a {spec.label} comes in {offered}, not {_fmt_size(size)}")
    return size


def _fmt_size(s) -> str:
    return f'{s[0]:g}"' if not s[1] else f'{s[0]:g}"x{s[1]:g}"'


def change_body(kit: Kit, part_id: str, type_name: str | None = None, size=None) -> Part:
    """Changes a part's type (within its group: a cymbal only to another cymbal) and/or
    size. Hitpoints named like the new type's defaults keep their sounds and force; their
    positions follow the new size."""
    part = _part(kit, part_id)
    old = part.spec
    type_name = type_name or part.type
    if type_name not in kit.catalog.types:
        raise KitEditError(f"unknown part type {type_name!r}")
    new = kit.catalog.types[type_name]
    if new.group != old.group:
        raise KitEditError(
            f"a {old.label} can only become another of its kind "
            f"({', '.join(kit.catalog.types[t].label for t in kit.catalog.same_group(old.group))})"
        )
    parent = kit.parent_of(part)
    if type_name != part.type and parent is not None and type_name not in parent.spec.children:
        raise KitEditError(f"{parent.id} cannot hold a {new.label}")
    for c in part.children:
        if c.type not in new.children:
            raise KitEditError(f"a {new.label} cannot hold {c.id} ({c.spec.label})")
    for ctype, rule in new.children.items():
        if sum(1 for c in part.children if c.type == ctype) > rule.max:
            raise KitEditError(f"a {new.label} holds at most {rule.max} × {kit.catalog.types[ctype].label}")
    if size is None:
        size = part.size if (part.size in new.sizes) else (new.default_size if new.sizes else None)
    else:
        size = _check_size(new, size)
    fresh = {h.name: h for h in default_hitpoints(new, size)}
    if type_name == part.type:
        # Same type, new size: scale the existing hitpoints with the drum.
        rd_old, rh_old = new.size_scale(part.size)
        rd_new, rh_new = new.size_scale(size)
        scale = (rd_new / rd_old if rd_old else 1.0, rh_new / rh_old if rh_old else 1.0)
        for h in part.hitpoints:
            if h.anchor == "self":
                h.position = _rescale(new, h.position, scale)
    else:
        kept = []
        for name, h in fresh.items():
            old_h = part.hitpoint(name)
            if old_h is not None:
                h.levels, h.force = old_h.levels, old_h.force
            kept.append(h)
        part.hitpoints = kept
        part.priority = new.priority if part.priority == old.priority else part.priority
    part.type = type_name
    part.size = size
    return part


def _rescale(spec: PartType, p, scale) -> tuple[float, float, float]:
    rd, rh = scale
    x, y, z = p
    if spec.shape == "kick-shell":
        return (x * rd, y * rd, z * rh)
    if spec.shape == "shell":
        return (x * rd, y * rh, z * rd)
    return (x * rd, y, z * rd)


def rename_part(kit: Kit, part_id: str, new_id: str) -> tuple[str, str]:
    part = _part(kit, part_id)
    if new_id == part_id:
        return part_id, new_id
    check_new_id(kit, new_id)
    part.id = new_id
    return part_id, new_id


def set_priority(kit: Kit, part_id: str, priority: int) -> None:
    part = _part(kit, part_id)
    lo, hi = PRIORITY_RANGE
    if not isinstance(priority, int) or not lo <= priority <= hi:
        raise KitEditError(f"hand priority must be an integer from {lo} (left) to {hi} (right)")
    part.priority = priority


# ---- hitpoints and dynamic levels -------------------------------------------------------


def _split_hid(hid: str) -> tuple[str, str]:
    if "/" not in hid:
        raise KitEditError(f"hitpoint id {hid!r} must be PART/NAME")
    pid, name = hid.split("/", 1)
    return pid, name


def get_hitpoint(kit: Kit, hid: str) -> tuple[Part, Hitpoint]:
    pid, name = _split_hid(hid)
    part = _part(kit, pid)
    h = part.hitpoint(name)
    if h is None:
        raise KitEditError(f"{pid} has no hitpoint {name!r}")
    return part, h


def validate_levels(levels: list[DynamicLevel]) -> None:
    for lv in levels:
        lo, hi = VELOCITY_RANGE
        if not (lo <= lv.vmin <= lv.vmax <= hi):
            raise KitEditError(
                f"velocity range {lv.vmin}..{lv.vmax} of {lv.sound!r} must lie within {lo}..{hi}"
                " with min <= max"
            )


def validate_hitpoint(h: Hitpoint) -> None:
    if not ID_RE.match(h.name):
        raise KitEditError(f"invalid hitpoint name {h.name!r}")
    if h.kind not in HITPOINT_KINDS:
        raise KitEditError(f"hitpoint kind must be one of {', '.join(HITPOINT_KINDS)}")
    if not 0 <= h.force <= 400:
        raise KitEditError("force must be 0..400 %")
    if h.anchor not in ("self", "parent"):
        raise KitEditError("anchor must be 'self' or 'parent'")
    if any(abs(c) > 2.0 for c in h.position):
        raise KitEditError("a hitpoint must lie within 2 m of its drum")
    validate_levels(h.levels)


def add_hitpoint(kit: Kit, part_id: str, hitpoint: Hitpoint) -> Hitpoint:
    part = _part(kit, part_id)
    if part.spec.family in ("stand", "holder") and hitpoint.kind not in ("left-foot", "right-foot"):
        raise KitEditError(f"{part.id} is hardware: only pedal hitpoints may go on it")
    if part.hitpoint(hitpoint.name) is not None:
        raise KitEditError(f"{part.id} already has a hitpoint {hitpoint.name!r}")
    from drumtutor.core.base import limits  # the same limits as a kit file (the 3D view's uniforms)

    if len(part.hitpoints) >= limits.MAX_HITPOINTS_PER_PART:
        raise KitEditError(f"{part.id} has {limits.MAX_HITPOINTS_PER_PART} hitpoints: no more")
    if len(kit.hitpoints()) >= limits.MAX_HITPOINTS:
        raise KitEditError(f"the kit has {limits.MAX_HITPOINTS} hitpoints: no more")
    validate_hitpoint(hitpoint)
    part.hitpoints.append(hitpoint)
    return hitpoint


def edit_hitpoint(kit: Kit, hid: str, **changes) -> Hitpoint:
    """Changes fields of a hitpoint (kind, position, force, anchor, levels, name)."""
    part, h = get_hitpoint(kit, hid)
    trial = copy.deepcopy(h)
    for k, v in changes.items():
        if not hasattr(trial, k):
            raise KitEditError(f"a hitpoint has no field {k!r}")
        setattr(trial, k, v)
    validate_hitpoint(trial)
    if trial.name != h.name and part.hitpoint(trial.name) is not None:
        raise KitEditError(f"{part.id} already has a hitpoint {trial.name!r}")
    for k in changes:
        setattr(h, k, getattr(trial, k))
    return h


def remove_hitpoint(kit: Kit, hid: str) -> Hitpoint:
    part, h = get_hitpoint(kit, hid)
    part.hitpoints.remove(h)
    return h


def add_level(kit: Kit, hid: str, level: DynamicLevel) -> None:
    from drumtutor.core.base import limits

    _, h = get_hitpoint(kit, hid)
    if len(h.levels) >= limits.MAX_LEVELS_PER_HITPOINT:
        raise KitEditError(f"{hid} has {limits.MAX_LEVELS_PER_HITPOINT} levels: no more")
    validate_levels([level])
    h.levels.append(level)
    h.levels.sort(key=lambda lv: (lv.vmin, lv.vmax))


def edit_level(kit: Kit, hid: str, index: int, **changes) -> None:
    _, h = get_hitpoint(kit, hid)
    if not 0 <= index < len(h.levels):
        raise KitEditError(f"{hid} has no dynamic level {index + 1}")
    trial = copy.deepcopy(h.levels[index])
    for k, v in changes.items():
        if k not in ("sound", "vmin", "vmax"):
            raise KitEditError(f"a dynamic level has no field {k!r}")
        setattr(trial, k, v)
    validate_levels([trial])
    h.levels[index] = trial
    h.levels.sort(key=lambda lv: (lv.vmin, lv.vmax))


def remove_level(kit: Kit, hid: str, index: int) -> None:
    _, h = get_hitpoint(kit, hid)
    if not 0 <= index < len(h.levels):
        raise KitEditError(f"{hid} has no dynamic level {index + 1}")
    del h.levels[index]


# ---- left-handed mirror -----------------------------------------------------------------

_FOOT_SWAP = {"left-foot": "right-foot", "right-foot": "left-foot"}


def mirror_kit(kit: Kit) -> Kit:
    """The left-handed mirror image: every world position mirrored in X (the drummer's
    left/right), rotations about Y and Z reversed, foot hitpoints swapped between feet and
    hand priorities negated. Children on paired mounts move to the mirrored mount."""
    out = copy.deepcopy(kit)
    out.path = None
    out.name = kit.name + "-lefty" if not kit.name.endswith("-lefty") else kit.name[: -len("-lefty")]
    x, y, z = out.throne_position
    out.throne_position = (-x, y, z)

    def visit(parent: Part) -> None:
        for child in parent.children:
            rule = parent.spec.children.get(child.type)
            old_mount = kit.mount_point(parent, child)
            if rule is not None:
                target = (-old_mount[0], old_mount[1], old_mount[2])
                scaled = [parent.spec.scale_point(m, parent.size) for m in rule.mounts]
                best = min(range(len(scaled)), key=lambda i: _dist2(scaled[i], target))
                child.mount = best
                new_mount = scaled[best]
            else:
                new_mount = old_mount
            px, py, pz = child.position
            # Keep the world placement mirrored even when no mirrored mount exists.
            child.position = (-(old_mount[0] + px) - new_mount[0], py, pz)
            rx, ry, rz = child.rotation
            child.rotation = (rx, -ry, -rz)
            child.priority = -child.priority
            for h in child.hitpoints:
                hx, hy, hz = h.position
                h.position = (-hx, hy, hz)
                h.kind = _FOOT_SWAP.get(h.kind, h.kind)
            visit(child)

    visit(out.root)
    return out


def _dist2(a, b) -> float:
    return sum((p - q) ** 2 for p, q in zip(a, b))


def _part(kit: Kit, part_id: str) -> Part:
    try:
        part = kit.part(part_id)
    except KeyError:
        raise KitEditError(f"no part {part_id!r} in the kit") from None
    if part.id == ROOT_ID:
        raise KitEditError("the kit's root cannot be edited")
    return part
