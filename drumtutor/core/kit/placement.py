"""Where a new part fits: a search over its own move range (and that of the empty carrier
that holds only it) for a place clear of every other part and of the seated drummer, with
its stick hitpoints within reach of a shoulder, as close beside its siblings as that allows.

Shapes are the catalog's, as ``drumtutor.core.motion.collide`` and the renderer read them: a drum is
a capped cylinder of its diameter and depth along its axis, a cymbal a thin disc, a stand's
tube a thin cylinder. Two shapes overlap when a point of one's surface lies within
``CLEARANCE`` of the other (surface points every few cm; the clearance covers the gaps).
The drummer is the catalog's ``[seat]`` figure (shoulders, torso, thighs, calves to the
pedals) and the way a stick and hand come to each hitpoint (a stick rising from it toward
the nearer shoulder, then the hand and forearm), so the search needs no IK: it is a
kit-model rule, cheap enough to run on every add. It is a proxy: check-motion (the IK and
the collision model of ``drumtutor.core.motion``) is what says a place is playable.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from drumtutor.core.kit.catalog import FOOT_KINDS, STICK_KINDS
from drumtutor.core.kit.model import ROOT_ID, Kit, Part

CLEARANCE = 0.015  # m between two shapes (hoops, lugs and the sampling's gaps)
RING = 24  # points on a drum's or cymbal's rim
MAX_CANDIDATES = 600  # coarse samples of the search space before refining
REFINE_ROUNDS = 4
PARK = 0.8  # m from the throne: an empty floor stand goes at least this far out
NEAR = 0.08  # m between bounding spheres below which two solids are sampled
FAR = 0.10  # m beyond reach: a candidate this far out is judged on reach alone
FLOOR_SPAN = 1.1  # m: a stand on the floor is searched within this of the throne
ACCESS_SHARE = 0.6  # an access path runs from a hitpoint this share of the way to a shoulder


class NoRoom(Exception):
    """Nothing in the move ranges fits; the message says what was in the way."""


@dataclass(frozen=True)
class Solid:
    """A capped cylinder in the kit frame (a thin one is a tube)."""

    part: str
    centre: np.ndarray
    axis: np.ndarray  # unit
    radius: float
    half: float


def _cyl(part: str, m: np.ndarray, centre, axis, radius: float, half: float) -> Solid:
    ax = m[:3, :3] @ np.asarray(axis, float)
    return Solid(part, m[:3, :3] @ np.asarray(centre, float) + m[:3, 3],
                 ax / np.linalg.norm(ax), float(radius), float(half))


def _tube(part: str, a: np.ndarray, b: np.ndarray, radius: float) -> Solid:
    d = b - a
    n = float(np.linalg.norm(d))
    return Solid(part, (a + b) / 2, d / max(n, 1e-9), radius, n / 2)


def part_solids(kit: Kit, part: Part, m: np.ndarray) -> list[Solid]:
    """The solids of one part at world matrix ``m`` (hardware that lies on the floor or
    under a drum -- tripod legs, holder arms, pedals -- is left out: it never decides where
    a drum can go)."""
    spec, pid = part.spec, part.id
    if spec.shape == "kick-shell":
        r, depth = part.diameter / 2.0, part.depth
        return [_cyl(pid, m, (0, r, depth / 2), (0, 0, 1), r + 0.005, depth / 2)]
    if spec.family == "drum":
        return [_cyl(pid, m, (0, -part.depth / 2, 0), (0, 1, 0), part.diameter / 2 + 0.006,
                     part.depth / 2 + 0.003)]
    if spec.shape == "hihat":
        return [_cyl(pid, m, (0, -0.011, 0), (0, 1, 0), part.diameter / 2, 0.012)]
    if spec.family == "cymbal":
        drop = 0.03 * part.diameter
        return [_cyl(pid, m, (0, -drop / 2, 0), (0, 1, 0), part.diameter / 2,
                     max(drop / 2, 0.003))]
    if spec.shape == "cowbell":
        return [_cyl(pid, m, (0, 0, -part.depth / 2), (0, 0, 1), 0.4 * part.diameter,
                     part.depth / 2)]
    if spec.family == "stand" and spec.children:
        if not part.children:  # an empty stand: its tube up to where its first child goes
            rule = next(iter(spec.children.values()))
            y = rule.mounts[0][1]
            if spec.shape == "legs":  # the legs' footprint, as wide as a floor tom
                return [_cyl(pid, m, (0, y / 2, 0), (0, 1, 0), 0.2, y / 2)]
            return [_cyl(pid, m, (0, y / 2, 0), (0, 1, 0), 0.016, y / 2)]
        child = part.children[0]
        top = np.asarray(kit.local_matrix(part, child)[:3, 3], float)
        if child.spec.family == "drum":  # the basket (or the legs' brackets) under it
            top = top - (0.0, child.depth + 0.03, 0.0)
        else:
            top = top - (0.0, 0.04, 0.0)
        if spec.shape == "boom" or top[1] < 0.1:
            top = np.array([0.0, max(top[1] - 0.2, 0.1), 0.0])  # the upright only
        if spec.shape == "legs":
            return []
        h = float(top[1]) / 2.0
        return [_cyl(pid, m, (top[0] / 2, h, top[2] / 2), top, 0.016, h)]
    return []


def drummer_solids(kit: Kit) -> list[Solid]:
    """The seated drummer's torso, thighs and calves (the catalog's ``[seat]`` figure),
    each foot on its pedal (the kit's foot hitpoints) where the kit has one."""
    s = kit.catalog.seat
    x0, _, z0 = kit.throne_position
    h = float(kit.throne_height)
    base = np.array([x0, 0.0, z0])
    top = s["torso_top"]
    out = [Solid("_drummer", base + (0, h + top / 2, 0.02), np.array([0.0, 1.0, 0.0]),
                 s["torso_radius"], top / 2)]
    feet = {}
    for r in kit.hitpoints():
        if r.hitpoint.kind in FOOT_KINDS and r.hitpoint.kind not in feet:
            feet[r.hitpoint.kind] = kit.hitpoint_world(r.id)
    for sx, kind in ((1.0, "left-foot"), (-1.0, "right-foot")):
        hip = base + (sx * s["hip"][0], h + s["hip"][1], s["hip"][2])
        default_knee = base + (sx * s["knee"][0], h + s["knee"][1], s["knee"][2])
        foot = feet.get(kind)
        if foot is None:
            foot = default_knee + (0.0, -0.46, 0.2)
        knee = foot + (0.2 * (hip[0] - foot[0]), 0.46, -0.2)
        out.append(_tube("_drummer", hip, knee, s["thigh_radius"]))
        out.append(_tube("_drummer", knee, foot + (0.0, 0.06, -0.12), s["calf_radius"]))
    seat = s["seat_radius"]
    out.append(Solid("_throne", base + (0, h - 0.035, 0), np.array([0.0, 1.0, 0.0]), seat,
                     0.035))
    return out


def leg_solids(part: Part, m: np.ndarray) -> list[Solid]:
    """A floor stand's tripod legs (checked against the drummer's legs only: stands'
    legs interleave on a real kit)."""
    spec = part.spec
    if spec.family != "stand" or spec.shape == "legs":
        return []
    yaw = math.pi / 3.0 if part.type == "hihat-stand" else 0.0
    out = []
    for k in range(3):
        a = yaw + 2.0 * math.pi * k / 3.0 + math.pi / 2.0
        collar = m[:3, :3] @ np.array([0.0, 0.2, 0.0]) + m[:3, 3]
        foot = m[:3, :3] @ np.array([0.30 * math.cos(a), 0.012, 0.30 * math.sin(a)]) + m[:3, 3]
        out.append(_tube(part.id, collar, foot, 0.012))
    return out


def shoulders(kit: Kit) -> np.ndarray:
    s = kit.catalog.seat
    x0, _, z0 = kit.throne_position
    y = float(kit.throne_height) + s["shoulder"][1]
    return np.array([[x0 + sx * s["shoulder"][0], y, z0 + s["shoulder"][2]]
                     for sx in (1.0, -1.0)])


# ---- geometry ---------------------------------------------------------------------------

def _cross(a, b) -> np.ndarray:
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


_RINGS = {k: np.stack([np.cos(np.linspace(0, 2 * np.pi, k, endpoint=False)),
                       np.sin(np.linspace(0, 2 * np.pi, k, endpoint=False))], axis=1)
          for k in (4, RING)}


def _samples(s: Solid) -> np.ndarray:
    """Surface points: rims and centres of both caps and the middle; along a tube, rings."""
    ax = s.axis
    u = _cross(ax, (1.0, 0.0, 0.0)) if abs(ax[0]) < 0.9 else _cross(ax, (0.0, 0.0, 1.0))
    u /= math.sqrt(float(u @ u))
    v = _cross(ax, u)
    tube = s.radius < 0.05
    # A tube's rings 1.5 cm apart (a cymbal is 1.5 cm thick at least: a tube crossing one
    # cannot slip between them); 4 points a ring leave < 1.5 mm of a 4.5 cm tube unseen.
    n = max(2, int(2 * s.half / (0.015 if tube else 0.06)) + 1)
    hs = np.linspace(-s.half, s.half, n)
    cs = _RINGS[4 if tube else RING]
    ring = cs[:, :1] * u + cs[:, 1:] * v  # (K, 3)
    centres = s.centre + hs[:, None] * ax  # (n, 3)
    pts = (centres[:, None, :] + s.radius * ring[None, :, :]).reshape(-1, 3)
    if tube:
        return pts
    caps = np.array([s.centre - s.half * ax, s.centre + s.half * ax])
    inner = (caps[:, None, :] + 0.5 * s.radius * ring[None, ::2, :]).reshape(-1, 3)
    return np.concatenate([pts, inner, caps])


def _sd(points: np.ndarray, s: Solid) -> np.ndarray:
    """Signed distance of points to a capped cylinder (negative inside)."""
    d = points - s.centre
    h = d @ s.axis
    r = np.linalg.norm(d - h[:, None] * s.axis, axis=1)
    dx, dy = r - s.radius, np.abs(h) - s.half
    return np.minimum(np.maximum(dx, dy), 0.0) + np.hypot(np.maximum(dx, 0), np.maximum(dy, 0))


def gap(a: Solid, b: Solid) -> float:
    """The clearance between two solids (negative: they overlap), from surface samples."""
    return float(min(_sd(_samples(a), b).min(), _sd(_samples(b), a).min()))


def kit_solids(kit: Kit) -> list[Solid]:
    w = kit.world_matrices()
    return [s for p in kit.parts() for s in part_solids(kit, p, w[p.id])]


def overlaps(kit: Kit, clearance: float = 0.0) -> list[tuple[str, str, float]]:
    """Pairs of parts whose shapes come closer than ``clearance`` (parents and children
    excepted: a drum sits on its stand by design), with their gap."""
    solids = kit_solids(kit)
    related = {(p.id, c.id) for p in kit.parts() for c in p.children}
    out = []
    for i, a in enumerate(solids):
        for b in solids[i + 1:]:
            if a.part == b.part or (a.part, b.part) in related or (b.part, a.part) in related:
                continue
            g = gap(a, b)
            if g < clearance:
                out.append((a.part, b.part, g))
    return out


# ---- the search -------------------------------------------------------------------------

@dataclass(frozen=True)
class _Dof:
    part: str
    field: str  # "position" or "rotation"
    axis: int
    lo: float
    hi: float


def _moving(kit: Kit, part: Part) -> list[Part]:
    """The new part and the carriers above it that hold nothing else (a stand or a clamp
    just added for it): the search may move them too."""
    chain = [part]
    node = part
    for _ in range(2):
        parent = kit.parent_of(node)
        if parent is None or parent.id == ROOT_ID or len(parent.children) != 1 \
                or parent.hitpoints:
            break
        chain.append(parent)
        node = parent
    return chain


def _dofs(kit: Kit, chain: list[Part]) -> list[_Dof]:
    """The axes to search. A part's own move along an axis its carrier also moves along
    adds nothing but size to the search (the carrier's range is the larger), so it goes;
    a floor stand's range is cut to within ``FLOOR_SPAN`` of the throne."""
    out = []
    carried = {a for p in chain[1:] for a in p.spec.move}
    x0, _, z0 = kit.throne_position
    for k, p in enumerate(chain):
        for axis, (lo, hi) in p.spec.move.items():
            if k == 0 and axis in carried and len(chain) > 1:
                continue
            if kit.parent_of(p) is kit.root and axis in "xz":
                c = x0 if axis == "x" else z0
                lo, hi = max(lo, c - FLOOR_SPAN), min(hi, c + FLOOR_SPAN)
            if hi - lo > 1e-6:
                out.append(_Dof(p.id, "position", "xyz".index(axis), lo, hi))
        if p.spec.family == "holder" and "y" in p.spec.rotate:  # a clamp turns on its tube
            lo, hi = p.spec.rotate["y"]
            out.append(_Dof(p.id, "rotation", 1, lo, hi))
    return out


def _subtree_ids(part: Part) -> set[str]:
    out, stack = set(), [part]
    while stack:
        p = stack.pop()
        out.add(p.id)
        stack.extend(p.children)
    return out


def _sd_many(points: np.ndarray, c: np.ndarray, a: np.ndarray, r: np.ndarray,
             half: np.ndarray) -> np.ndarray:
    """(N, S) signed distances of N points to S cylinders given as arrays."""
    d = points[:, None, :] - c[None, :, :]
    h = np.einsum("nsk,sk->ns", d, a)
    rr = np.linalg.norm(d - h[..., None] * a[None, :, :], axis=2)
    dx, dy = rr - r[None, :], np.abs(h) - half[None, :]
    return np.minimum(np.maximum(dx, dy), 0.0) + np.hypot(np.maximum(dx, 0), np.maximum(dy, 0))


class _Problem:
    def __init__(self, kit: Kit, part: Part):
        self.kit, self.part = kit, part
        self.chain = _moving(kit, part)
        self.moving = sorted(set().union(*(_subtree_ids(p) for p in self.chain)))
        self.dofs = _dofs(kit, self.chain)
        self.obj = {p.id: p for p in kit.parts()}  # the search moves them, never swaps them
        self.top_parent = kit.parent_of(self.chain[-1])
        w = kit.world_matrices()
        self.fixed = w
        static = [s for p in kit.parts() if p.id not in self.moving
                  for s in part_solids(kit, p, w[p.id])] + drummer_solids(kit)
        self.owner = [s.part for s in static]
        self.c = np.array([s.centre for s in static]).reshape(-1, 3)
        self.a = np.array([s.axis for s in static]).reshape(-1, 3)
        self.r = np.array([s.radius for s in static])
        self.h = np.array([s.half for s in static])
        self.pts_of = [_samples(s) for s in static]
        self.bound = np.hypot(self.r, self.h)  # each static solid's bounding sphere
        self.drummer = drummer_solids(kit)
        body = [d for d in self.drummer if d.part == "_drummer"]
        self.body = (np.array([d.centre for d in body]), np.array([d.axis for d in body]),
                     np.array([d.radius for d in body]), np.array([d.half for d in body])
                     ) if body else None
        self.shoulders = shoulders(kit)
        self.reach = tuple(kit.catalog.seat["stick_reach"])
        sub_ids = _subtree_ids(part)
        sub = [p for p in kit.parts() if p.id in sub_ids]
        self.sticks = [(p.id, h) for p in sub for h in p.hitpoints if h.kind in STICK_KINDS]
        roles = {p.role for p in sub if p.role != "hardware"}
        role_of = {p.id: p.role for p in kit.parts()}
        self.sib = np.array([role_of.get(o) in roles for o in self.owner], bool)
        self.start = {d: getattr(kit.part(d.part), d.field)[d.axis] for d in self.dofs}
        # The sticks' way to the hitpoints already there: the new part must leave it free.
        self.access = [a for r in kit.hitpoints() if r.part.id not in self.moving
                       and r.hitpoint.kind in STICK_KINDS
                       for a in self._access(r.part.id, r.hitpoint, w)]
        sib_h = [(w[r.part.id][:3, :3] @ np.asarray(r.hitpoint.position) + w[r.part.id][:3, 3])
                 for r in kit.hitpoints() if r.part.role in roles and r.part.id not in
                 self.moving and r.hitpoint.kind in STICK_KINDS]
        self.access_pts = [_samples(a) for a in self.access]
        self.access_owner = [a.part for a in self.access]
        self.access_c = np.array([a.centre for a in self.access]).reshape(-1, 3)
        self.access_bound = np.array([math.hypot(a.radius, a.half) for a in self.access])
        self.sib_height = float(np.mean([p[1] for p in sib_h])) if sib_h else None
        self.sib_reach = float(np.mean([np.linalg.norm(self.shoulders - p, axis=1).min()
                                        for p in sib_h])) if sib_h else None

    def _access(self, pid: str, hp, w) -> list[Solid]:
        """The way a stick comes to a hitpoint: the stick rising ``stick_angle`` toward the
        nearer shoulder for ``stick_grip`` metres, then the hand and forearm from the grip
        ``ACCESS_SHARE`` of the way to the shoulder, and the tip's lift along the surface's
        normal (the catalog's ``[seat]``)."""
        seat = self.kit.catalog.seat
        m = w[pid]
        p = m[:3, :3] @ np.asarray(hp.position) + m[:3, 3]
        sh = self.shoulders[int(np.argmin(np.linalg.norm(self.shoulders - p, axis=1)))]
        flat = (sh - p) * (1.0, 0.0, 1.0)
        flat /= max(float(np.linalg.norm(flat)), 1e-9)
        ang = math.radians(seat["stick_angle"])
        d = flat * math.cos(ang) + np.array([0.0, math.sin(ang), 0.0])
        grip = p + d * seat["stick_grip"]
        a = p + d * 0.04 + np.array([0.0, 0.012, 0.0])
        elbow = grip + ACCESS_SHARE * (sh - grip)
        # The tip's swing: it lifts off the surface before each stroke.
        n = m[:3, 1] if self.obj[pid].spec.shape != "kick-shell" else -m[:3, 2]
        lift = p + n * 0.02, p + n * seat["stick_lift"]
        return [_tube(pid, a, grip, 0.012), _tube(pid, grip, elbow, seat["access_radius"]),
                _tube(pid, *lift, 0.012)]

    def _matrices(self) -> dict[str, np.ndarray]:
        """World matrices of the moving parts only (the rest of the kit stays put)."""
        top, parent = self.chain[-1], self.top_parent
        out = {parent.id: self.fixed[parent.id]}
        stack = [(parent, top)]
        while stack:
            par, child = stack.pop()
            out[child.id] = out[par.id] @ self.kit.local_matrix(par, child)
            stack.extend((child, c) for c in child.children)
        return out

    def set(self, x: np.ndarray) -> None:
        for d, v in zip(self.dofs, x):
            p = self.obj[d.part]
            vals = list(getattr(p, d.field))
            vals[d.axis] = float(v)
            setattr(p, d.field, tuple(vals))

    def evaluate(self, x: np.ndarray) -> tuple[float, float, str]:
        """(worst clearance shortfall, cost, what is in the way). Feasible when the first
        is 0: clear of everything, the sticks' hitpoints in reach."""
        self.set(x)
        w = self._matrices()
        lo, hi = self.reach
        far = 0.0
        for pid, hp in self.sticks:  # out of reach by far: no need to look further
            p = w[pid][:3, :3] @ np.asarray(hp.position) + w[pid][:3, 3]
            dist = float(np.linalg.norm(self.shoulders - p, axis=1).min())
            far = max(far, dist - hi, lo - dist)
        if far > FAR:
            return far, np.inf, "reach"
        mine = [s for pid in self.moving
                for s in part_solids(self.kit, self.obj[pid], w[pid])]
        gaps = np.full(len(self.owner), np.inf)
        if mine and len(self.owner):
            for s in mine:
                # Bounding spheres first: a far solid's gap is their distance (a lower bound,
                # exact enough where it only ranks places); near ones are sampled.
                far_gap = (np.linalg.norm(self.c - s.centre, axis=1) - self.bound
                           - math.hypot(s.radius, s.half))
                near = np.flatnonzero(far_gap < NEAR)
                g = far_gap
                if len(near):
                    g = far_gap.copy()
                    g1 = _sd_many(_samples(s), self.c[near], self.a[near], self.r[near],
                                  self.h[near]).min(axis=0)
                    pts = [self.pts_of[i] for i in near]
                    g2 = np.minimum.reduceat(_sd(np.concatenate(pts), s),
                                             np.cumsum([0] + [len(x) for x in pts])[:-1])
                    g[near] = np.minimum(g1, g2)
                gaps = np.minimum(gaps, g)
        legs = [leg for pid in self.moving  # a new stand's legs beside the drummer's
                for leg in leg_solids(self.obj[pid], w[pid])]
        if legs and self.body is not None:
            pts = np.concatenate([_samples(leg) for leg in legs])
            k = self.owner.index("_drummer")
            gaps[k] = min(gaps[k], float(_sd_many(pts, *self.body).min()))
        short, blocker = 0.0, ""
        if len(gaps) and CLEARANCE - gaps.min() > 0:
            i = int(np.argmin(gaps))
            short, blocker = float(CLEARANCE - gaps[i]), self.owner[i]
        # The sticks' ways: the new part's to its hitpoints past everything else, and the
        # old ones' past the new part.
        if len(self.access_owner):
            for s in mine:  # only the ways whose bounding spheres come near
                near = np.flatnonzero(np.linalg.norm(self.access_c - s.centre, axis=1)
                                      - self.access_bound - math.hypot(s.radius, s.half) < 0)
                for i in near:
                    into = -float(_sd(self.access_pts[i], s).min())
                    if into > short:
                        short, blocker = into, f"way:{self.access_owner[i]}"
        mine_acc = []
        lo, hi = self.reach
        far, heights, reaches = 0.0, [], []
        for pid, hp in self.sticks:
            p = w[pid][:3, :3] @ np.asarray(hp.position) + w[pid][:3, 3]
            dist = float(np.linalg.norm(self.shoulders - p, axis=1).min())
            far = max(far, dist - hi, lo - dist)
            heights.append(p[1])
            reaches.append(dist)
            mine_acc.extend(self._access(pid, hp, w))
        own = [s for s in mine if s.radius >= 0.05]
        for acc in mine_acc:
            pts = _samples(acc)
            g = -float(_sd_many(pts, self.c, self.a, self.r, self.h).min())
            if acc.radius > 0.02:  # the hand also passes its own drum's rim
                g = max([g] + [-float(_sd(pts, o).min()) for o in own])
            if g > short:
                short, blocker = g, "own way"
        if far > 0 and far > short:
            blocker = "reach"
        short += max(far, 0.0)
        # Beside the siblings: the nearest one's gap, their height, no farther to reach.
        cost = 0.0
        if self.sib.any():
            cost += float(gaps[self.sib].min())
        if self.sib_height is not None and heights:
            cost += 0.5 * abs(float(np.mean(heights)) - self.sib_height)
            cost += 0.5 * max(0.0, float(np.mean(reaches)) - self.sib_reach)
        if not self.sticks and self.top_parent is self.kit.root:
            # An empty stand waits for its drum at the kit's edge, not among the legs.
            at = w[self.chain[-1].id][:3, 3]
            x0, _, z0 = self.kit.throne_position
            cost += max(0.0, PARK - math.hypot(at[0] - x0, at[2] - z0))
        move = sum(abs(v - self.start[d]) * (0.2 if d.field == "rotation" else 1.0)
                   for d, v in zip(self.dofs, x))
        return short, cost + 0.05 * move, blocker


def _grid(dofs: list[_Dof], budget: int) -> np.ndarray:
    """A coarse grid over the DOFs, finer along the longer ranges, at most ``budget``."""
    if not dofs:
        return np.zeros((1, 0))
    spans = np.array([d.hi - d.lo for d in dofs])
    scale = 1.0
    for _ in range(40):
        counts = np.maximum(2, np.round(spans / (0.04 * scale)).astype(int) + 1)
        if np.prod(counts.astype(float)) <= budget:
            break
        scale *= 1.25
    axes = [np.linspace(d.lo, d.hi, int(n)) for d, n in zip(dofs, counts)]
    mesh = np.meshgrid(*axes, indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def place_part(kit: Kit, part_id: str) -> str:
    """Moves ``part_id`` (and the empty carrier that holds only it) to the best free place
    in their move ranges; returns a short note of what moved. Raises ``NoRoom`` (the part
    left where it was) when no place in the ranges is clear and in reach."""
    part = kit.part(part_id)
    prob = _Problem(kit, part)
    x0 = np.array([prob.start[d] for d in prob.dofs])
    short0, _, blocker0 = prob.evaluate(x0)
    if short0 <= 1e-9:  # its mount point is free: the catalog's place is the place
        prob.set(x0)
        return ""
    if not prob.dofs:
        prob.set(x0)
        raise NoRoom(f"no room for {part_id}: it cannot move and "
                     + ("is out of reach" if blocker0 == "reach" else f"meets {blocker0}"))
    cands = _grid(prob.dofs, MAX_CANDIDATES)
    cands = np.vstack([x0[None, :], cands])
    scored = []
    for x in cands:
        short, cost, blocker = prob.evaluate(x)
        scored.append((short, cost, blocker, x))
    scored.sort(key=lambda t: (t[0] > 1e-9, t[0] if t[0] > 1e-9 else t[1]))
    steps0 = np.array([(d.hi - d.lo) / 8 for d in prob.dofs])
    best = scored[0]
    for short, cost, blocker, x in scored[:3]:
        cur, steps = (short, cost, blocker, x.copy()), steps0.copy()
        for _ in range(REFINE_ROUNDS):
            improved = True
            while improved:
                improved = False
                for i, d in enumerate(prob.dofs):
                    for sgn in (-1.0, 1.0):
                        y = cur[3].copy()
                        y[i] = min(max(y[i] + sgn * steps[i], d.lo), d.hi)
                        s2, c2, b2 = prob.evaluate(y)
                        if _better((s2, c2), cur[:2]):
                            cur, improved = (s2, c2, b2, y), True
            steps /= 2
        if _better(cur[:2], best[:2]):
            best = cur
    short, _, blocker, x = best
    if short > 1e-9:
        prob.set(x0)
        why = _why(blocker)
        ranges = ", ".join(f"{d.part} {d.field[:3]} {'xyz'[d.axis]}" for d in prob.dofs)
        raise NoRoom(f"no room for {part_id} within its move limits ({ranges}): {why}")
    prob.set(x)
    moved = sorted({d.part for d, v, v0 in zip(prob.dofs, x, x0) if abs(v - v0) > 1e-6})
    return ", ".join(moved)


def _why(blocker: str) -> str:
    """What kept the best place from being free, in words."""
    if blocker == "reach":
        return "its hitpoints are out of reach of the seat"
    if blocker in ("_drummer", "_throne"):
        return "the drummer is in the way"
    if blocker == "own way":
        return "the sticks cannot get at it past the parts around it"
    if blocker.startswith("way:"):
        return f"it would stand in the sticks' way to {blocker[4:]}"
    return f"{blocker} is in the way"


def _better(a: tuple[float, float], b: tuple[float, float]) -> bool:
    fa, fb = a[0] <= 1e-9, b[0] <= 1e-9
    if fa != fb:
        return fa
    return a[1] < b[1] - 1e-9 if fa else a[0] < b[0] - 1e-9


def reachable(kit: Kit, hitpoint_id: str) -> bool:
    """Whether a stick hitpoint is within the catalog's reach of a shoulder."""
    p = kit.hitpoint_world(hitpoint_id)
    lo, hi = kit.catalog.seat["stick_reach"]
    d = float(np.linalg.norm(shoulders(kit) - p, axis=1).min())
    return lo <= d <= hi

