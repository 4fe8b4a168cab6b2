"""The kit as meshes: each part drawn in its own local frame (SPEC §2 / catalog shapes)
from its real size, one object per part so the kit editor and drum wobble move a part by
rewriting its matrix. Also the throne, the room and the hitpoint markers."""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from drumtutor.core.motion.pedals import (
    PEDAL_BEATER,
    PEDAL_BOARD,
    PedalShape,
    pedal_shape,
    pedal_transforms,
)
from drumtutor.core.motion.pose import HIHAT_TOP
from drumtutor.core.render import materials as mat
from drumtutor.core.render import meshes as M
from drumtutor.core.render.meshes import Mesh
from drumtutor.core.render.scene import Batch

THRONE_ID = "_throne"
TUBE_R = 0.0125          # stand tubes: 25 mm
LEG_R = 0.009
STAND_SEGMENTS = 10


@dataclass
class KitGeometry:
    """The kit's meshes, per object id (part ids plus the throne), in local frames."""

    pieces: dict[str, list[tuple[Mesh, mat.Material]]] = field(default_factory=dict)

    def add(self, obj: str, mesh: Mesh, material: mat.Material) -> None:
        self.pieces.setdefault(obj, []).append((mesh, material))

    def batch(self) -> Batch:
        b = Batch()
        for obj, items in self.pieces.items():
            i = b.add_object(obj)
            for mesh, material in items:
                b.add(i, mesh, material)
        return b

    def local_bounds(self, obj: str) -> tuple[np.ndarray, np.ndarray] | None:
        items = self.pieces.get(obj)
        if not items:
            return None
        lo = np.min([m.bounds()[0] for m, _ in items], axis=0)
        hi = np.max([m.bounds()[1] for m, _ in items], axis=0)
        return lo, hi

    @property
    def triangle_count(self) -> int:
        return sum(m.triangle_count for items in self.pieces.values() for m, _ in items)


# ---------------------------------------------------------------- part builders

def _child_origins(kit, part) -> list[np.ndarray]:
    """Where each child sits in ``part``'s frame (mount + the child's own offset)."""
    return [kit.local_matrix(part, c)[:3, 3] for c in part.children]


def _default_mount(part) -> np.ndarray | None:
    for rule in part.spec.children.values():
        if rule.mounts:
            return np.array(part.spec.scale_point(rule.mounts[0], part.size))
    return None


def _tripod(geo: KitGeometry, obj: str, top_y: float, spread: float = 0.28,
            yaw: float = 0.0) -> None:
    """Three legs from a collar on the tube down to the floor, rubber feet."""
    collar = max(0.12, min(0.30, 0.35 * top_y))
    for k in range(3):
        a = yaw + 2.0 * math.pi * k / 3.0 + math.pi / 2.0
        foot = np.array([spread * math.cos(a), 0.012, spread * math.sin(a)])
        geo.add(obj, M.tube((0, collar, 0), foot, LEG_R, 8), mat.CHROME)
        geo.add(obj, M.sphere(0.016, 3, 8, center=foot - (0, 0.004, 0)), mat.RUBBER)
    geo.add(obj, M.cylinder(0.022, collar - 0.03, collar + 0.015, 10), mat.BLACK_METAL)


def _drum(geo: KitGeometry, obj: str, part, snare: bool = False) -> None:
    d, depth = part.diameter, part.depth
    pieces = M.drum_parts(d, depth, 32)
    geo.add(obj, pieces["shell"], mat.SHELL_SNARE if snare else mat.SHELL_LACQUER)
    geo.add(obj, pieces["heads"], mat.HEAD_COATED)
    geo.add(obj, pieces["hoops"], mat.CHROME)
    geo.add(obj, M.lugs(d, depth, 8 if d < 0.3 else 10), mat.CHROME)


