"""Geometry helpers: polygon triangulation, outward orientation, vertex normals, primitives.

All functions work on plain numpy arrays; ``build`` turns VRML nodes into calls here.
"""
from __future__ import annotations

import math

import numpy as np


class GeometryError(ValueError):
    """Bad geometry data (e.g. an index out of range); the caller adds file and position."""


# ---------------------------------------------------------------------------------------
# Triangulation


def _newell(poly: np.ndarray) -> np.ndarray:
    """Newell's normal of a (possibly non-planar) polygon, unnormalised."""
    nxt = np.roll(poly, -1, axis=0)
    return np.array([
        np.sum((poly[:, 1] - nxt[:, 1]) * (poly[:, 2] + nxt[:, 2])),
        np.sum((poly[:, 2] - nxt[:, 2]) * (poly[:, 0] + nxt[:, 0])),
        np.sum((poly[:, 0] - nxt[:, 0]) * (poly[:, 1] + nxt[:, 1])),
    ])


def _ear_clip(pts2: np.ndarray) -> list[tuple[int, int, int]]:
    """Ear clipping of a simple 2D polygon given counter-clockwise; indices into pts2."""
    idx = list(range(len(pts2)))
    out: list[tuple[int, int, int]] = []

    def cross(o: int, a: int, b: int) -> float:
        return float((pts2[a, 0] - pts2[o, 0]) * (pts2[b, 1] - pts2[o, 1])
                     - (pts2[a, 1] - pts2[o, 1]) * (pts2[b, 0] - pts2[o, 0]))

    guard = 0
    while len(idx) > 3 and guard < 10 * len(pts2) ** 2:
        guard += 1
        n = len(idx)
        clipped = False
        for k in range(n):
            a, b, c = idx[k - 1], idx[k], idx[(k + 1) % n]
            if cross(a, b, c) <= 1e-15:
                continue  # reflex or degenerate corner: not an ear
            inside = False
            for o in idx:
                if o in (a, b, c):
                    continue
                if cross(a, b, o) >= 0 and cross(b, c, o) >= 0 and cross(c, a, o) >= 0:
                    inside = True
                    break
            if not inside:
                out.append((a, b, c))
                del idx[k]
                clipped = True
                break
        if not clipped:  # self-intersecting or degenerate: finish with a fan
            break
    for k in range(1, len(idx) - 1):
        out.append((idx[0], idx[k], idx[k + 1]))
    return out


def triangulate_polygon(points: np.ndarray, poly: list[int]) -> list[tuple[int, int, int]]:
    """Triangles (vertex indices, same winding as ``poly``) covering one polygon."""
    n = len(poly)
    if n == 3:
        return [(poly[0], poly[1], poly[2])]
    pts = points[poly].astype(np.float64)
    normal = _newell(pts)
    axis = int(np.argmax(np.abs(normal)))
    if abs(normal[axis]) < 1e-20:
        return []  # degenerate (zero area)
    keep = [i for i in range(3) if i != axis]
    pts2 = pts[:, keep]
    # Make the 2D projection counter-clockwise when seen along +normal.
    if (normal[axis] < 0) != (axis == 1):
        pts2 = pts2[:, ::-1]
    e = np.roll(pts2, -1, axis=0) - pts2
    en = np.roll(e, -1, axis=0)
    if np.all(e[:, 0] * en[:, 1] - e[:, 1] * en[:, 0] > 0):  # convex: a fan will do
        return [(poly[0], poly[k], poly[k + 1]) for k in range(1, n - 1)]
    return [(poly[a], poly[b], poly[c]) for a, b, c in _ear_clip(pts2)]


