"""The catalog of part types, read from ``catalog.toml`` (data, not code).

Every rule the kit editor enforces — allowed children and counts, mount points, movable axes
and their ranges, default priorities and hitpoints — comes from that file. See its header
for the local frame each ``shape`` uses.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

INCH = 0.0254
AXES = ("x", "y", "z")
HITPOINT_KINDS = ("tip", "shoulder", "left-foot", "right-foot")
STICK_KINDS = ("tip", "shoulder")
FOOT_KINDS = ("left-foot", "right-foot")
CATALOG_PATH = Path(__file__).with_name("catalog.toml")


@dataclass(frozen=True)
class LevelSpec:
    sound: str
    vmin: int
    vmax: int


@dataclass(frozen=True)
class HitpointSpec:
    name: str
    kind: str
    position: tuple[float, float, float]
    force: float
    anchor: str  # "self" or "parent"
    levels: tuple[LevelSpec, ...]


@dataclass(frozen=True)
class ChildRule:
    type: str
    max: int
    mounts: tuple[tuple[float, float, float], ...]
    capped: bool = True  # counts toward the parent's max_children


@dataclass(frozen=True)
class PartType:
    """One catalog entry. Ranges: metres for ``move``, radians for ``rotate``."""

    name: str
    label: str
    family: str
    role: str
    group: str
    shape: str
    sizes: tuple[tuple[float, float], ...]  # inches: (diameter, depth)
    default_size: tuple[float, float]
    id_prefix: str
    numbered: bool
    priority: int
    move: dict[str, tuple[float, float]]
    rotate: dict[str, tuple[float, float]]
    default_rotation: tuple[float, float, float]  # radians
    children: dict[str, ChildRule]
    max_children: int | None
    hitpoints: tuple[HitpointSpec, ...]

    @property
    def diameter(self) -> float:
        """Default diameter in metres."""
        return self.default_size[0] * INCH

    @property
    def depth(self) -> float:
        """Default depth in metres."""
        return self.default_size[1] * INCH

    def size_scale(self, size: tuple[float, float] | None) -> tuple[float, float]:
        """(diameter ratio, depth ratio) of ``size`` against the default size; mounts and
        default hitpoints are written for the default size and scale by these."""
        if size is None or not self.sizes:
            return 1.0, 1.0
        d0, h0 = self.default_size
        rd = size[0] / d0 if d0 else 1.0
        rh = size[1] / h0 if h0 else 1.0
        return rd, rh

    def scale_point(self, p: tuple[float, float, float], size) -> tuple[float, float, float]:
        """Scale a point given for the default size to ``size``, along the shape's axes."""
        rd, rh = self.size_scale(size)
        x, y, z = p
        if self.shape == "kick-shell":  # axis along Z, diameter in X and Y
            return (x * rd, y * rd, z * rh)
        if self.shape in ("shell", "cymbal", "hihat", "cowbell"):
            return (x * rd, y * rh if self.shape == "shell" else y, z * rd)
        return p


@dataclass(frozen=True)
class Catalog:
    types: dict[str, PartType]
    root: PartType
    seat: dict = None  # the seated drummer for placement (see catalog.toml's [seat])

    def get(self, name: str) -> PartType:
        return self.types[name]

    def same_group(self, group: str) -> list[str]:
        return [t.name for t in self.types.values() if t.group == group]


def _triple(v, scale: float = 1.0) -> tuple[float, float, float]:
    return (float(v[0]) * scale, float(v[1]) * scale, float(v[2]) * scale)


def _ranges(table: dict, to_radians: bool) -> dict[str, tuple[float, float]]:
    out = {}
    for axis, (lo, hi) in table.items():
        if axis not in AXES:
            raise ValueError(f"unknown axis {axis!r}")
        f = math.radians if to_radians else float
        out[axis] = (f(lo), f(hi))
    return out


def _hitpoints(table: dict) -> tuple[HitpointSpec, ...]:
    out = []
    for name, h in table.items():
        if h["kind"] not in HITPOINT_KINDS:
            raise ValueError(f"hitpoint {name}: unknown kind {h['kind']!r}")
        levels = tuple(
            LevelSpec(lv["sound"], int(lv["velocity"][0]), int(lv["velocity"][1]))
            for lv in h.get("levels", [])
        )
        out.append(
            HitpointSpec(
                name=name,
                kind=h["kind"],
                position=_triple(h["position"]),
                force=float(h.get("force", 100)),
                anchor=h.get("anchor", "self"),
                levels=levels,
            )
        )
    return tuple(out)


def _part_type(name: str, t: dict) -> PartType:
    sizes = tuple((float(a), float(b)) for a, b in t.get("sizes", []))
    default_size = tuple(t.get("default_size", sizes[0] if sizes else (0.0, 0.0)))
    children = {
        cname: ChildRule(
            cname, int(c["max"]), tuple(_triple(m) for m in c.get("mounts", [[0, 0, 0]])),
            bool(c.get("capped", True)),
        )
        for cname, c in t.get("children", {}).items()
    }
    return PartType(
        name=name,
        label=t.get("label", name),
        family=t.get("family", "root"),
        role=t.get("role", "hardware"),
        group=t.get("group", name),
        shape=t.get("shape", "root"),
        sizes=sizes,
        default_size=(float(default_size[0]), float(default_size[1])),
        id_prefix=t.get("id_prefix", name),
        numbered=bool(t.get("numbered", False)),
        priority=int(t.get("priority", 0)),
        move=_ranges(t.get("move", {}), False),
        rotate=_ranges(t.get("rotate", {}), True),
        default_rotation=tuple(math.radians(a) for a in t.get("default_rotation", [0, 0, 0])),
        children=children,
        max_children=t.get("max_children"),
        hitpoints=_hitpoints(t.get("hitpoints", {})),
    )


def parse_catalog(data: dict) -> Catalog:
    types = {name: _part_type(name, t) for name, t in data["types"].items()}
    root = _part_type("root", data["root"])
    for t in (*types.values(), root):
        for child in t.children:
            if child not in types:
                raise ValueError(f"{t.name}: child type {child!r} is not in the catalog")
    seat = {k: (tuple(float(x) for x in v) if isinstance(v, list) else float(v))
            for k, v in data.get("seat", {}).items()}
    return Catalog(types=types, root=root, seat=seat)


@lru_cache(maxsize=1)
def default_catalog() -> Catalog:
    with open(CATALOG_PATH, "rb") as fh:
        return parse_catalog(tomllib.load(fh))