def _kick(geo: KitGeometry, obj: str, part) -> None:
    d, depth = part.diameter, part.depth
    r = d / 2.0
    # Build as a shell along +Y, then lay it down: batter head faces the drummer (-Z).
    lay = M.affine(M.rot_x(-math.pi / 2.0), (0.0, r, 0.0))
    pieces = M.drum_parts(d, depth, 40)
    geo.add(obj, pieces["shell"].transformed(lay), mat.SHELL_LACQUER)
    batter = M.disc(r * 0.995, 0.0, 40, up=True).transformed(lay)
    front = M.disc(r * 0.995, -depth, 40, up=False).transformed(lay)
    geo.add(obj, batter, mat.HEAD_COATED)
    geo.add(obj, front, mat.HEAD_RESONANT)
    geo.add(obj, pieces["hoops"].transformed(lay), mat.CHROME)
    geo.add(obj, M.lugs(d, depth, 10).transformed(lay), mat.CHROME)
    # Spurs: two legs from the shell's front sides to the floor.
    for sx in (-1.0, 1.0):
        top = np.array([sx * r * 0.80, r * 0.55, depth * 0.75])
        foot = np.array([sx * (r + 0.10), 0.01, depth * 0.55])
        geo.add(obj, M.tube(top, foot, 0.008, 8), mat.CHROME)
    _foot_pedal(geo, obj, pedal_shape(part))


def _foot_pedal(geo: KitGeometry, obj: str, shape: PedalShape, x: float = 0.0) -> None:
    """A footboard from polygons: heel plate on the floor, board rising to the toe, a
    frame post on each side, and a beater when the pedal drives one. The board and the
    beater are objects of their own, so a pose can press them (drumtutor.core.motion.pedals)."""
    heel_z, toe_z, beater_to = shape.heel_z, shape.toe_z, shape.beater_to
    heel = M.prism([(x - 0.045, heel_z), (x + 0.045, heel_z), (x + 0.045, heel_z + 0.09),
                    (x - 0.045, heel_z + 0.09)], 0.0, 0.012)
    geo.add(obj, heel, mat.BLACK_METAL)
    board_len = toe_z - (heel_z + 0.09)
    board = M.prism([(-0.042, 0.0), (0.042, 0.0), (0.048, board_len), (-0.048, board_len)],
                    -0.006, 0.006)
    tilt = math.atan2(0.05, board_len)
    m = M.affine(M.rot_x(-tilt), (x, 0.018, heel_z + 0.09))
    geo.add(obj + PEDAL_BOARD, board.transformed(m), mat.CHROME)
    base = M.prism([(x - 0.08, toe_z - 0.01), (x + 0.08, toe_z - 0.01), (x + 0.08, toe_z + 0.05),
                    (x - 0.08, toe_z + 0.05)], 0.0, 0.01)
    geo.add(obj, base, mat.BLACK_METAL)
    for sx in (-1.0, 1.0):
        geo.add(obj, M.tube((x + sx * 0.07, 0.0, toe_z + 0.02), (x + sx * 0.07, 0.20, toe_z + 0.02),
                            0.007, 8), mat.CHROME)
    geo.add(obj, M.tube((x - 0.07, 0.20, toe_z + 0.02), (x + 0.07, 0.20, toe_z + 0.02), 0.008, 8),
            mat.CHROME)
    if beater_to is not None:
        hub = np.array([x, 0.20, toe_z + 0.02])
        tip = np.array(beater_to, dtype=float) + np.array([x, 0.0, -0.035])
        geo.add(obj + PEDAL_BEATER, M.tube(hub, tip, 0.004, 6), mat.CHROME)
        felt = M.cylinder(0.03, -0.025, 0.025, 12).transformed(M.affine(M.rot_z(math.pi / 2), tip))
        geo.add(obj + PEDAL_BEATER, felt, mat.HEAD_COATED)


def _cymbal(geo: KitGeometry, obj: str, part) -> None:
    geo.add(obj, M.cymbal(part.diameter, 0.003, bow_drop=0.03 * part.diameter, segments=32,
                          china=part.spec.role == "china"), mat.BRONZE)
    # Felt and wing nut on top of the bell.
    geo.add(obj, M.cylinder(0.012, 0.02, 0.045, 8), mat.RUBBER)


def _hihat(geo: KitGeometry, obj: str, part) -> None:
    d = part.diameter
    # The top cymbal is its own object: the pose lifts it off the bottom one as the foot
    # opens the hi-hat (``ScenePose.part_transforms[part.id + HIHAT_TOP]``).
    geo.add(obj + HIHAT_TOP, M.cymbal(d, 0.003, bow_drop=0.012 * d, segments=28), mat.BRONZE)
    geo.add(obj + HIHAT_TOP, M.cylinder(0.015, 0.0, 0.03, 8), mat.BLACK_METAL)  # clutch
    bottom = M.cymbal(d, 0.003, bow_drop=0.012 * d, segments=28, flip=True)
    geo.add(obj, bottom.transformed(M.translate((0, -0.018, 0))), mat.BRONZE)
    geo.add(obj, M.tube((0, -0.018, 0), (0, 0.14, 0), 0.004, 6), mat.CHROME)  # pull rod


