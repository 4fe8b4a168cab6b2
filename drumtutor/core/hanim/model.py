"""The in-memory H-Anim humanoid: what every loader produces and the IK / renderer consume.

Conventions (H-Anim 1.1, SPEC §10):

* Units are metres and radians.  Y is up, the figure faces +Z, +X is the figure's LEFT.
* The *zero pose* is the pose stored in the file: H-Anim requires every joint rotation to
  be zero there.  A file that stores non-zero rotations gets them applied (geometry, joint
  centres and sites are those of the stored pose) and keeps them in ``Joint.rotation``.
* ``Joint.center`` is the joint's **absolute** position in the humanoid's frame in the zero
  pose; the offset of a joint from its parent is ``joint.center - joint.parent.center``.
* ``Mesh.positions`` and ``Site.position`` are absolute in the humanoid frame, zero pose
  (every Transform between the Segment and the geometry/site already applied).  The
  Humanoid's own transform fields (``translation``, ``rotation``, ...) are *not* applied to
  them: they place the whole figure in the world and are kept as fields.
* ``Joint.rotation``, ``limit_orientation``, ``scale_orientation`` are VRML axis-angle
  rotations ``(x, y, z, angle)``.
* ``Joint.llimit`` / ``ulimit`` are per-axis lower / upper angles (radians) about the joint's
  local X, Y, Z axes, those axes rotated by ``limit_orientation``.  An empty list means
  "unlimited"; a shorter list limits only the first axes.
* ``Joint.stiffness`` keeps the H-Anim meaning: one value per axis X, Y, Z in 0..1, and "the
  larger the stiffness value, the more the joint will resist movement" (H-Anim 1.1, Joint
  node; the default ``0 0 0`` therefore means *completely free*).  The thesis / SPEC §9 use
  the opposite scale (0 = rigid .. 1 = free): that value is ``Joint.freedom`` (= 1 - stiffness).
* The classes compare and hash by identity (``eq=False``), so joints, segments and sites
  can be dict keys.
* Joint, segment and site names are stored canonicalised (``canonical_name``): ``L_Knee``,
  ``hanim_l_knee`` and ``l_knee`` all become ``l_knee``; the spelling found in the file is in
  ``source_name``.  Lookups (``Humanoid.joint`` ...) accept any of these spellings.
"""
from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# ---------------------------------------------------------------------------------------
# Names

# Joint names from other conventions (BVH-like exporters, robot files) mapped to H-Anim 1.1.
# Keys are already lower-case with separators normalised to "_" (after ``canonical_name``'s
# other steps: ``LeftUpLeg`` arrives here as ``l_up_leg``).
JOINT_ALIASES: dict[str, str] = {
    "humanoidroot": "HumanoidRoot",
    "humanoid_root": "HumanoidRoot",
    "root": "HumanoidRoot",
    "hips": "HumanoidRoot",
    "neck": "vc4",
    "head": "skullbase",
    "l_clavicle": "l_sternoclavicular",
    "r_clavicle": "r_sternoclavicular",
    "l_upleg": "l_hip",
    "r_upleg": "r_hip",
    "l_up_leg": "l_hip",
    "r_up_leg": "r_hip",
    "l_fore_arm": "l_elbow",
    "r_fore_arm": "r_elbow",
    "l_toe_base": "l_metatarsal",
    "r_toe_base": "r_metatarsal",
    "l_leg": "l_knee",
    "r_leg": "r_knee",
    "l_foot": "l_ankle",
    "r_foot": "r_ankle",
    "l_arm": "l_shoulder",
    "r_arm": "r_shoulder",
    "l_forearm": "l_elbow",
    "r_forearm": "r_elbow",
    "l_hand": "l_wrist",
    "r_hand": "r_wrist",
}

_PREFIX = re.compile(r"^(?:hanim[_:]|h_anim_|humanoid_)", re.IGNORECASE)
_SIDE = re.compile(r"^(left|right)_?", re.IGNORECASE)
_CAMEL = re.compile(r"(?<=[a-z0-9])(?=[A-Z])")


def canonical_name(name: str, aliases: bool = True) -> str:
    """The H-Anim 1.1 spelling of a joint, segment or site name.

    Strips a ``hanim_`` prefix, lower-cases, turns ``Left``/``Right`` into ``l_``/``r_`` and
    applies the alias table (only for joints: pass ``aliases=False`` for segments / sites,
    whose names overlap the aliases, e.g. the segment ``l_hand``).
    ``HumanoidRoot`` keeps its mixed case, as in the standard.
    """
    s = name.strip()
    s = _PREFIX.sub("", s)
    s = re.sub(r"[\s\-.]+", "_", s)
    m = _SIDE.match(s)
    if m and len(s) > m.end():
        rest = s[m.end():]
        s = ("l_" if m.group(1).lower() == "left" else "r_") + _CAMEL.sub("_", rest)
    key = s.lower()
    if key in ("humanoidroot", "humanoid_root"):
        return "HumanoidRoot"
    if aliases and key in JOINT_ALIASES:
        return JOINT_ALIASES[key]
    return key


