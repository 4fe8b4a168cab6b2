"""The parallel IK skeleton (SPEC §9): the humanoid's joint tree as flat numpy arrays.

The solvers in ``drumtutor.core.ik`` read only these arrays.  Conventions:

* ``parent[j]`` (int32) is the index of j's parent, -1 for a root; parents come before
  their children.
* ``offset[j]`` is j's centre relative to its parent's centre in the zero pose (for a root:
  its absolute centre in the humanoid frame).  In the zero pose every joint frame is aligned
  with the humanoid frame (H-Anim), so offsets are plain centre differences.
* A pose is ``angles (J, 3)``: Euler angles about local X, Y, Z, applied Z, X, Y
  (see ``drumtutor.core.ik.fk``).
* ``llimit``/``ulimit (J, 3)`` per axis X, Y, Z in radians, +-inf where absent.
* ``stiffness (J, 3)`` per axis on the thesis's scale: 0 rigid .. 1 free (SPEC §9).  This is
  H-Anim's ``1 - stiffness`` (``drumtutor.core.hanim.model.Joint.freedom``).
* Effectors (H-Anim sites, or any named point) are ``(joint index, local offset)``.
"""
from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from drumtutor.core.ik import fk

if TYPE_CHECKING:
    from drumtutor.core.hanim.model import Humanoid

# The joints the thesis kept (SPEC §9): wrists, elbows, shoulders, ankles, knees, hips,
# pelvis, top back vertebra, first neck vertebra.  Names are H-Anim 1.1; the first name of
# each group found in the humanoid is used.
THESIS_JOINTS: tuple[tuple[str, ...], ...] = (
    ("HumanoidRoot",),
    ("sacroiliac",),
    tuple(f"vt{i}" for i in range(1, 13)) + tuple(f"vl{i}" for i in range(1, 6)),
    tuple(f"vc{i}" for i in range(1, 8)) + ("skullbase",),
    ("l_shoulder",),
    ("l_elbow",),
    ("l_wrist",),
    ("r_shoulder",),
    ("r_elbow",),
    ("r_wrist",),
    ("l_hip",),
    ("l_knee",),
    ("l_ankle",),
    ("r_hip",),
    ("r_knee",),
    ("r_ankle",),
)


@dataclass(frozen=True, eq=False)
class Chain:
    """The joints an IK solve may move: the path from ``base`` down to the effector's joint.

    ``joints`` (int32) runs base first; the effector is the point ``eff_offset`` in the frame
    of ``joints[-1]``.
    """

    base: str
    effector: str
    joints: np.ndarray
    eff_offset: np.ndarray

    @property
    def eff_joint(self) -> int:
        return int(self.joints[-1])

    def __len__(self) -> int:
        return int(self.joints.shape[0])