def _quads(points: np.ndarray, quads: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split convex quads (K, 4) along their shorter diagonal, vectorised.

    Returns (triangles, mask of the quads that are not convex and need ear clipping).
    """
    p = points[quads].astype(np.float64)  # (K, 4, 3)
    nxt = np.roll(p, -1, axis=1)
    normal = np.stack([
        np.sum((p[..., 1] - nxt[..., 1]) * (p[..., 2] + nxt[..., 2]), axis=1),
        np.sum((p[..., 2] - nxt[..., 2]) * (p[..., 0] + nxt[..., 0]), axis=1),
        np.sum((p[..., 0] - nxt[..., 0]) * (p[..., 1] + nxt[..., 1]), axis=1),
    ], axis=1)
    e = nxt - p  # edge k: p[k] -> p[k+1]
    turn = np.cross(e, np.roll(e, -1, axis=1))  # turn at corner k+1
    convex = np.all(np.einsum("kij,kj->ki", turn, normal) > 0, axis=1)
    q = quads[convex]
    pc = p[convex]
    d02 = np.sum((pc[:, 0] - pc[:, 2]) ** 2, axis=1)
    d13 = np.sum((pc[:, 1] - pc[:, 3]) ** 2, axis=1)
    use02 = d02 <= d13
    t02 = np.concatenate([q[use02][:, [0, 1, 2]], q[use02][:, [0, 2, 3]]])
    t13 = np.concatenate([q[~use02][:, [0, 1, 3]], q[~use02][:, [1, 2, 3]]])
    return np.concatenate([t02, t13]).reshape(-1, 3), ~convex


def triangulate(points: np.ndarray, coord_index: np.ndarray, ccw: bool = True) -> np.ndarray:
    """Triangles (M, 3) int32 from a VRML ``coordIndex`` list (polygons ended by -1).

    The winding of the result is counter-clockwise for the front face: with ``ccw`` FALSE the
    polygons are reversed.  Triangles and convex quads are handled vectorised; other
    polygons by ear clipping in their best-fit plane.
    """
    ci = np.asarray(coord_index, dtype=np.int64).reshape(-1)
    n_pts = len(points)
    if len(ci) and (ci.max() >= n_pts or ci.min() < -1):
        bad = int(ci[(ci >= n_pts) | (ci < -1)][0])
        raise GeometryError(f"coordIndex {bad} out of range (the Coordinate has {n_pts} points)")
    ends = np.flatnonzero(ci == -1)
    starts = np.concatenate(([0], ends + 1))
    stops = np.concatenate((ends, [len(ci)]))
    lengths = stops - starts
    parts: list[np.ndarray] = []
    slow: list[int] = []
    for n in (3, 4):
        sel = np.flatnonzero(lengths == n)
        if not len(sel):
            continue
        polys = ci[starts[sel][:, None] + np.arange(n)]
        dup = np.any(polys == np.roll(polys, 1, axis=1), axis=1)
        slow.extend(sel[dup].tolist())
        polys = polys[~dup]
        if n == 3:
            parts.append(polys)
        else:
            tris, bad = _quads(points, polys)
            parts.append(tris)
            slow.extend(sel[~dup][bad].tolist())
    slow.extend(np.flatnonzero(lengths > 4).tolist())
    out: list[tuple[int, int, int]] = []
    for k in sorted(slow):
        poly = ci[starts[k]:stops[k]].tolist()
        # drop repeated consecutive vertices (and a closing repeat of the first)
        clean = [v for i, v in enumerate(poly) if i == 0 or v != poly[i - 1]]
        if len(clean) > 1 and clean[0] == clean[-1]:
            clean.pop()
        if len(clean) >= 3:
            out.extend(triangulate_polygon(points, clean))
    if out:
        parts.append(np.array(out, dtype=np.int64))
    tris = np.concatenate(parts).reshape(-1, 3) if parts else np.zeros((0, 3), np.int64)
    if not ccw:
        tris = tris[:, ::-1]
    return np.ascontiguousarray(tris, dtype=np.int32)


# ---------------------------------------------------------------------------------------
# Orientation and normals


def _face_normals(pos: np.ndarray, tris: np.ndarray) -> np.ndarray:
    p = pos.astype(np.float64)
    return np.cross(p[tris[:, 1]] - p[tris[:, 0]], p[tris[:, 2]] - p[tris[:, 0]])


def outwardness(pos: np.ndarray, tris: np.ndarray) -> float:
    """Sum over faces of area * (normal . (face centre - shape centroid)).

    For a closed mesh this is 3x its signed volume: positive when the faces point outward.
    For open meshes it still tells whether most of the surface faces away from the centre.
    """
    if not len(tris):
        return 0.0
    p = pos.astype(np.float64)
    fn = _face_normals(p, tris)  # |fn| = 2 * area
    fc = (p[tris[:, 0]] + p[tris[:, 1]] + p[tris[:, 2]]) / 3.0
    centroid = fc.mean(axis=0)
    return float(np.einsum("ij,ij->", fn, fc - centroid)) / 2.0


def orient_outward(pos: np.ndarray, tris: np.ndarray) -> tuple[np.ndarray, bool]:
    """(triangles, flipped): the triangles reversed when they face inward as a whole."""
    if not len(tris):
        return tris, False
    val = outwardness(pos, tris)
    p = pos.astype(np.float64)
    area = float(np.linalg.norm(_face_normals(p, tris), axis=1).sum()) / 2.0
    size = float(np.ptp(p, axis=0).max()) if len(p) else 0.0
    if val < -1e-6 * area * size:
        return np.ascontiguousarray(tris[:, ::-1]), True
    return tris, False


def _normalize(v: np.ndarray) -> np.ndarray:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 1e-30)


def vertex_normals(pos: np.ndarray, tris: np.ndarray, crease_angle: float = math.pi
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(positions, normals, triangles) with per-vertex normals.

    A vertex normal is the renormalised sum of the normals of the faces around it, each
    weighted by the face's angle at the vertex (so the result does not depend on how the
    polygons were cut into triangles).  Where two faces around a vertex differ by more than ``crease_angle`` the
    vertex is split, each copy averaging only the faces within the crease angle of its own
    face (VRML's creaseAngle).  ``crease_angle >= pi`` gives fully smooth normals.
    """
    pos = np.asarray(pos, dtype=np.float64)
    tris = np.asarray(tris, dtype=np.int64).reshape(-1, 3)
    if not len(tris):
        return (pos.astype(np.float32), np.zeros_like(pos, dtype=np.float32),
                tris.astype(np.int32))
    fn = _face_normals(pos, tris)
    fu = _normalize(fn)
    # Each corner contributes its face's unit normal weighted by the corner angle, so a
    # polygon split into several triangles counts as the polygon (not by triangle count).
    p = pos[tris]  # (M, 3, 3)
    e1 = _normalize(np.roll(p, -1, axis=1) - p)
    e2 = _normalize(np.roll(p, 1, axis=1) - p)
    ang = np.arccos(np.clip(np.einsum("mki,mki->mk", e1, e2), -1.0, 1.0))
    corners_v = tris.reshape(-1)
    corners_f = np.repeat(np.arange(len(tris)), 3)
    wn = (fu[:, None, :] * ang[:, :, None]).reshape(-1, 3)
    vn = np.zeros_like(pos)
    np.add.at(vn, corners_v, wn)
    vu = _normalize(vn)
    if crease_angle >= math.pi - 1e-9:
        normals = vu.copy()
        normals[np.linalg.norm(vn, axis=1) < 1e-30] = (0.0, 1.0, 0.0)
        return pos.astype(np.float32), normals.astype(np.float32), tris.astype(np.int32)
    cos_c = math.cos(crease_angle)
    # A vertex is smooth when every face around it is within crease/2 of the mean normal
    # (then every pair is within the crease angle): the common, vectorised case.
    half = math.cos(crease_angle / 2.0)
    dots = np.einsum("ij,ij->i", fu[corners_f], vu[corners_v])
    sharp_v = np.zeros(len(pos), dtype=bool)
    np.logical_or.at(sharp_v, corners_v, dots < half)
    corner_n = vu[corners_v].copy()
    sharp_corners = np.flatnonzero(sharp_v[corners_v])
    if len(sharp_corners):
        # All (corner, other corner at the same vertex) pairs of the sharp vertices; each
        # corner sums the weighted normals of the corners whose face is within the crease.
        srt = sharp_corners[np.argsort(corners_v[sharp_corners], kind="stable")]
        sv = corners_v[srt]
        _, g_start, g_count = np.unique(sv, return_index=True, return_counts=True)
        group = np.repeat(np.arange(len(g_start)), g_count)
        cnt = g_count[group]
        first = np.repeat(np.arange(len(srt)), cnt)
        within = np.arange(len(first)) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        second = np.repeat(g_start[group], cnt) + within
        fa, fb = corners_f[srt[first]], corners_f[srt[second]]
        keep = np.einsum("ij,ij->i", fu[fa], fu[fb]) >= cos_c - 1e-9
        acc = np.zeros((len(srt), 3))
        np.add.at(acc, first[keep], wn[srt[second[keep]]])
        corner_n[srt] = _normalize(acc)
    # Corners of smooth vertices keep their vertex; corners of sharp vertices sharing a
    # vertex and (nearly) the same normal become one new vertex each.
    n_v = len(pos)
    corner_id = corners_v.copy()
    new_pos = [pos]
    new_n = [vu]
    if len(sharp_corners):
        q = np.round(corner_n[sharp_corners] * 1e4).astype(np.int64)
        keys = np.column_stack([corners_v[sharp_corners], q])
        uniq, inverse = np.unique(keys, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        corner_id[sharp_corners] = n_v + inverse
        acc = np.zeros((len(uniq), 3))
        np.add.at(acc, inverse, corner_n[sharp_corners])
        new_pos.append(pos[uniq[:, 0]])
        new_n.append(_normalize(acc))
    all_pos = np.concatenate(new_pos)
    all_n = np.concatenate(new_n)
    used, remap = np.unique(corner_id, return_inverse=True)  # drop vertices no corner uses
    out_n = all_n[used]
    out_n[np.linalg.norm(out_n, axis=1) < 0.5] = (0.0, 1.0, 0.0)
    return (all_pos[used].astype(np.float32), out_n.astype(np.float32),
            remap.reshape(-1, 3).astype(np.int32))


# ---------------------------------------------------------------------------------------
# VRML primitives (Box, Sphere, Cylinder, Cone), as indexed polygons, outward, ccw.


def box(size: np.ndarray) -> tuple[np.ndarray, list[list[int]]]:
    sx, sy, sz = (float(v) / 2.0 for v in size)
    pts = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)])
    faces = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    return pts, faces


