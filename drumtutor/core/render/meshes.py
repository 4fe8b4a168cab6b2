"""Triangle meshes built from simple solids: lathes (drums, cymbals, discs), boxes, tubes,
spheres and extruded polygons (pedal boards). Kept lean: the whole scene with the drummer
should stay near 20-30k triangles so llvmpipe draws it at 60 fps.

All meshes are in metres, Y up. Normals point outward; the shader lights both sides, so
a wrong winding never shows as a black face.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass
class Mesh:
    """positions (N,3) float32, normals (N,3) float32 unit, triangles (M,3) uint32."""

    positions: np.ndarray
    normals: np.ndarray
    triangles: np.ndarray

    def __post_init__(self) -> None:
        self.positions = np.ascontiguousarray(self.positions, dtype=np.float32).reshape(-1, 3)
        self.normals = np.ascontiguousarray(self.normals, dtype=np.float32).reshape(-1, 3)
        self.triangles = np.ascontiguousarray(self.triangles, dtype=np.uint32).reshape(-1, 3)

    @property
    def triangle_count(self) -> int:
        return int(self.triangles.shape[0])

    def transformed(self, matrix: np.ndarray) -> Mesh:
        """This mesh moved by a 4x4 rigid (or mirroring) matrix."""
        m = np.asarray(matrix, dtype=np.float64)
        pos = self.positions @ m[:3, :3].T + m[:3, 3]
        # Normals go through the inverse transpose so a non-uniform scale stays correct.
        nm = np.linalg.inv(m[:3, :3]).T
        nrm = self.normals @ nm.T
        nrm /= np.maximum(np.linalg.norm(nrm, axis=1, keepdims=True), 1e-12)
        tris = self.triangles
        if np.linalg.det(m[:3, :3]) < 0:  # a mirror flips the winding
            tris = tris[:, ::-1]
        return Mesh(pos, nrm, tris)

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        return self.positions.min(axis=0), self.positions.max(axis=0)


def merge(meshes: Sequence[Mesh]) -> Mesh:
    """One mesh holding all of ``meshes`` (indices re-based)."""
    meshes = [m for m in meshes if m.triangle_count]
    if not meshes:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)))
    offsets = np.cumsum([0] + [len(m.positions) for m in meshes[:-1]])
    return Mesh(
        np.concatenate([m.positions for m in meshes]),
        np.concatenate([m.normals for m in meshes]),
        np.concatenate([m.triangles + o for m, o in zip(meshes, offsets, strict=True)]),
    )


# ---------------------------------------------------------------- solids of revolution

def lathe(profile: Sequence[tuple[float, float]], segments: int = 32,
          smooth: bool = False) -> Mesh:
    """Revolve a profile of (radius, y) points about the Y axis.

    The profile is walked so that its outside lies to the right of the walking direction
    (e.g. bottom centre -> bottom rim -> top rim -> top centre for a closed cylinder).
    ``smooth=False`` gives every profile edge its own normal (crisp rims, flat heads);
    ``smooth=True`` averages normals at shared profile points (cymbal bows)."""
    prof = np.asarray(profile, dtype=np.float64)
    if len(prof) < 2:
        raise ValueError("a lathe profile needs at least two points")
    ang = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    c, s = np.cos(ang), np.sin(ang)
    d = np.diff(prof, axis=0)
    edge_n = np.stack([d[:, 1], -d[:, 0]], axis=1)
    edge_n /= np.maximum(np.linalg.norm(edge_n, axis=1, keepdims=True), 1e-12)

    def ring(r: float, y: float, nr: float, ny: float) -> tuple[np.ndarray, np.ndarray]:
        p = np.stack([r * c, np.full(segments, y), r * s], axis=1)
        n = np.stack([nr * c, np.full(segments, ny), nr * s], axis=1)
        return p, n

    pos: list[np.ndarray] = []
    nrm: list[np.ndarray] = []
    tris: list[np.ndarray] = []
    i = np.arange(segments)
    j = (i + 1) % segments

    def quad_strip(a0: int, b0: int) -> np.ndarray:
        # ring a then ring b; two triangles per segment, wound outward.
        return np.concatenate([
            np.stack([a0 + i, b0 + i, a0 + j], axis=1),
            np.stack([a0 + j, b0 + i, b0 + j], axis=1),
        ])

    count = 0
    if smooth:
        pn = np.zeros((len(prof), 2))
        pn[:-1] += edge_n
        pn[1:] += edge_n
        pn /= np.maximum(np.linalg.norm(pn, axis=1, keepdims=True), 1e-12)
        for (r, y), (nr, ny) in zip(prof, pn, strict=True):
            p, n = ring(r, y, nr, ny)
            pos.append(p)
            nrm.append(n)
        for k in range(len(prof) - 1):
            if prof[k, 0] <= 1e-9 and prof[k + 1, 0] <= 1e-9:
                continue
            tris.append(quad_strip(k * segments, (k + 1) * segments))
    else:
        for k in range(len(prof) - 1):
            (r0, y0), (r1, y1) = prof[k], prof[k + 1]
            if r0 <= 1e-9 and r1 <= 1e-9:
                continue
            nr, ny = edge_n[k]
            p0, n0 = ring(r0, y0, nr, ny)
            p1, n1 = ring(r1, y1, nr, ny)
            pos += [p0, p1]
            nrm += [n0, n1]
            tris.append(quad_strip(count, count + segments))
            count += 2 * segments
    return Mesh(np.concatenate(pos), np.concatenate(nrm), np.concatenate(tris))


def _drop_degenerate(mesh: Mesh) -> Mesh:
    """Remove zero-area triangles (the lathe makes some at the axis)."""
    p = mesh.positions.astype(np.float64)
    t = mesh.triangles
    area = np.linalg.norm(np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]]), axis=1)
    return Mesh(mesh.positions, mesh.normals, t[area > 1e-12])


def disc(radius: float, y: float = 0.0, segments: int = 32, up: bool = True,
         inner_radius: float = 0.0) -> Mesh:
    """A flat disc (or annulus) in the XZ plane at height y, facing +Y (or -Y)."""
    prof = [(radius, y), (inner_radius, y)] if up else [(inner_radius, y), (radius, y)]
    return _drop_degenerate(lathe(prof, segments))


def cylinder(radius: float, y0: float, y1: float, segments: int = 24,
             caps: bool = True) -> Mesh:
    """A closed (or open) cylinder along Y from y0 to y1."""
    prof = [(0.0, y0), (radius, y0), (radius, y1), (0.0, y1)] if caps else \
        [(radius, y0), (radius, y1)]
    return _drop_degenerate(lathe(prof, segments))


def drum_parts(diameter: float, depth: float, segments: int = 32) -> dict[str, Mesh]:
    """A drum in its local frame: batter head at y=0 facing +Y, resonant head at
    y=-depth, shell between, a hoop around each head. Keys: shell, heads, hoops."""
    r = diameter / 2.0
    hoop_w = max(0.006, 0.012 * diameter)   # hoop stands out from the shell
    hoop_h = max(0.010, 0.04 * depth)
    shell = lathe([(r, -depth + hoop_h * 0.5), (r, -hoop_h * 0.5)], segments)
    heads = merge([
        disc(r * 0.995, 0.0, segments, up=True),
        disc(r * 0.995, -depth, segments, up=False),
    ])
    hoops = []
    for top in (0.0, -depth):
        sign = 1.0 if top == 0.0 else -1.0
        lo, hi = (top - hoop_h, top + 0.004) if sign > 0 else (top - 0.004, top + hoop_h)
        hoops.append(_drop_degenerate(lathe(
            [(r * 0.995, lo), (r + hoop_w, lo), (r + hoop_w, hi), (r * 0.995, hi)], segments)))
    return {"shell": shell, "heads": heads, "hoops": merge(hoops)}


def lugs(diameter: float, depth: float, count: int = 8) -> Mesh:
    """Small tension-rod casings around a shell: the drum reads as a drum, not a tin."""
    r = diameter / 2.0
    size = np.array([0.014, max(0.03, min(0.6 * depth, 0.09)), 0.014])
    out = []
    for k in range(count):
        a = 2.0 * np.pi * (k + 0.5) / count
        m = np.eye(4)
        m[:3, :3] = rot_y(-a)
        m[:3, 3] = [np.cos(a) * (r + 0.006), -depth / 2.0, np.sin(a) * (r + 0.006)]
        out.append(box(size).transformed(m))
    return merge(out)


def cymbal(diameter: float, thickness: float = 0.003, bell_diameter: float | None = None,
           bell_height: float | None = None, bow_drop: float | None = None,
           segments: int = 40, flip: bool = False, china: bool = False) -> Mesh:
    """A cymbal centred on the origin, its bow in the XZ plane: a bell on top, a bow
    falling gently to the edge, some thickness (exaggerated a little so it reads on
    screen). ``flip`` turns it upside down (the bottom hi-hat cymbal); ``china`` turns the
    edge up."""
    r = diameter / 2.0
    rb = (bell_diameter if bell_diameter is not None else 0.22 * diameter) / 2.0
    hb = bell_height if bell_height is not None else 0.05 * diameter
    drop = bow_drop if bow_drop is not None else 0.045 * diameter
    th = max(thickness, 0.0025)
    hole = 0.006
    # Top surface from the hole outward: bell dome, shoulder, bow; y at the bow base = 0.
    top = [
        (hole, hb), (0.55 * rb, hb * 0.96), (0.85 * rb, hb * 0.70), (rb, hb * 0.30),
        (1.15 * rb, hb * 0.08),
    ]
    n_bow = 4
    for k in range(1, n_bow + 1):
        f = k / n_bow
        rr = 1.15 * rb + (r - 1.15 * rb) * f
        y = hb * 0.08 * (1 - f) - drop * (f ** 1.3)
        if china and f > 0.7:  # a china's edge turns up
            y += 2.2 * drop * ((f - 0.7) / 0.3) ** 1.5
        top.append((rr, y))
    bottom = [(rr, y - th) for rr, y in top]
    # Top and bottom sheets smooth, the rim between them crisp. Walked so the outside
    # lies to the right: the top sheet from the edge inward, the bottom sheet outward,
    # the rim upward.
    top_mesh = lathe(top[::-1], segments, smooth=True)
    bot_mesh = lathe(bottom, segments, smooth=True)
    rim = lathe([bottom[-1], top[-1]], segments)
    mesh = merge([top_mesh, rim, bot_mesh])
    if flip:
        f = np.diag([1.0, -1.0, 1.0, 1.0])
        mesh = mesh.transformed(f)
    return mesh


# ---------------------------------------------------------------- boxes, tubes, spheres

def box(size: Sequence[float], center: Sequence[float] = (0.0, 0.0, 0.0)) -> Mesh:
    """An axis-aligned box with flat faces (24 vertices, 12 triangles)."""
    hx, hy, hz = (float(v) / 2.0 for v in size)
    cx, cy, cz = (float(v) for v in center)
    pos, nrm, tris = [], [], []
    faces = [
        ((1, 0, 0), (0, 1, 0), (0, 0, 1)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
        ((0, 1, 0), (0, 0, 1), (1, 0, 0)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
        ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (0, 1, 0), (1, 0, 0)),
    ]
    h = np.array([hx, hy, hz])
    for n, u, v in faces:
        n, u, v = np.array(n, float), np.array(u, float), np.array(v, float)
        base = len(pos)
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos.append(h * (n + a * u + b * v) + (cx, cy, cz))
            nrm.append(n)
        tris += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return Mesh(np.array(pos), np.array(nrm), np.array(tris))


def frame_from_axis(axis: np.ndarray) -> np.ndarray:
    """A rotation whose +Y column is ``axis`` (unit), the other two any orthonormal pair."""
    y = axis / max(np.linalg.norm(axis), 1e-12)
    helper = np.array([1.0, 0.0, 0.0]) if abs(y[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    x = np.cross(y, helper)
    x /= np.linalg.norm(x)
    z = np.cross(x, y)
    return np.stack([x, y, z], axis=1)


def tube(p0: Sequence[float], p1: Sequence[float], radius: float, segments: int = 10,
         caps: bool = True) -> Mesh:
    """A cylinder of ``radius`` from point p0 to point p1 (stand tubes, booms, legs)."""
    a = np.asarray(p0, dtype=np.float64)
    b = np.asarray(p1, dtype=np.float64)
    length = float(np.linalg.norm(b - a))
    if length < 1e-6:
        return Mesh(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)))
    m = np.eye(4)
    m[:3, :3] = frame_from_axis(b - a)
    m[:3, 3] = a
    return cylinder(radius, 0.0, length, segments, caps).transformed(m)


def sphere(radius: float, rings: int = 6, segments: int = 10,
           center: Sequence[float] = (0.0, 0.0, 0.0)) -> Mesh:
    """A low-poly UV sphere."""
    th = np.linspace(0.0, np.pi, rings + 1)
    prof = [(radius * np.sin(t) + 0.0, -radius * np.cos(t)) for t in th]
    prof[0] = (0.0, -radius)
    prof[-1] = (0.0, radius)
    m = np.eye(4)
    m[:3, 3] = center
    return _drop_degenerate(lathe(prof, segments, smooth=True)).transformed(m)


def prism(polygon_xz: Sequence[tuple[float, float]], y0: float, y1: float) -> Mesh:
    """A flat polygon (convex or star-shaped about its first point's fan, given
    counter-clockwise seen from above) extruded from y0 to y1: pedal footboards, bases."""
    poly = np.asarray(polygon_xz, dtype=np.float64)
    n = len(poly)
    if n < 3:
        raise ValueError("a prism needs a polygon of at least three points")
    pos, nrm, tris = [], [], []
    for y, up in ((y1, 1.0), (y0, -1.0)):
        base = len(pos)
        for x, z in poly:
            pos.append((x, y, z))
            nrm.append((0.0, up, 0.0))
        for k in range(1, n - 1):
            tris.append((base, base + k, base + k + 1) if up < 0 else (base, base + k + 1, base + k))
    for k in range(n):
        (x0, z0), (x1, z1) = poly[k], poly[(k + 1) % n]
        e = np.array([x1 - x0, z1 - z0])
        nx, nz = e[1], -e[0]
        ln = max(np.hypot(nx, nz), 1e-12)
        base = len(pos)
        for x, z, y in ((x0, z0, y0), (x1, z1, y0), (x1, z1, y1), (x0, z0, y1)):
            pos.append((x, y, z))
            nrm.append((nx / ln, 0.0, nz / ln))
        tris += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    return Mesh(np.array(pos), np.array(nrm), np.array(tris))


# ---------------------------------------------------------------- small matrix helpers

def rot_x(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=np.float64)


def rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], dtype=np.float64)


def rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], dtype=np.float64)


def translate(v: Sequence[float]) -> np.ndarray:
    m = np.eye(4)
    m[:3, 3] = v
    return m


def affine(rotation: np.ndarray, translation: Sequence[float]) -> np.ndarray:
    m = np.eye(4)
    m[:3, :3] = rotation
    m[:3, 3] = translation
    return m