# ---------------------------------------------------------------------------------------
# Nodes


def _vec3(x: object = (0.0, 0.0, 0.0)) -> np.ndarray:
    return np.asarray(x, dtype=np.float64).reshape(3)


def _zero3() -> np.ndarray:
    return np.zeros(3)


def _one3() -> np.ndarray:
    return np.ones(3)


def _no_rotation() -> np.ndarray:
    return np.array([0.0, 0.0, 1.0, 0.0])


@dataclass(eq=False)
class Mesh:
    """One triangulated Shape, in the humanoid frame (zero pose)."""

    positions: np.ndarray  # float32 (N, 3)
    normals: np.ndarray  # float32 (N, 3), unit length, outward
    triangles: np.ndarray  # int32 (M, 3), counter-clockwise seen from outside
    diffuse: tuple[float, float, float] = (0.8, 0.8, 0.8)
    specular: tuple[float, float, float] = (0.0, 0.0, 0.0)
    emissive: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ambient_intensity: float = 0.2
    shininess: float = 0.2
    transparency: float = 0.0
    name: str = ""

    @property
    def triangle_count(self) -> int:
        return int(self.triangles.shape[0])


@dataclass(eq=False)
class Site:
    """A named point of interest (stick tip, toe tip ...)."""

    name: str
    translation: np.ndarray = field(default_factory=_zero3)
    rotation: np.ndarray = field(default_factory=_no_rotation)
    position: np.ndarray = field(default_factory=_zero3)  # absolute, humanoid frame, zero pose
    source_name: str = ""
    segment: Segment | None = field(default=None, repr=False, compare=False)
    joint: Joint | None = field(default=None, repr=False, compare=False)


@dataclass(eq=False)
class Segment:
    """A rigid body part attached to one joint."""

    name: str
    mass: float = 0.0
    center_of_mass: np.ndarray = field(default_factory=_zero3)
    bbox_center: np.ndarray = field(default_factory=_zero3)
    bbox_size: np.ndarray = field(default_factory=lambda: np.array([-1.0, -1.0, -1.0]))
    meshes: list[Mesh] = field(default_factory=list)
    sites: list[Site] = field(default_factory=list)
    source_name: str = ""
    joint: Joint | None = field(default=None, repr=False, compare=False)

    @property
    def triangle_count(self) -> int:
        return sum(m.triangle_count for m in self.meshes)


@dataclass(eq=False)
class Joint:
    """One joint of the skeleton tree (see the module docstring for the conventions)."""

    name: str
    center: np.ndarray = field(default_factory=_zero3)
    translation: np.ndarray = field(default_factory=_zero3)
    rotation: np.ndarray = field(default_factory=_no_rotation)
    scale: np.ndarray = field(default_factory=_one3)
    scale_orientation: np.ndarray = field(default_factory=_no_rotation)
    llimit: list[float] = field(default_factory=list)
    ulimit: list[float] = field(default_factory=list)
    limit_orientation: np.ndarray = field(default_factory=_no_rotation)
    stiffness: list[float] = field(default_factory=lambda: [0.0, 0.0, 0.0])
    children: list[Joint] = field(default_factory=list)
    segments: list[Segment] = field(default_factory=list)
    sites: list[Site] = field(default_factory=list)
    source_name: str = ""
    parent: Joint | None = field(default=None, repr=False, compare=False)

    @property
    def freedom(self) -> list[float]:
        """Per-axis willingness to move, 0 (rigid) .. 1 (free): the thesis' scale (SPEC §9)."""
        s = list(self.stiffness) + [0.0] * (3 - len(self.stiffness))
        return [1.0 - min(1.0, max(0.0, float(v))) for v in s[:3]]

    @property
    def offset(self) -> np.ndarray:
        """Position relative to the parent joint in the zero pose."""
        return self.center - (self.parent.center if self.parent is not None else 0.0)

    def limits(self, axis: int) -> tuple[float, float]:
        """(lower, upper) angle about local axis 0=X, 1=Y, 2=Z; +-inf where unlimited."""
        lo = self.llimit[axis] if axis < len(self.llimit) else -np.inf
        hi = self.ulimit[axis] if axis < len(self.ulimit) else np.inf
        return float(lo), float(hi)

    def iter(self) -> Iterator[Joint]:
        """This joint and all below it, depth-first (pre-order)."""
        stack = [self]
        while stack:
            j = stack.pop()
            yield j
            stack.extend(reversed(j.children))

    def path_to_root(self) -> list[Joint]:
        """[self, parent, ..., root]."""
        out: list[Joint] = []
        j: Joint | None = self
        while j is not None:
            out.append(j)
            j = j.parent
        return out