def sphere(radius: float, n_lon: int = 16, n_lat: int = 8) -> tuple[np.ndarray, list[list[int]]]:
    pts = [[0.0, radius, 0.0]]
    for i in range(1, n_lat):
        th = math.pi * i / n_lat
        for j in range(n_lon):
            ph = 2 * math.pi * j / n_lon
            pts.append([radius * math.sin(th) * math.sin(ph), radius * math.cos(th),
                        radius * math.sin(th) * math.cos(ph)])
    pts.append([0.0, -radius, 0.0])
    bottom = len(pts) - 1
    faces: list[list[int]] = []

    def ring(i: int, j: int) -> int:
        return 1 + (i - 1) * n_lon + (j % n_lon)

    for j in range(n_lon):
        faces.append([0, ring(1, j), ring(1, j + 1)])
        faces.append([bottom, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)])
    for i in range(1, n_lat - 1):
        for j in range(n_lon):
            faces.append([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)])
    return np.array(pts), faces


def cylinder(radius: float, height: float, top: bool = True, bottom: bool = True,
             side: bool = True, n: int = 16, top_radius: float | None = None
             ) -> tuple[np.ndarray, list[list[int]]]:
    """A VRML Cylinder (or a Cone with ``top_radius=0``) along Y, centred on the origin."""
    tr = radius if top_radius is None else top_radius
    h = height / 2.0
    pts = []
    for j in range(n):
        ph = 2 * math.pi * j / n
        pts.append([radius * math.sin(ph), -h, radius * math.cos(ph)])
    for j in range(n):
        ph = 2 * math.pi * j / n
        pts.append([tr * math.sin(ph), h, tr * math.cos(ph)])
    faces: list[list[int]] = []
    if side:
        for j in range(n):
            k = (j + 1) % n
            if tr > 0:
                faces.append([j, k, n + k, n + j])
            else:
                faces.append([j, k, n + j])
    if bottom:
        faces.append(list(range(n))[::-1])
    if top and tr > 0:
        faces.append(list(range(n, 2 * n)))
    return np.array(pts), faces


def fan(faces: list[list[int]]) -> np.ndarray:
    """Triangles of convex faces (the primitives' own), without the general triangulator."""
    out = [(f[0], f[k], f[k + 1]) for f in faces for k in range(1, len(f) - 1)]
    return np.array(out, dtype=np.int32).reshape(-1, 3)


def faces_to_index(faces: list[list[int]]) -> np.ndarray:
    out: list[int] = []
    for f in faces:
        out.extend(f)
        out.append(-1)
    return np.array(out, dtype=np.int64)
