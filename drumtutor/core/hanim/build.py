"""Build a ``Humanoid`` from a parsed VRML scene (H-Anim 1.0 / 1.1, any PROTO names).

Recognising the H-Anim nodes: a node is a Humanoid / Joint / Segment / Site when its type
is that name, possibly prefixed (``HAnimJoint``, ``hanim_Joint``, ``HumanoidSite``...), or
when it is an instance of a PROTO whose interface looks like it (``llimit`` /
``stiffness`` make a Joint, ``centerOfMass`` / ``mass`` a Segment, ``humanoidBody`` a
Humanoid).  Every other grouping node (Transform, Group, instances of unknown PROTOs with
``children``) is walked through with its transform applied.

The whole walk accumulates 4x4 matrices, so geometry, joint centres and sites come out in
the humanoid frame of the pose stored in the file (the zero pose when every joint rotation
is zero, as H-Anim requires).
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np

from drumtutor.core.base.errors import HanimError
from drumtutor.core.hanim import mesh as geo
from drumtutor.core.hanim.model import Humanoid, Joint, Mesh, Segment, Site, canonical_name
from drumtutor.core.hanim.vrml import Node, Scene, deep_recursion

_GROUPING = {"Group", "Transform", "Collision", "Anchor", "Billboard"}


def rotation_matrix(r: Any) -> np.ndarray:
    """3x3 matrix of a VRML axis-angle rotation (x, y, z, angle)."""
    x, y, z, a = (float(v) for v in np.asarray(r, dtype=np.float64).reshape(4))
    n = math.sqrt(x * x + y * y + z * z)
    if n < 1e-12 or a == 0.0:
        return np.eye(3)
    x, y, z = x / n, y / n, z / n
    c, s, t = math.cos(a), math.sin(a), 1.0 - math.cos(a)
    return np.array([
        [t * x * x + c, t * x * y - s * z, t * x * z + s * y],
        [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
        [t * x * z - s * y, t * y * z + s * x, t * z * z + c],
    ])


def _bad(node: Node, name: str, what: str) -> HanimError:
    return HanimError(f"{node.type}.{name} must be {what}", node.file, node.where)


def _num(node: Node, name: str, default: float) -> float:
    v = node.fields.get(name)
    if v is None:
        return default
    try:
        a = np.asarray(v, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise _bad(node, name, "a number") from None
    if len(a) != 1 or not np.isfinite(a[0]):
        raise _bad(node, name, "one number")
    return float(a[0])


def _vec(node: Node, name: str, default: tuple[float, ...]) -> np.ndarray:
    v = node.fields.get(name)
    if v is None:
        return np.array(default, dtype=np.float64)
    try:
        a = np.asarray(v, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError):
        raise _bad(node, name, f"{len(default)} numbers") from None
    if len(a) != len(default):
        raise HanimError(f"{node.type}.{name} needs {len(default)} numbers, found {len(a)}",
                         node.file, node.where)
    return a


def transform_matrix(node: Node) -> np.ndarray:
    """The VRML Transform matrix T * C * R * SR * S * -SR * -C of a Transform-like node."""
    t = _vec(node, "translation", (0, 0, 0))
    c = _vec(node, "center", (0, 0, 0))
    r = rotation_matrix(_vec(node, "rotation", (0, 0, 1, 0)))
    so = rotation_matrix(_vec(node, "scaleOrientation", (0, 0, 1, 0)))
    s = np.diag(_vec(node, "scale", (1, 1, 1)))
    m = np.eye(4)
    m[:3, :3] = r @ so @ s @ so.T
    m[:3, 3] = t + c - m[:3, :3] @ c
    return m


def _apply(m: np.ndarray, p: np.ndarray) -> np.ndarray:
    return p @ m[:3, :3].T + m[:3, 3]


def _floats(node: Node, name: str) -> list[float]:
    v = node.fields.get(name)
    if v is None:
        return []
    try:
        return [float(x) for x in np.asarray(v, dtype=np.float64).reshape(-1)]
    except (TypeError, ValueError):
        raise _bad(node, name, "a list of numbers") from None


def _text(node: Node, name: str) -> str:
    v = node.fields.get(name)
    if v is None:
        return ""
    if isinstance(v, list) and len(v) == 1:
        v = v[0]
    if isinstance(v, (Node, list)):
        raise _bad(node, name, "a string")
    return str(v)


def _children(node: Node, field: str = "children") -> list[Node]:
    """Nodes in ``field``; for PROTO instances ``children`` means the fields its body
    routes to children (e.g. ``visual`` of a ``SegmentShape`` PROTO)."""
    names: tuple[str, ...] = (field,)
    if field == "children" and node.child_fields:
        names = node.child_fields
    out: list[Node] = []
    for name in names:
        v = node.fields.get(name)
        if isinstance(v, Node):
            out.append(v)
        elif isinstance(v, list):
            out.extend(x for x in v if isinstance(x, Node))
    return out


def classify(node: Node) -> str | None:
    """'humanoid' | 'joint' | 'segment' | 'site' | 'displacer' | None."""
    t = re.sub(r"[^a-z0-9]", "", node.type.lower())
    t = re.sub(r"^(?:hanim|humanoid(?=joint|segment|site))", "", t) or t
    for kind in ("humanoid", "joint", "segment", "site", "displacer"):
        if t == kind:
            return kind
    if node.interface is None:
        return None
    iface = node.interface
    if "humanoidBody" in iface:
        return "humanoid"
    if {"llimit", "ulimit", "stiffness"} & set(iface):
        return "joint"
    if {"centerOfMass", "mass", "momentsOfInertia"} & set(iface):
        return "segment"
    return None


class _Builder:
    def __init__(self, scene: Scene, smooth: bool) -> None:
        self.scene = scene
        self.smooth = smooth
        self.warnings: list[str] = list(scene.warnings)
        self.joints: list[Joint] = []
        self.segments: list[Segment] = []
        self.sites: list[Site] = []
        self._seen: set[int] = set()

    def warn(self, node: Node, message: str) -> None:
        self.warnings.append(f"{node.file}: {node.where}: {message}")

    # ---- finding nodes ----------------------------------------------------------------
    def find(self, nodes: list[Node], kind: str) -> list[Node]:
        """Top-most nodes of ``kind`` below ``nodes`` (not descending into matches)."""
        out: list[Node] = []
        seen: set[int] = set()
        stack = list(reversed(nodes))
        while stack:
            n = stack.pop()
            if id(n) in seen:
                continue
            seen.add(id(n))
            if classify(n) == kind:
                out.append(n)
                continue
            kids = list(n.inline or [])
            for f, v in n.fields.items():
                if f == "joints" or f == "segments" or f == "sites":
                    continue
                if isinstance(v, Node):
                    kids.append(v)
                elif isinstance(v, list):
                    kids.extend(x for x in v if isinstance(x, Node))
            stack.extend(reversed(kids))
        return out

    def find_joints(self, nodes: list[Node], m: np.ndarray) -> list[tuple[Node, np.ndarray]]:
        """Top-most Joint nodes below ``nodes`` with the matrix of the Transforms above them."""
        out: list[tuple[Node, np.ndarray]] = []
        seen: set[int] = set()

        def walk(n: Node, m: np.ndarray) -> None:
            if id(n) in seen:
                return
            seen.add(id(n))
            kind = classify(n)
            if kind == "joint":
                out.append((n, m))
            elif kind is None:
                m2, kids = self.group_children(n, m)
                for k in kids:
                    walk(k, m2)

        for n in nodes:
            walk(n, m)
        return out

    # ---- joints ---------------------------------------------------------------------
    def joint(self, node: Node, m_parent: np.ndarray, parent: Joint | None) -> Joint:
        if id(node) in self._seen:
            raise HanimError("joint used twice in the hierarchy (USE of a Joint inside itself "
                             "or in two places)", node.file, node.where)
        self._seen.add(id(node))
        raw = _text(node, "name") or node.def_name or f"joint{len(self.joints)}"
        t = _vec(node, "translation", (0, 0, 0))
        c = _vec(node, "center", (0, 0, 0))
        j = Joint(
            name=canonical_name(raw),
            center=_apply(m_parent, t + c),
            translation=t,
            rotation=_vec(node, "rotation", (0, 0, 1, 0)),
            scale=_vec(node, "scale", (1, 1, 1)),
            scale_orientation=_vec(node, "scaleOrientation", (0, 0, 1, 0)),
            llimit=_floats(node, "llimit"),
            ulimit=_floats(node, "ulimit"),
            limit_orientation=_vec(node, "limitOrientation", (0, 0, 1, 0)),
            stiffness=_floats(node, "stiffness") if "stiffness" in node.fields else [0.0] * 3,
            source_name=raw,
            parent=parent,
        )
        self.joints.append(j)
        m = m_parent @ transform_matrix(node)
        for child in _children(node):
            self.joint_child(child, m, j)
        return j

    def joint_child(self, node: Node, m: np.ndarray, j: Joint) -> None:
        kind = classify(node)
        if kind == "joint":
            j.children.append(self.joint(node, m, j))
        elif kind == "segment":
            self.segment(node, m, j)
        elif kind == "site":
            self.site(node, m, j, None)
        elif kind in ("displacer", "humanoid"):
            return
        elif node.type == "Shape":
            self.implicit_segment(j).meshes.extend(self.shape(node, m))
        else:
            m2, kids = self.group_children(node, m)
            for k in kids:
                self.joint_child(k, m2, j)

    def group_children(self, node: Node, m: np.ndarray) -> tuple[np.ndarray, list[Node]]:
        """(matrix, children) of a grouping node; empty for leaves we don't draw."""
        t = node.type
        if node.inline is not None:
            return m, list(node.inline)
        if t == "Switch":
            choice = _children(node, "choice")
            which = int(_num(node, "whichChoice", -1))
            return m, [choice[which]] if 0 <= which < len(choice) else []
        if t == "LOD":
            levels = _children(node, "level")
            return m, levels[:1]
        if t == "Transform" or (t not in _GROUPING and any(
                k in node.fields for k in ("translation", "rotation", "scale", "center"))):
            return m @ transform_matrix(node), _children(node)
        return m, _children(node)

    def implicit_segment(self, j: Joint) -> Segment:
        """Geometry placed straight under a Joint goes to a segment named after it."""
        name = f"{j.name}_geometry"
        for s in j.segments:
            if s.name == name:
                return s
        s = Segment(name=name, source_name=name, joint=j)
        j.segments.append(s)
        self.segments.append(s)
        return s

    # ---- segments and sites -----------------------------------------------------------
    def segment(self, node: Node, m: np.ndarray, j: Joint) -> None:
        raw = _text(node, "name") or node.def_name or f"segment{len(self.segments)}"
        s = Segment(
            name=canonical_name(raw, aliases=False),
            mass=_num(node, "mass", 0.0),
            center_of_mass=_apply(m, _vec(node, "centerOfMass", (0, 0, 0))),
            bbox_center=_vec(node, "bboxCenter", (0, 0, 0)),
            bbox_size=_vec(node, "bboxSize", (-1, -1, -1)),
            source_name=raw,
            joint=j,
        )
        j.segments.append(s)
        self.segments.append(s)
        for child in _children(node):
            self.segment_child(child, m, s, j)

    def segment_child(self, node: Node, m: np.ndarray, s: Segment, j: Joint) -> None:
        kind = classify(node)
        if kind == "site":
            self.site(node, m, j, s)
        elif kind == "joint":  # some H-Anim 1.0 files nest joints inside segments
            j.children.append(self.joint(node, m, j))
        elif kind in ("segment",):
            self.segment(node, m, j)
        elif kind in ("displacer", "humanoid"):
            return
        elif node.type == "Shape":
            s.meshes.extend(self.shape(node, m))
        else:
            m2, kids = self.group_children(node, m)
            for k in kids:
                self.segment_child(k, m2, s, j)

    def site(self, node: Node, m: np.ndarray, j: Joint, s: Segment | None) -> None:
        raw = _text(node, "name") or node.def_name or f"site{len(self.sites)}"
        t = _vec(node, "translation", (0, 0, 0))
        site = Site(
            name=canonical_name(raw, aliases=False),
            translation=t,
            rotation=_vec(node, "rotation", (0, 0, 1, 0)),
            position=_apply(m, t),
            source_name=raw,
            segment=s,
            joint=j,
        )
        (s.sites if s is not None else j.sites).append(site)
        if s is not None:
            j.sites.append(site)
        self.sites.append(site)
        m2 = m @ transform_matrix(node)
        for child in _children(node):
            if child.type == "Shape" or classify(child) is None:
                target = s if s is not None else self.implicit_segment(j)
                self.segment_child(child, m2, target, j)

    # ---- geometry -------------------------------------------------------------------
    def shape(self, node: Node, m: np.ndarray) -> list[Mesh]:
        g = node.fields.get("geometry")
        if not isinstance(g, Node):
            return []
        try:
            if g.type == "IndexedFaceSet":
                coord = g.fields.get("coord") or g.fields.get("coordinate")
                if not isinstance(coord, Node):
                    return []
                pts = np.asarray(coord.fields.get("point", np.zeros((0, 3))), dtype=np.float64)
                pts = pts.reshape(-1, 3)
                ci = np.asarray(g.fields.get("coordIndex", []), dtype=np.int64).reshape(-1)
                tris = geo.triangulate(pts, ci, bool(g.fields.get("ccw", True)))
                crease = float(g.fields.get("creaseAngle", 0.0))
            elif g.type in ("Box", "Sphere", "Cylinder", "Cone"):
                pts, tris, crease = self.primitive(g)
            else:
                self.warn(g, f"geometry {g.type} is not drawn")
                return []
        except geo.GeometryError as exc:
            raise HanimError(str(exc), g.file, g.where) from None
        if not len(tris):
            return []
        pts_w = _apply(m, pts)
        if np.linalg.det(m[:3, :3]) < 0:  # a mirroring transform reverses the winding
            tris = np.ascontiguousarray(tris[:, ::-1])
        # Drop unused vertices so normals and bounds only see real geometry.
        used = np.unique(tris)
        remap = np.full(len(pts_w), -1, dtype=np.int64)
        remap[used] = np.arange(len(used))
        pts_w = pts_w[used]
        tris = remap[tris]
        tris, flipped = geo.orient_outward(pts_w, tris)
        if flipped:
            self.warn(g, "faces pointed inward (wrong ccw?): flipped")
        if self.smooth:
            crease = math.pi
        pos, nrm, tri = geo.vertex_normals(pts_w, tris, crease)
        mesh = Mesh(positions=pos, normals=nrm, triangles=tri, name=node.def_name or "")
        self.material(node, mesh)
        return [mesh]

    def primitive(self, g: Node) -> tuple[np.ndarray, np.ndarray, float]:
        f = g.fields
        if g.type == "Box":
            pts, faces = geo.box(_vec(g, "size", (2, 2, 2)))
            crease = 0.5
        elif g.type == "Sphere":
            pts, faces = geo.sphere(float(f.get("radius", 1.0)))
            crease = math.pi
        elif g.type == "Cylinder":
            pts, faces = geo.cylinder(float(f.get("radius", 1.0)), float(f.get("height", 2.0)),
                                      bool(f.get("top", True)), bool(f.get("bottom", True)),
                                      bool(f.get("side", True)))
            crease = 0.8
        else:
            pts, faces = geo.cylinder(float(f.get("bottomRadius", 1.0)),
                                      float(f.get("height", 2.0)), False,
                                      bool(f.get("bottom", True)), bool(f.get("side", True)),
                                      top_radius=0.0)
            crease = 0.8
        return pts, geo.fan(faces), crease

    @staticmethod
    def material(shape: Node, mesh: Mesh) -> None:
        app = shape.fields.get("appearance")
        mat = app.fields.get("material") if isinstance(app, Node) else None
        if not isinstance(mat, Node):
            return
        f = mat.fields

        def col(name: str, default: tuple[float, float, float]) -> tuple[float, float, float]:
            v = f.get(name)
            if v is None:
                return default
            a = np.asarray(v, dtype=np.float64).reshape(-1)
            return (float(a[0]), float(a[1]), float(a[2])) if len(a) == 3 else default

        mesh.diffuse = col("diffuseColor", (0.8, 0.8, 0.8))
        mesh.specular = col("specularColor", (0.0, 0.0, 0.0))
        mesh.emissive = col("emissiveColor", (0.0, 0.0, 0.0))
        mesh.ambient_intensity = float(f.get("ambientIntensity", 0.2))
        mesh.shininess = float(f.get("shininess", 0.2))
        mesh.transparency = float(f.get("transparency", 0.0))

    # ---- whole humanoid -------------------------------------------------------------
    def build(self, path: Path | None) -> Humanoid:
        file = self.scene.file
        humanoids = self.find(self.scene.roots, "humanoid")
        h = Humanoid(path=path)
        m0 = np.eye(4)
        if humanoids:
            hn = humanoids[0]
            f = hn.fields
            h.name = _text(hn, "name") or hn.def_name or (path.stem if path else "")
            info = f.get("info", [])
            h.info = [str(x) for x in (info if isinstance(info, list) else [info])
                      if not isinstance(x, Node)]
            h.version = _text(hn, "version")
            h.center = _vec(hn, "center", (0, 0, 0))
            h.translation = _vec(hn, "translation", (0, 0, 0))
            h.rotation = _vec(hn, "rotation", (0, 0, 1, 0))
            h.scale = _vec(hn, "scale", (1, 1, 1))
            h.scale_orientation = _vec(hn, "scaleOrientation", (0, 0, 1, 0))
            roots = self.find_joints(_children(hn, "humanoidBody"), m0)
            if not roots:  # H-Anim 1.0 style: only the joints list, find the top-most ones
                listed = _children(hn, "joints")
                below: set[int] = set()
                for jn in listed:
                    stack = [k for k, _ in self.find_joints(_children(jn), m0)]
                    while stack:
                        x = stack.pop()
                        below.add(id(x))
                        stack.extend(k for k, _ in self.find_joints(_children(x), m0))
                roots = [(jn, m0) for jn in listed if id(jn) not in below]
            if not roots:
                roots = self.find_joints([n for n in self.scene.roots if n is not hn], m0)
            if len(humanoids) > 1:
                self.warn(humanoids[1], "more than one Humanoid: only the first is used")
        else:
            roots = self.find_joints(self.scene.roots, m0)
            h.name = path.stem if path else "humanoid"
        if not roots:
            raise HanimError("no H-Anim Humanoid with joints found", file)
        for r, m in roots:
            h.roots.append(self.joint(r, m, None))
        h.joints = [j for r in h.roots for j in r.iter()]
        h.segments = self.segments
        h.sites = self.sites
        h.warnings = self.warnings
        names = [j.name for j in h.joints]
        if len(set(names)) != len(names):
            dup = sorted({n for n in names if names.count(n) > 1})
            h.warnings.append(f"{file}: duplicate joint names: {', '.join(dup)}")
        return h


def build_humanoid(scene: Scene, path: Path | None = None, smooth: bool = False) -> Humanoid:
    """The Humanoid described by a parsed scene.  ``smooth`` ignores creaseAngle."""
    with deep_recursion():
        return _Builder(scene, smooth).build(path)