@dataclass(eq=False)
class Skeleton:
    """Flat-array joint tree; see the module docstring for the conventions."""

    names: list[str]
    parent: np.ndarray  # int32 (J,)
    offset: np.ndarray  # float64 (J, 3)
    llimit: np.ndarray  # float64 (J, 3)
    ulimit: np.ndarray  # float64 (J, 3)
    stiffness: np.ndarray  # float64 (J, 3), 0 rigid .. 1 free
    rest: np.ndarray  # float64 (J, 3): the rest pose (solve-from-rest starts here)
    site_names: list[str] = field(default_factory=list)
    site_joint: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int32))
    site_offset: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    warnings: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        n = len(self.names)
        self.parent = np.ascontiguousarray(self.parent, dtype=np.int32).reshape(n)
        for attr in ("offset", "llimit", "ulimit", "stiffness", "rest"):
            setattr(self, attr, np.ascontiguousarray(getattr(self, attr), np.float64).reshape(n, 3))
        self.site_joint = np.ascontiguousarray(self.site_joint, dtype=np.int32).reshape(-1)
        self.site_offset = np.ascontiguousarray(self.site_offset, np.float64).reshape(-1, 3)
        if len(set(self.names)) != n:
            raise ValueError("joint names must be unique")
        for j, p in enumerate(self.parent):
            if not -1 <= p < j:
                raise ValueError(f"joint {self.names[j]!r}: parent index {p} must come before it")
        if np.any(self.llimit > self.ulimit):
            bad = int(np.argwhere(self.llimit > self.ulimit)[0, 0])
            raise ValueError(f"joint {self.names[bad]!r}: llimit above ulimit")
        if np.any((self.stiffness < 0) | (self.stiffness > 1)):
            raise ValueError("stiffness must lie in 0..1")
        if len(self.site_names) != self.site_joint.shape[0]:
            raise ValueError("site_names and site_joint differ in length")
        self.rest = self.clamp(self.rest)
        self._index = {nm: i for i, nm in enumerate(self.names)}
        self._site_index = {nm: i for i, nm in enumerate(self.site_names)}

    # ----------------------------------------------------------------- construction

    @classmethod
    def from_joints(
        cls,
        joints: Sequence[Mapping[str, object]],
        sites: Mapping[str, tuple[str, Sequence[float]]] | None = None,
    ) -> Skeleton:
        """Build from plain dicts, parents listed before children.

        Each joint: ``name``, ``parent`` (name or None), ``center`` (absolute, zero pose),
        optional ``llimit``/``ulimit``/``stiffness`` (3 values each, X Y Z; limits in
        radians, stiffness 0 rigid .. 1 free) and ``rest`` (3 angles).
        ``sites``: ``{name: (joint name, absolute position in the zero pose)}``.
        """
        names = [str(j["name"]) for j in joints]
        index = {nm: i for i, nm in enumerate(names)}
        n = len(names)
        parent = np.full(n, -1, np.int32)
        centers = np.zeros((n, 3))
        lo = np.full((n, 3), -np.inf)
        hi = np.full((n, 3), np.inf)
        stiff = np.ones((n, 3))
        rest = np.zeros((n, 3))
        for i, j in enumerate(joints):
            p = j.get("parent")
            if p is not None:
                if p not in index or index[p] >= i:
                    raise ValueError(f"joint {names[i]!r}: parent {p!r} must be listed before it")
                parent[i] = index[p]
            centers[i] = np.asarray(j.get("center", (0.0, 0.0, 0.0)), np.float64)
            if j.get("llimit") is not None:
                lo[i] = np.asarray(j["llimit"], np.float64)
            if j.get("ulimit") is not None:
                hi[i] = np.asarray(j["ulimit"], np.float64)
            if j.get("stiffness") is not None:
                stiff[i] = np.asarray(j["stiffness"], np.float64)
            if j.get("rest") is not None:
                rest[i] = np.asarray(j["rest"], np.float64)
        offset = centers.copy()
        has_parent = parent >= 0
        offset[has_parent] -= centers[parent[has_parent]]
        site_names: list[str] = []
        site_joint: list[int] = []
        site_off: list[np.ndarray] = []
        for sname, (jname, pos) in (sites or {}).items():
            if jname not in index:
                raise ValueError(f"site {sname!r}: unknown joint {jname!r}")
            site_names.append(sname)
            site_joint.append(index[jname])
            site_off.append(np.asarray(pos, np.float64) - centers[index[jname]])
        return cls(
            names=names,
            parent=parent,
            offset=offset,
            llimit=lo,
            ulimit=hi,
            stiffness=stiff,
            rest=rest,
            site_names=site_names,
            site_joint=np.array(site_joint, np.int32),
            site_offset=np.array(site_off).reshape(-1, 3),
        )

    @classmethod
    def from_humanoid(cls, h: Humanoid, joints: Iterable[str] | str | None = None) -> Skeleton:
        """The IK skeleton of a loaded humanoid (``drumtutor.core.hanim.model.Humanoid``).

        ``joints``: None keeps every joint; ``"thesis"`` keeps the thesis's reduced set
        (``THESIS_JOINTS``, those present); or an iterable of joint names to keep.  Removed
        joints stay at angle zero: their offsets fold into their kept descendants and their
        sites move to the nearest kept ancestor, so the zero pose is unchanged.
        Stiffness is H-Anim's turned round (``Joint.freedom``): H-Anim's default ``0 0 0``
        is free on every axis.
        """
        warnings: list[str] = []
        specs: list[dict[str, object]] = []
        for j, p in h.iter_joints():
            lo = [j.limits(a)[0] for a in range(3)]
            hi = [j.limits(a)[1] for a in range(3)]
            lo_c = [min(a, b) for a, b in zip(lo, hi)]
            hi_c = [max(a, b) for a, b in zip(lo, hi)]
            if lo_c != lo:
                warnings.append(f"joint {j.name}: llimit above ulimit on some axis; swapped")
            rot = np.asarray(j.limit_orientation, np.float64)
            if rot.shape == (4,) and abs(rot[3]) > 1e-9 and (j.llimit or j.ulimit):
                warnings.append(
                    f"joint {j.name}: limitOrientation is not supported; limits taken about "
                    "the joint's own axes"
                )
            specs.append(
                {
                    "name": j.name,
                    "parent": p.name if p is not None else None,
                    "center": np.asarray(j.center, np.float64),
                    "llimit": lo_c,
                    "ulimit": hi_c,
                    "stiffness": j.freedom,
                }
            )
        sites: dict[str, tuple[str, Sequence[float]]] = {}
        for s in h.sites:
            owner = s.joint if s.joint is not None else (
                s.segment.joint if s.segment is not None else None
            )
            if owner is None:
                warnings.append(f"site {s.name}: attached to no joint; ignored")
                continue
            sites[s.name] = (owner.name, np.asarray(s.position, np.float64))
        skel = cls.from_joints(specs, sites)
        skel.warnings.extend(warnings)
        if joints is None:
            return skel
        if isinstance(joints, str):
            if joints != "thesis":
                raise ValueError(f"unknown joint set {joints!r}")
            keep = []
            for group in THESIS_JOINTS:
                for nm in group:
                    if nm in skel._index:
                        keep.append(nm)
                        break
            return skel.reduced(keep)
        return skel.reduced(list(joints))

    def reduced(self, keep: Iterable[str]) -> Skeleton:
        """A skeleton with only the joints ``keep`` (any order; unknown names raise).

        A kept joint's parent becomes its nearest kept ancestor, with the removed joints'
        offsets folded into its own; a site on a removed joint moves to the nearest kept
        ancestor.  Every point keeps its zero-pose position.
        """
        keep_set = set(keep)
        unknown = keep_set - set(self.names)
        if unknown:
            raise ValueError(f"unknown joints: {', '.join(sorted(unknown))}")
        centers = self.zero_centers()
        old_to_new = np.full(len(self.names), -1, np.int32)
        kept = [i for i, nm in enumerate(self.names) if nm in keep_set]
        for new, old in enumerate(kept):
            old_to_new[old] = new

        def kept_ancestor(j: int) -> int:
            j = int(self.parent[j])
            while j >= 0 and old_to_new[j] < 0:
                j = int(self.parent[j])
            return j

        parent = np.full(len(kept), -1, np.int32)
        offset = np.zeros((len(kept), 3))
        for new, old in enumerate(kept):
            anc = kept_ancestor(old)
            if anc >= 0:
                parent[new] = old_to_new[anc]
                offset[new] = centers[old] - centers[anc]
            else:
                offset[new] = centers[old]
        site_names: list[str] = []
        site_joint: list[int] = []
        site_off: list[np.ndarray] = []
        for s, nm in enumerate(self.site_names):
            j = int(self.site_joint[s])
            absolute = centers[j] + self.site_offset[s]
            if old_to_new[j] < 0:
                j = kept_ancestor(j)
                if j < 0:
                    continue
            site_names.append(nm)
            site_joint.append(int(old_to_new[j]))
            site_off.append(absolute - centers[j])
        return Skeleton(
            names=[self.names[i] for i in kept],
            parent=parent,
            offset=offset,
            llimit=self.llimit[kept],
            ulimit=self.ulimit[kept],
            stiffness=self.stiffness[kept],
            rest=self.rest[kept],
            site_names=site_names,
            site_joint=np.array(site_joint, np.int32),
            site_offset=np.array(site_off).reshape(-1, 3),
            warnings=list(self.warnings),
        )

    # ----------------------------------------------------------------- queries

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        """Index of a joint; KeyError naming the skeleton's joints when unknown."""
        try:
            return self._index[name]
        except KeyError:
            raise KeyError(f"no joint {name!r} in the IK skeleton") from None

    def has_joint(self, name: str) -> bool:
        return name in self._index

    def has_site(self, name: str) -> bool:
        return name in self._site_index

    def site(self, name: str) -> tuple[int, np.ndarray]:
        """(joint index, local offset) of a site."""
        try:
            s = self._site_index[name]
        except KeyError:
            raise KeyError(f"no site {name!r} in the IK skeleton") from None
        return int(self.site_joint[s]), self.site_offset[s].copy()

    def zero_centers(self) -> np.ndarray:
        """Joint centres in the zero pose (humanoid frame): cumulative offsets."""
        c = np.empty_like(self.offset)
        for j, p in enumerate(self.parent):
            c[j] = self.offset[j] + (c[p] if p >= 0 else 0.0)
        return c

    def chain(self, base: str, effector: str) -> Chain:
        """The chain from joint ``base`` down to ``effector`` (a site or a joint name).

        The base must be the effector's joint or one of its ancestors (the part above the
        base stays fixed while solving).
        """
        if effector in self._site_index:
            ej, eoff = self.site(effector)
        else:
            ej, eoff = self.index(effector), np.zeros(3)
        b = self.index(base)
        path = [ej]
        while path[-1] != b:
            p = int(self.parent[path[-1]])
            if p < 0:
                raise ValueError(f"joint {base!r} is not above effector {effector!r}")
            path.append(p)
        return Chain(base, effector, np.array(path[::-1], np.int32), eoff)

    def clamp(self, angles: np.ndarray) -> np.ndarray:
        """The pose with every angle inside its limits."""
        return np.clip(np.asarray(angles, np.float64), self.llimit, self.ulimit)

    def within_limits(self, angles: np.ndarray, eps: float = 1e-9) -> bool:
        a = np.asarray(angles)
        return bool(np.all(a >= self.llimit - eps) and np.all(a <= self.ulimit + eps))

    def zero_pose(self) -> np.ndarray:
        return np.zeros((len(self.names), 3))

    def forward(
        self, angles: np.ndarray | None = None, root: RootTransform | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """World ``(pos (J, 3), rot (J, 3, 3))`` of every joint for a pose (zero pose default)."""
        a = self.zero_pose() if angles is None else angles
        r = root or RootTransform()
        return fk.forward(self.parent, self.offset, a, r.rotation, r.position)

    def site_positions(
        self, angles: np.ndarray | None = None, root: RootTransform | None = None
    ) -> dict[str, np.ndarray]:
        """World position of every site for a pose."""
        pos, rot = self.forward(angles, root)
        return {
            nm: pos[j] + rot[j] @ self.site_offset[s]
            for s, (nm, j) in enumerate(zip(self.site_names, self.site_joint))
        }

    def effector_position(
        self, chain: Chain, angles: np.ndarray, root: RootTransform | None = None
    ) -> np.ndarray:
        pos, rot = self.forward(angles, root)
        j = chain.eff_joint
        return pos[j] + rot[j] @ chain.eff_offset

    def pose_dict(self, angles: np.ndarray) -> dict[str, np.ndarray]:
        """``{joint name: (ax, ay, az)}`` -- for copying a solved pose back to the humanoid."""
        a = np.asarray(angles, np.float64)
        return {nm: a[i].copy() for i, nm in enumerate(self.names)}


@dataclass
class RootTransform:
    """Places the humanoid frame in the world: ``x_world = rotation @ x + position``."""

    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        self.rotation = np.ascontiguousarray(self.rotation, np.float64).reshape(3, 3)
        self.position = np.ascontiguousarray(self.position, np.float64).reshape(3)

    def matrix(self) -> np.ndarray:
        """The 4x4 homogeneous matrix."""
        m = np.eye(4)
        m[:3, :3] = self.rotation
        m[:3, 3] = self.position
        return m
