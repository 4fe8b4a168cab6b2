"""Triangulation, outward orientation and normals."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumtutor.core.base.errors import HanimError
from drumtutor.core.hanim import humanoid_from_string
from drumtutor.core.hanim import mesh as geo

H = "#VRML V2.0 utf8\n"


def area(pts: np.ndarray, tris: np.ndarray) -> float:
    p = pts.astype(float)
    return float(np.linalg.norm(np.cross(p[tris[:, 1]] - p[tris[:, 0]],
                                         p[tris[:, 2]] - p[tris[:, 0]]), axis=1).sum() / 2)


def test_quad_and_pentagon_triangulated() -> None:
    pts = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0],
                    [3, 0, 0], [4, 0, 0], [4.5, 1, 0], [3.5, 2, 0], [2.5, 1, 0]], float)
    tris = geo.triangulate(pts, np.array([0, 1, 2, 3, -1, 4, 5, 6, 7, 8, -1]))
    assert tris.shape == (2 + 3, 3)
    assert set(tris[:2].ravel()) == {0, 1, 2, 3}
    assert area(pts, tris[:2]) == pytest.approx(1.0)
    # pentagon area by the shoelace formula
    poly = pts[4:9, :2]
    shoelace = 0.5 * abs(np.dot(poly[:, 0], np.roll(poly[:, 1], -1))
                         - np.dot(poly[:, 1], np.roll(poly[:, 0], -1)))
    assert area(pts, tris[2:]) == pytest.approx(shoelace)
    # winding kept: every normal +Z like the input polygons
    n = np.cross(pts[tris[:, 1]] - pts[tris[:, 0]], pts[tris[:, 2]] - pts[tris[:, 0]])
    assert np.all(n[:, 2] > 0)


def test_non_convex_polygon_ear_clipped() -> None:
    # an L shape: a fan from vertex 0 would cover area outside it
    pts = np.array([[0, 0, 0], [2, 0, 0], [2, 1, 0], [1, 1, 0], [1, 2, 0], [0, 2, 0]], float)
    for start in range(6):
        order = [(start + k) % 6 for k in range(6)]
        tris = geo.triangulate(pts, np.array([*order, -1]))
        assert len(tris) == 4
        assert area(pts, tris) == pytest.approx(3.0)
        n = np.cross(pts[tris[:, 1]] - pts[tris[:, 0]], pts[tris[:, 2]] - pts[tris[:, 0]])
        assert np.all(n[:, 2] > 0)


def test_concave_quad_and_ccw_false() -> None:
    pts = np.array([[0, 0, 0], [2, 0, 0], [1, 0.3, 0], [1, 2, 0]], float)  # dart
    tris = geo.triangulate(pts, np.array([0, 1, 2, 3]))
    assert area(pts, tris) == pytest.approx(1.15)  # shoelace
    rev = geo.triangulate(pts, np.array([0, 1, 2, 3]), ccw=False)
    n = np.cross(pts[rev[:, 1]] - pts[rev[:, 0]], pts[rev[:, 2]] - pts[rev[:, 0]])
    assert np.all(n[:, 2] < 0)


def test_index_out_of_range() -> None:
    with pytest.raises(geo.GeometryError, match="out of range"):
        geo.triangulate(np.zeros((3, 3)), np.array([0, 1, 5, -1]))


CUBE_POINTS = "-1 -1 -1, 1 -1 -1, 1 1 -1, -1 1 -1, -1 -1 1, 1 -1 1, 1 1 1, -1 1 1"
CUBE_OUT = "0 3 2 1 -1 4 5 6 7 -1 0 1 5 4 -1 2 3 7 6 -1 1 2 6 5 -1 0 4 7 3 -1"


def cube_humanoid(index: str, ccw: str, crease: float = 0.0):
    return humanoid_from_string(H + f"""
    Joint {{ name "HumanoidRoot" children [ Segment {{ name "box" children [
      Transform {{ translation 0 5 0 children Shape {{ geometry IndexedFaceSet {{
        ccw {ccw} creaseAngle {crease}
        coord Coordinate {{ point [ {CUBE_POINTS} ] }} coordIndex [ {index} ] }} }} }}
    ] }} ] }}""", "cube.wrl")


def outward_ok(h) -> None:
    m = h.segment("box").meshes[0]
    p = m.positions.astype(float)
    c = p.mean(axis=0)
    np.testing.assert_allclose(c, [0, 5, 0], atol=1e-6)
    t = m.triangles
    fn = np.cross(p[t[:, 1]] - p[t[:, 0]], p[t[:, 2]] - p[t[:, 0]])
    fc = p[t].mean(axis=1)
    assert np.all(np.einsum("ij,ij->i", fn, fc - c) > 0)
    # vertex normals point away from the centre too
    assert np.all(np.einsum("ij,ij->i", m.normals, p - c) > 0)
    np.testing.assert_allclose(np.linalg.norm(m.normals, axis=1), 1.0, atol=1e-5)


def test_cube_normals_outward() -> None:
    h = cube_humanoid(CUBE_OUT, "TRUE")
    outward_ok(h)
    assert h.warnings == []


def test_cube_with_wrong_ccw_is_fixed() -> None:
    # faces written clockwise but ccw TRUE (lying), and counter-clockwise with ccw FALSE
    cw = " ".join(" ".join(reversed(f.split())) + " -1" for f in CUBE_OUT.split("-1") if f.strip())
    for index, ccw in ((cw, "TRUE"), (CUBE_OUT, "FALSE")):
        h = cube_humanoid(index, ccw)
        outward_ok(h)
        assert any("flipped" in w for w in h.warnings)
    # honest ccw FALSE: clockwise faces declared as such: no flip needed
    h = cube_humanoid(cw, "FALSE")
    outward_ok(h)
    assert h.warnings == []


def test_crease_angle_splits_or_smooths() -> None:
    flat = cube_humanoid(CUBE_OUT, "TRUE", 0.0).segment("box").meshes[0]
    assert len(flat.positions) == 24  # each corner split in 3
    # flat normals are the face normals: axis-aligned
    assert np.allclose(np.sort(np.abs(flat.normals), axis=1), [0, 0, 1], atol=1e-6)
    smooth = cube_humanoid(CUBE_OUT, "TRUE", 3.2).segment("box").meshes[0]
    assert len(smooth.positions) == 8
    np.testing.assert_allclose(np.abs(smooth.normals), 1 / math.sqrt(3), atol=1e-5)


def test_vertex_normals_are_renormalised_face_sums() -> None:
    # two triangles sharing an edge, at right angles: the shared vertices' normal is the
    # normalised sum of the two (area-weighted) face normals
    pts = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    tris = np.array([[0, 1, 2], [0, 3, 1]])
    _pos, nrm, _tri = geo.vertex_normals(pts, tris, math.pi)
    np.testing.assert_allclose(nrm[0], np.array([0, 1, 1]) / math.sqrt(2), atol=1e-6)
    np.testing.assert_allclose(nrm[2], [0, 0, 1], atol=1e-6)


def test_primitives_outward() -> None:
    for pts, faces in (geo.box(np.array([1, 2, 3])), geo.sphere(1.0),
                       geo.cylinder(1.0, 2.0), geo.cylinder(1.0, 2.0, top_radius=0.0)):
        tris = geo.triangulate(pts, geo.faces_to_index(faces))
        assert geo.outwardness(pts, tris) > 0
        fan = geo.fan(faces)
        assert len(fan) == len(tris) and geo.outwardness(pts, fan) > 0


def test_bad_coord_index_reports_position() -> None:
    with pytest.raises(HanimError) as e:
        humanoid_from_string(H + """Joint { name "HumanoidRoot" children Shape {
          geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] }
          coordIndex [ 0 1 3 ] } } }""", "m.wrl")
    assert e.value.where == "line 3, column 20" and "out of range" in e.value.message


def test_crease_normals_match_brute_force() -> None:
    # a coarse cylinder: side faces meet at 45 degrees, caps at 90: with a 50 degree crease
    # the side stays smooth and the rims split
    pts, faces = geo.cylinder(1.0, 2.0, n=8)
    tris = geo.triangulate(pts, geo.faces_to_index(faces))
    crease = math.radians(50)
    pos, nrm, tri = geo.vertex_normals(pts, tris, crease)
    p = pts.astype(float)
    fn = np.cross(p[tris[:, 1]] - p[tris[:, 0]], p[tris[:, 2]] - p[tris[:, 0]])
    fu = fn / np.linalg.norm(fn, axis=1, keepdims=True)

    def angle(f: int, v: int) -> float:
        k = list(tris[f]).index(v)
        a, b = p[tris[f][(k + 1) % 3]] - p[v], p[tris[f][(k - 1) % 3]] - p[v]
        return math.acos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1, 1))

    for f in range(len(tris)):
        for k in range(3):
            v = tris[f][k]
            acc = np.zeros(3)
            for g in range(len(tris)):
                if v in tris[g] and fu[g] @ fu[f] >= math.cos(crease) - 1e-9:
                    acc += fu[g] * angle(g, v)
            want = acc / np.linalg.norm(acc)
            got = nrm[tri[f][k]]
            np.testing.assert_allclose(pos[tri[f][k]], p[v], atol=1e-6)
            np.testing.assert_allclose(got, want, atol=1e-4)
    # rims split (each rim vertex: side copy + cap copy), no split along the side
    assert len(pos) == 8 * 2 * 2