def _cowbell(geo: KitGeometry, obj: str, part) -> None:
    w, length = part.diameter, part.depth
    # A four-sided lathe is a tapered box: mouth at the origin, closed end along -Z.
    shell = M.lathe([(w * 0.55, 0.0), (w * 0.30, length)], 4)
    end = M.disc(w * 0.30, length, 4)
    m = M.affine(M.rot_x(-math.pi / 2.0) @ M.rot_y(math.pi / 4.0), (0.0, 0.0, 0.0))
    geo.add(obj, M.merge([shell, end]).transformed(m), mat.BLACK_METAL)


def _stand(geo: KitGeometry, obj: str, kit, part) -> None:
    tops = _child_origins(kit, part)
    mount = tops[0] if tops else _default_mount(part)
    if mount is None:
        mount = np.array([0.0, 0.9, 0.0])
    name = part.type
    shape = part.spec.shape
    if name == "snare-stand":
        snare = part.children[0] if part.children else None
        depth = snare.depth if snare is not None else 0.14
        dia = snare.diameter if snare is not None else 0.356
        basket_y = mount[1] - depth - 0.03
        geo.add(obj, M.tube((0, 0, 0), (mount[0], basket_y, mount[2]), TUBE_R, STAND_SEGMENTS),
                mat.CHROME)
        for k in range(3):
            a = 2.0 * math.pi * k / 3.0 + math.pi / 2.0
            tip = mount + np.array([0.46 * dia * math.cos(a), -depth - 0.005, 0.46 * dia * math.sin(a)])
            geo.add(obj, M.tube((mount[0], basket_y, mount[2]), tip, 0.006, 6), mat.CHROME)
        _tripod(geo, obj, basket_y, 0.26)
        return
    if name == "hihat-stand":
        geo.add(obj, M.tube((0, 0, 0), (mount[0], mount[1] - 0.03, mount[2]), TUBE_R,
                            STAND_SEGMENTS), mat.CHROME)
        geo.add(obj, M.tube((0, 0.25, 0), (0, 0.55, 0), TUBE_R * 1.25, STAND_SEGMENTS),
                mat.CHROME)
        _tripod(geo, obj, 0.30, 0.26, yaw=math.pi / 3.0)
        _foot_pedal(geo, obj, pedal_shape(part))
        geo.add(obj, M.tube((0, 0.03, -0.05), (0, 0.20, 0.0), 0.004, 6), mat.CHROME)
        return
    if shape == "boom":
        pivot = np.array([0.0, mount[1] - 0.18, 0.06])
        geo.add(obj, M.tube((0, 0, 0), pivot, TUBE_R, STAND_SEGMENTS), mat.CHROME)
        arm_dir = (mount - np.array([0.0, 0.03, 0.0])) - pivot
        geo.add(obj, M.tube(pivot - 0.25 * arm_dir, mount - np.array([0, 0.03, 0]), 0.0085, 8),
                mat.CHROME)
        geo.add(obj, M.sphere(0.028, 4, 8, center=pivot - 0.25 * arm_dir), mat.BLACK_METAL)
        geo.add(obj, M.sphere(0.02, 4, 8, center=pivot), mat.BLACK_METAL)
        _tripod(geo, obj, pivot[1], 0.32)
        return
    if shape == "legs":
        # Three legs from brackets on the floor tom's shell down to the floor.
        ft = part.children[0] if part.children else None
        r = (ft.diameter if ft is not None else 0.406) / 2.0
        for k in range(3):
            a = 2.0 * math.pi * k / 3.0 + math.pi / 6.0
            c, s = math.cos(a), math.sin(a)
            bracket = mount + np.array([(r + 0.02) * c, -0.06, (r + 0.02) * s])
            geo.add(obj, M.box((0.03, 0.05, 0.03), bracket), mat.CHROME)
            foot = np.array([(r + 0.09) * c + mount[0], 0.012, (r + 0.09) * s + mount[2]])
            geo.add(obj, M.tube(bracket, foot, 0.0065, 8), mat.CHROME)
            geo.add(obj, M.sphere(0.014, 3, 8, center=foot), mat.RUBBER)
        return
    # A straight cymbal stand.
    geo.add(obj, M.tube((0, 0, 0), (mount[0], mount[1] - 0.035, mount[2]), TUBE_R,
                        STAND_SEGMENTS), mat.CHROME)
    geo.add(obj, M.tube((0, 0.35, 0), (0, 0.65, 0), TUBE_R * 1.3, STAND_SEGMENTS), mat.CHROME)
    _tripod(geo, obj, 0.35, 0.30)