@dataclass(eq=False)
class Humanoid:
    """A whole H-Anim figure."""

    name: str = ""
    info: list[str] = field(default_factory=list)
    version: str = ""
    roots: list[Joint] = field(default_factory=list)  # joint tree roots (normally HumanoidRoot)
    joints: list[Joint] = field(default_factory=list)  # every joint, depth-first pre-order
    segments: list[Segment] = field(default_factory=list)
    sites: list[Site] = field(default_factory=list)
    center: np.ndarray = field(default_factory=_zero3)
    translation: np.ndarray = field(default_factory=_zero3)
    rotation: np.ndarray = field(default_factory=_no_rotation)
    scale: np.ndarray = field(default_factory=_one3)
    scale_orientation: np.ndarray = field(default_factory=_no_rotation)
    path: Path | None = None
    warnings: list[str] = field(default_factory=list)

    # The H-Anim field name for the tree roots.
    @property
    def humanoid_body(self) -> list[Joint]:
        return self.roots

    @property
    def root(self) -> Joint:
        if not self.roots:
            raise KeyError(f"humanoid {self.name!r} has no joints")
        return self.roots[0]

    def iter_joints(self) -> Iterator[tuple[Joint, Joint | None]]:
        """(joint, parent) pairs, depth-first pre-order: a parent always comes first."""
        for r in self.roots:
            for j in r.iter():
                yield j, j.parent

    def _index(self, attr: str) -> dict[str, object]:
        """name -> item, plus lower-cased names as a last resort for odd spellings."""
        cache = self.__dict__.setdefault("_name_cache", {})
        items = getattr(self, attr)
        key = (attr, len(items))
        if key not in cache:
            idx: dict[str, object] = {}
            for x in items:
                idx.setdefault(x.name.lower(), x)
            for x in items:
                idx[x.name] = x
            cache[key] = idx
        return cache[key]

    @staticmethod
    def _keys(name: str, joint: bool) -> list[str]:
        keys = [name]
        if joint:
            keys.append(canonical_name(name))
        keys.append(canonical_name(name, aliases=False))
        keys.extend(k.lower() for k in list(keys))
        return keys

    def joint(self, name: str) -> Joint:
        """The joint named ``name`` in any accepted spelling; KeyError if there is none."""
        idx = self._index("joints")
        for key in self._keys(name, True):
            if key in idx:
                return idx[key]  # type: ignore[return-value]
        raise KeyError(f"humanoid {self.name!r} has no joint {name!r}")

    def has_joint(self, name: str) -> bool:
        try:
            self.joint(name)
        except KeyError:
            return False
        return True

    def segment(self, name: str) -> Segment:
        idx = self._index("segments")
        for key in self._keys(name, False):
            if key in idx:
                return idx[key]  # type: ignore[return-value]
        raise KeyError(f"humanoid {self.name!r} has no segment {name!r}")

    def site(self, name: str) -> Site:
        """The site named ``name``; its ``.position`` is absolute in the zero pose."""
        idx = self._index("sites")
        for key in self._keys(name, False):
            if key in idx:
                return idx[key]  # type: ignore[return-value]
        raise KeyError(f"humanoid {self.name!r} has no site {name!r}")

    def site_position(self, name: str) -> np.ndarray:
        """Absolute position (humanoid frame, zero pose) of a site."""
        return self.site(name).position.copy()

    def joint_names(self) -> list[str]:
        return [j.name for j in self.joints]

    def meshes(self) -> Iterator[tuple[Segment, Mesh]]:
        for s in self.segments:
            for m in s.meshes:
                yield s, m

    @property
    def triangle_count(self) -> int:
        return sum(s.triangle_count for s in self.segments)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) corners of all geometry; of the joint centres when there is none."""
        pts = [m.positions for _, m in self.meshes() if len(m.positions)]
        if not pts:
            pts = [np.array([j.center for j in self.joints]).reshape(-1, 3)]
        allp = np.concatenate(pts).astype(np.float64)
        if not len(allp):
            return np.zeros(3), np.zeros(3)
        return allp.min(axis=0), allp.max(axis=0)
