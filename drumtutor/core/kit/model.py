"""The kit: a tree of parts with hitpoints. Plain data; edits go through ``drumtutor.core.kit.ops``
(validated) and ``drumtutor.core.edit.document`` (undoable). World transforms are derived, never stored.

Transforms: a part sits at its parent's mount point for it, offset by ``position`` and
turned by ``rotation`` (Euler radians; matrix ``Ry @ Rx @ Rz``), so moving a part moves its
whole subtree.
"""
from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from drumtutor.core.kit.catalog import Catalog, PartType, default_catalog

ROOT_ID = "root"


@dataclass
class DynamicLevel:
    """One sound layer: used for strokes whose velocity is within [vmin, vmax]."""

    sound: str  # file name inside the kit's sounds folder, or an absolute path before saving
    vmin: int
    vmax: int

    def holds(self, velocity: int) -> bool:
        return self.vmin <= velocity <= self.vmax


@dataclass
class Hitpoint:
    name: str
    kind: str  # tip | shoulder | left-foot | right-foot
    position: tuple[float, float, float]  # metres, in the part's frame (or the parent's)
    force: float = 100.0  # % gain applied to strokes here; 100 = unity
    anchor: str = "self"  # "parent": the point sits on the parent (a hi-hat pedal)
    levels: list[DynamicLevel] = field(default_factory=list)


@dataclass
class Part:
    id: str
    type: str
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size: tuple[float, float] | None = None  # inches (diameter, depth); None for hardware
    priority: int = 0
    mount: int = 0  # which of the parent's mount points for this type
    hitpoints: list[Hitpoint] = field(default_factory=list)
    children: list[Part] = field(default_factory=list)

    @property
    def spec(self) -> PartType:
        return default_catalog().types[self.type] if self.type != ROOT_ID else default_catalog().root

    @property
    def role(self) -> str:
        return self.spec.role

    @property
    def family(self) -> str:
        return self.spec.family

    @property
    def diameter(self) -> float:
        """Metres."""
        return (self.size or self.spec.default_size)[0] * 0.0254

    @property
    def depth(self) -> float:
        """Metres."""
        return (self.size or self.spec.default_size)[1] * 0.0254

    def hitpoint(self, name: str) -> Hitpoint | None:
        return next((h for h in self.hitpoints if h.name == name), None)


@dataclass(frozen=True)
class HitpointRef:
    id: str
    part: Part
    hitpoint: Hitpoint


def rotation_matrix(rx: float, ry: float, rz: float) -> np.ndarray:
    """Ry @ Rx @ Rz as a 3x3 matrix."""
    cx, sx = math.cos(rx), math.sin(rx)
    cy, sy = math.cos(ry), math.sin(ry)
    cz, sz = math.cos(rz), math.sin(rz)
    rx_m = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    ry_m = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rz_m = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return ry_m @ rx_m @ rz_m


def translation(p) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = p
    return m


@dataclass
class Kit:
    name: str = "untitled"
    version: str = "1"
    info: str = ""
    root: Part = field(default_factory=lambda: Part(ROOT_ID, ROOT_ID))
    throne_position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    throne_height: float = 0.55
    path: Path | None = None
    # Sounds outside the sounds folder that the user accepted in the app (the paths shown
    # to them); saving copies those files into the new sounds folder.
    accepted_outside: frozenset[str] = frozenset()

    @property
    def catalog(self) -> Catalog:
        return default_catalog()

    # ---- tree queries ------------------------------------------------------------------
    def parts(self) -> Iterator[Part]:
        """Every part, depth-first, parents before children; the root is not included."""
        stack = list(reversed(self.root.children))
        while stack:
            p = stack.pop()
            yield p
            stack.extend(reversed(p.children))

    def part(self, part_id: str) -> Part:
        if part_id == ROOT_ID:
            return self.root
        for p in self.parts():
            if p.id == part_id:
                return p
        raise KeyError(part_id)

    def find(self, part_id: str) -> Part | None:
        try:
            return self.part(part_id)
        except KeyError:
            return None

    def parent_of(self, part: Part | str) -> Part | None:
        target = part if isinstance(part, str) else part.id
        stack = [self.root]
        while stack:
            p = stack.pop()
            for c in p.children:
                if c.id == target:
                    return p
            stack.extend(p.children)
        return None

    def ids(self) -> set[str]:
        return {p.id for p in self.parts()}

    # ---- transforms ---------------------------------------------------------------------
    def mount_point(self, parent: Part, child: Part) -> tuple[float, float, float]:
        """Where ``child`` attaches on ``parent`` (parent frame), scaled to the parent's size."""
        rule = parent.spec.children.get(child.type)
        if rule is None:
            return (0.0, 0.0, 0.0)
        m = rule.mounts[child.mount % len(rule.mounts)]
        return parent.spec.scale_point(m, parent.size)

    def local_matrix(self, parent: Part, child: Part) -> np.ndarray:
        m = translation(np.add(self.mount_point(parent, child), child.position))
        m[:3, :3] = rotation_matrix(*child.rotation)
        return m

    def world_matrices(self) -> dict[str, np.ndarray]:
        """Every part's 4x4 world matrix, by id (root included, the identity)."""
        out = {ROOT_ID: np.eye(4)}
        stack = [self.root]
        while stack:
            p = stack.pop()
            w = out[p.id]
            for c in p.children:
                out[c.id] = w @ self.local_matrix(p, c)
                stack.append(c)
        return out

    def world_matrix(self, part: Part | str) -> np.ndarray:
        pid = part if isinstance(part, str) else part.id
        return self.world_matrices()[pid]

    # ---- hitpoints ----------------------------------------------------------------------
    def hitpoints(self) -> list[HitpointRef]:
        """Every hitpoint in the kit, in tree order; this is the song's row order."""
        return [HitpointRef(f"{p.id}/{h.name}", p, h) for p in self.parts() for h in p.hitpoints]

    def hitpoint_ids(self) -> list[str]:
        return [r.id for r in self.hitpoints()]

    def hitpoint_ref(self, hid: str) -> HitpointRef:
        for r in self.hitpoints():
            if r.id == hid:
                return r
        raise KeyError(hid)

    def hitpoint_world(self, hid: str, matrices: dict[str, np.ndarray] | None = None) -> np.ndarray:
        ref = self.hitpoint_ref(hid)
        matrices = matrices or self.world_matrices()
        frame = ref.part
        if ref.hitpoint.anchor == "parent":
            frame = self.parent_of(ref.part) or ref.part
        return (matrices[frame.id] @ np.array([*ref.hitpoint.position, 1.0]))[:3]

    def hitpoint_normal(self, hid: str, matrices: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """The surface normal at a hitpoint (its part's local +Y, or -Z for a kick)."""
        ref = self.hitpoint_ref(hid)
        matrices = matrices or self.world_matrices()
        local = np.array([0.0, 0.0, -1.0]) if ref.part.spec.shape == "kick-shell" else np.array(
            [0.0, 1.0, 0.0]
        )
        return matrices[ref.part.id][:3, :3] @ local

    # ---- sounds -------------------------------------------------------------------------
    @property
    def sounds_dir(self) -> Path | None:
        if self.path is None:
            return None
        return sounds_dir_for(self.path)

    def sound_path(self, sound: str) -> Path:
        p = Path(sound)
        if p.is_absolute() or self.sounds_dir is None:
            return p
        return self.sounds_dir / p


def sounds_dir_for(kit_path: Path) -> Path:
    """``kits/default.toml`` keeps its sounds in ``kits/default-sounds/``."""
    kit_path = Path(kit_path)
    return kit_path.with_name(kit_path.stem + "-sounds")