def _holder(geo: KitGeometry, obj: str, kit, part) -> None:
    tops = _child_origins(kit, part)
    if part.spec.shape == "holder":
        post_top = np.array([0.0, 0.12, 0.0])
        geo.add(obj, M.box((0.05, 0.05, 0.05), (0, 0.0, 0)), mat.BLACK_METAL)
        geo.add(obj, M.tube((0, 0, 0), post_top, 0.011, STAND_SEGMENTS), mat.CHROME)
        for child, top in zip(part.children, tops, strict=True):
            # Arm to a bracket on the tom's shell, on the side facing the post.
            under = top - np.array([0.0, child.depth * 0.45, 0.0])
            geo.add(obj, M.tube(post_top, under, 0.009, 8), mat.CHROME)
        return
    # cymbal arm / cowbell mount: a rod from the clamp rising, then to the mount.
    end = tops[0] if tops else _default_mount(part)
    if end is None:
        return
    end = np.asarray(end) - np.array([0.0, 0.035, 0.0])
    knee = np.array([0.0, end[1] * 0.6, end[2] * 0.2])
    geo.add(obj, M.box((0.045, 0.05, 0.045)), mat.BLACK_METAL)
    geo.add(obj, M.tube((0, 0, 0), knee, 0.0095, 8), mat.CHROME)
    geo.add(obj, M.tube(knee, end, 0.008, 8), mat.CHROME)
    geo.add(obj, M.sphere(0.016, 3, 8, center=knee), mat.BLACK_METAL)


def _throne(geo: KitGeometry, height: float) -> None:
    seat_top = height
    geo.add(THRONE_ID, M.lathe([(0.0, seat_top - 0.07), (0.17, seat_top - 0.07),
                                (0.185, seat_top - 0.03), (0.17, seat_top),
                                (0.0, seat_top + 0.005)], 24, smooth=True), mat.SEAT)
    geo.add(THRONE_ID, M.tube((0, 0.0, 0), (0, seat_top - 0.07, 0), 0.016, STAND_SEGMENTS),
            mat.CHROME)
    _tripod(geo, THRONE_ID, 0.22, 0.30, yaw=math.pi / 6.0)


def _build_part(geo: KitGeometry, kit, part) -> None:
    fam, shape = part.spec.family, part.spec.shape
    if shape == "kick-shell":
        _kick(geo, part.id, part)
    elif fam == "drum":
        _drum(geo, part.id, part, snare=part.spec.role == "snare")
    elif shape == "hihat":
        _hihat(geo, part.id, part)
    elif fam == "cymbal":
        _cymbal(geo, part.id, part)
    elif shape == "cowbell":
        _cowbell(geo, part.id, part)
    elif fam == "stand":
        _stand(geo, part.id, kit, part)
    elif fam == "holder":
        _holder(geo, part.id, kit, part)
    elif fam == "pedal":
        _foot_pedal(geo, part.id, pedal_shape(part))


# A part's meshes depend only on its type and size and on where (and what) its children
# sit, so an edit that moves one cymbal rebuilds only its stand: the kit editor stays fast.
_PIECES: dict[tuple, list[tuple[Mesh, mat.Material]]] = {}
_PIECES_MAX = 512


def _signature(kit, part) -> tuple:
    kids = tuple((c.type, c.size, tuple(np.round(kit.local_matrix(part, c)[:3, 3], 5)))
                 for c in part.children)
    return (part.type, part.size, kids)


def build_kit_geometry(kit) -> KitGeometry:
    """Meshes of every part (local frames) and of the throne (in its own frame)."""
    geo = KitGeometry()
    for part in kit.parts():
        key = _signature(kit, part)
        pieces = _PIECES.get(key)
        if pieces is None:
            one = KitGeometry()
            _build_part(one, kit, part)
            # A part may draw several objects (a hi-hat's top cymbal): keep them by suffix.
            pieces = {name[len(part.id):]: p for name, p in one.pieces.items()}
            if len(_PIECES) >= _PIECES_MAX:
                _PIECES.clear()
            _PIECES[key] = pieces
        for suffix, p in pieces.items():
            geo.pieces[part.id + suffix] = list(p)
    _throne(geo, float(kit.throne_height))
    return geo


def throne_matrix(kit) -> np.ndarray:
    return M.translate(np.asarray(kit.throne_position, dtype=float) * (1.0, 0.0, 1.0))


def kit_matrices(kit, extra: dict[str, np.ndarray] | None = None) -> dict[str, np.ndarray]:
    """World matrix of every drawn object: ``kit.world_matrix`` times any per-part extra
    transform (drum wobble, in the part's own frame)."""
    world = kit.world_matrices()
    out = {pid: m for pid, m in world.items() if pid != "root"}
    extra = extra or {}
    for pid, e in extra.items():
        if pid in out:
            out[pid] = out[pid] @ e
    for part in kit.parts():
        # Objects a part draws apart from itself follow it, times their own pose.
        rest = pedal_transforms(part, 0.0)  # a pedal not being played is up
        for suffix in (HIHAT_TOP, PEDAL_BOARD, PEDAL_BEATER):
            name = part.id + suffix
            out[name] = out[part.id] @ extra.get(name, rest.get(name, np.eye(4)))
    out[THRONE_ID] = throne_matrix(kit)
    return out


def scene_bounds(geo: KitGeometry, matrices: dict[str, np.ndarray],
                 include: Iterable[str] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """World bounding box of the listed objects (all by default)."""
    ids = list(include) if include is not None else list(geo.pieces)
    pts = []
    for obj in ids:
        b = geo.local_bounds(obj)
        if b is None or obj not in matrices:
            continue
        lo, hi = b
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                            for z in (lo[2], hi[2])])
        m = matrices[obj]
        pts.append(corners @ m[:3, :3].T + m[:3, 3])
    if not pts:
        return np.array([-0.6, 0.0, -0.3]), np.array([0.6, 1.3, 1.0])
    allp = np.concatenate(pts)
    return allp.min(axis=0), allp.max(axis=0)


# ---------------------------------------------------------------- room and markers

def room_batch(center_x: float = 0.0, center_z: float = 0.3) -> Batch:
    """Floor, a rug under the kit, and four walls facing inward. The room layer is drawn
    with back-face culling, so a wall between the camera and the kit disappears."""
    b = Batch()
    o = b.add_object("room")
    hx, hz, h = 3.2, 2.8, 2.8
    x0, x1 = center_x - hx, center_x + hx
    z0, z1 = center_z - hz, center_z + hz

    def quad(p0, p1, p2, p3, n) -> Mesh:
        return Mesh(np.array([p0, p1, p2, p3]), np.array([n] * 4), np.array([[0, 1, 2], [0, 2, 3]]))

    b.add(o, quad((x0, 0, z0), (x0, 0, z1), (x1, 0, z1), (x1, 0, z0), (0, 1, 0)), mat.FLOOR)
    rx0, rx1, rz0, rz1 = center_x - 1.1, center_x + 1.1, center_z - 1.05, center_z + 0.95
    rug = quad((rx0, 0.003, rz0), (rx0, 0.003, rz1), (rx1, 0.003, rz1), (rx1, 0.003, rz0),
               (0, 1, 0))
    b.add(o, rug, mat.RUG)
    b.add(o, quad((x0, 0, z1), (x0, h, z1), (x1, h, z1), (x1, 0, z1), (0, 0, -1)), mat.WALL)
    b.add(o, quad((x1, 0, z0), (x1, h, z0), (x0, h, z0), (x0, 0, z0), (0, 0, 1)), mat.WALL)
    b.add(o, quad((x0, 0, z0), (x0, h, z0), (x0, h, z1), (x0, 0, z1), (1, 0, 0)), mat.WALL)
    b.add(o, quad((x1, 0, z1), (x1, h, z1), (x1, h, z0), (x1, 0, z0), (-1, 0, 0)), mat.WALL)
    return b


MARKER_RADIUS = 0.018


def marker_batch(kinds: list[str]) -> Batch:
    """One small bright sphere per hitpoint (stick points magenta, foot points green),
    each an object at its local origin, placed by a translation matrix."""
    b = Batch()
    ball = M.sphere(MARKER_RADIUS, 5, 10)
    for i, kind in enumerate(kinds):
        o = b.add_object(f"marker{i}")
        b.add(o, ball, mat.MARKER_FOOT if kind.endswith("foot") else mat.MARKER)
    return b
