"""A cheap collision model of drummer, sticks and kit: capsules and capped cylinders.

Shapes (all in the kit frame, metres):

* **kit** (static, from ``Kit`` and the catalog's shapes, as ``drumtutor.core.render.kit_scene`` draws
  them): drum shells with their heads as capped cylinders of the real diameter and depth
  along the drum's tilted axis (the kick lying along +Z); cymbals and the hi-hat as thin
  discs (the bow's drop as thickness); stand tubes, tripod legs, booms, tom holders, cymbal
  arms, pedal boards and the throne's post as capsules; the throne's seat as a cylinder.
* **body** (moving, from the rig's joints by forward kinematics): pelvis, torso (two
  capsules side by side per spine segment: a chest is wider than it is deep), neck, head,
  thighs, calves, upper arms, forearms, hands (wrist to fist) and both sticks (butt to tip,
  ``STICK_RADIUS``).

``CollisionModel.penetrations(poses, ...)`` returns, per frame and per *pair*, the signed
penetration depth in metres: positive where two shapes overlap, negative the clearance
between them (pairs farther apart than ``CULL`` report ``-CULL``). The broad phase is two
boxes deep: a capsule's box over a window of frames against a shape's, then per frame. A capsule against a
convex solid is ``radius - min over the axis of the solid's signed distance``; that
function is convex along the axis, so a golden-section search finds its minimum.

Pairs that touch by design are left out: adjacent body segments (a hand and its own stick,
upper arm and torso at the shoulder, thigh and pelvis ...), the legs on the throne and
their pedals, the seat under the pelvis. The stick on the part it strikes is measured
with a contact allowance around each impact (see ``contacts``): there the tip rests on the
head (and for an edge stroke the shaft on the rim or edge), so only what goes deeper
counts.

Use (avoidance and repair need no more than this)::

    model = CollisionModel.build(rig, kit)          # ~2 ms; once per (rig, kit)
    part, trim = model.contacts(strokes, times)     # the impacts' contact allowance
    pen = model.penetrations(poses, part, trim)     # (F, P) float32 metres
    arms = model.pairs_where(body_kinds=("fore", "hand", "stick"), kit_roles="*")
    worst = pen[:, arms].max(axis=1)                # per frame; model.pair_names says which

``forward_many(rig, poses)`` is the batched forward kinematics underneath.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from drumtutor.core.compiled import aot
from drumtutor.core.compiled.lazyjit import njit
from drumtutor.core.ik import fk
from drumtutor.core.kit.model import Kit
from drumtutor.core.motion import collide_np
from drumtutor.core.motion.pedals import pedal_shape
from drumtutor.core.motion.rig import DrummerRig, tip_to_contact

CAPSULE, CYLINDER = 0, 1
# The arms' and sticks' radii are those clearance.RADII keeps apart, so a "crossing" means
# the same to the repair pass and to check-motion.
STICK_RADIUS = 0.0072  # the drummer's stick shaft (~1.5 cm diameter)
UPPER_ARM_RADIUS = 0.045
FOREARM_RADIUS = 0.04
CULL = 0.05  # m: pairs whose bounds are farther apart than this report -CULL
TIP_CONTACT_ALLOWANCE = 0.004  # m beyond the stick's own radius the tip may rest in a head
CONTACT_WINDOW = 0.012  # s either side of an impact where the contact allowance applies
EDGE_TRIM = 0.03  # m: an edge stroke's stick is measured up to this far before its contact
WINDOW = 16  # frames per window of the broad phase's first level
GOLDEN_ITERS = 14  # golden-section steps: 0.618^14 of the axis ~ 0.5 mm on a stick
DEFAULT_HEIGHT = 1.75  # the default drummer; other figures' radii scale with height

# Body segment groups: what may touch what is decided on these.
ARM_PARTS = ("upper", "fore", "hand", "stick")
TORSO_PARTS = ("pelvis", "torso", "neck", "head")
LEG_PARTS = ("thigh", "calf")


@dataclass(frozen=True)
class BodyCapsule:
    """A capsule between two points fixed to joints: point = pos[j] + rot[j] @ offset."""

    name: str  # e.g. "r_forearm", "l_stick", "torso_l_upper"
    kind: str  # one of ARM_PARTS / TORSO_PARTS / LEG_PARTS
    side: str  # "RH" (right), "LH" (left) or "" (the midline)
    joint_a: int
    offset_a: np.ndarray
    joint_b: int
    offset_b: np.ndarray
    radius: float


@dataclass(frozen=True)
class KitShape:
    """A static kit shape: a capsule (a -> b) or a capped cylinder (centre a, unit axis b,
    ``half`` its half-height)."""

    name: str  # "<part id>/<piece>", e.g. "snare/shell", "hihatstand/tube"
    part: str  # the part id it belongs to (the throne is "_throne")
    kind: int  # CAPSULE or CYLINDER
    a: np.ndarray
    b: np.ndarray
    radius: float
    half: float = 0.0
    role: str = "hardware"  # the part's role; pedals are "pedal", the seat "throne"


# ------------------------------------------------------------------------------ kit

def _world(m: np.ndarray, p) -> np.ndarray:
    return m[:3, :3] @ np.asarray(p, float) + m[:3, 3]


def _tripod_legs(out, pid, m, top_y: float, spread: float, yaw: float = 0.0) -> None:
    collar = max(0.12, min(0.30, 0.35 * top_y))
    for k in range(3):
        a = yaw + 2.0 * math.pi * k / 3.0 + math.pi / 2.0
        foot = (spread * math.cos(a), 0.012, spread * math.sin(a))
        out.append(KitShape(f"{pid}/leg{k + 1}", pid, CAPSULE, _world(m, (0, collar, 0)),
                            _world(m, foot), 0.012))


def _cyl(name, pid, m, centre, axis, radius, half, role) -> KitShape:
    ax = m[:3, :3] @ np.asarray(axis, float)
    return KitShape(name, pid, CYLINDER, _world(m, centre), ax / np.linalg.norm(ax), radius,
                    half, role)


def _cap(name, pid, m, a, b, radius, role="hardware") -> KitShape:
    return KitShape(name, pid, CAPSULE, _world(m, a), _world(m, b), radius, 0.0, role)


def kit_shapes(kit: Kit) -> list[KitShape]:
    """The kit's collision shapes in the kit frame (see the module docstring)."""
    world = kit.world_matrices()
    out: list[KitShape] = []
    for part in kit.parts():
        m = world[part.id]
        pid, spec = part.id, part.spec
        kids = [kit.local_matrix(part, c)[:3, 3] for c in part.children]
        if spec.shape == "kick-shell":
            r, depth = part.diameter / 2.0, part.depth
            out.append(_cyl(f"{pid}/shell", pid, m, (0, r, depth / 2), (0, 0, 1), r + 0.005,
                            depth / 2, part.role))
            for sx in (-1.0, 1.0):
                out.append(_cap(f"{pid}/spur", pid, m, (sx * r * 0.8, r * 0.55, depth * 0.75),
                                (sx * (r + 0.10), 0.01, depth * 0.55), 0.008))
        elif spec.family == "drum":
            # Shell and heads: the hoops stand a few mm proud of the shell.
            out.append(_cyl(f"{pid}/shell", pid, m, (0, -part.depth / 2, 0), (0, 1, 0),
                            part.diameter / 2 + 0.006, part.depth / 2 + 0.003, part.role))
        elif spec.shape == "hihat":
            d = part.diameter
            # Both cymbals (top at 0, bottom 18 mm lower) as one disc, and the pull rod.
            out.append(_cyl(f"{pid}/cymbals", pid, m, (0, -0.011, 0), (0, 1, 0), d / 2, 0.012,
                            part.role))
            out.append(_cap(f"{pid}/rod", pid, m, (0, 0.0, 0), (0, 0.13, 0), 0.01))
        elif spec.family == "cymbal":
            drop = 0.03 * part.diameter
            out.append(_cyl(f"{pid}/cymbal", pid, m, (0, -drop / 2, 0), (0, 1, 0),
                            part.diameter / 2, max(drop / 2, 0.003), part.role))
        elif spec.shape == "cowbell":
            w, length = part.diameter, part.depth
            out.append(_cap(f"{pid}/bell", pid, m, (0, 0, 0), (0, 0, -length), 0.4 * w))
        elif spec.family == "stand":
            mount = kids[0] if kids else np.array([0.0, 0.9, 0.0])
            if part.type == "snare-stand":
                snare = part.children[0] if part.children else None
                depth = snare.depth if snare is not None else 0.14
                basket = mount[1] - depth - 0.03
                out.append(_cap(f"{pid}/tube", pid, m, (0, 0, 0), (mount[0], basket, mount[2]),
                                0.0125))
                _tripod_legs(out, pid, m, basket, 0.26)
            elif part.type == "hihat-stand":
                out.append(_cap(f"{pid}/tube", pid, m, (0, 0, 0), mount - (0, 0.03, 0), 0.016))
                _tripod_legs(out, pid, m, 0.30, 0.26, math.pi / 3.0)
            elif spec.shape == "boom":
                pivot = np.array([0.0, mount[1] - 0.18, 0.06])
                end = mount - np.array([0.0, 0.03, 0.0])
                out.append(_cap(f"{pid}/tube", pid, m, (0, 0, 0), pivot, 0.0125))
                out.append(_cap(f"{pid}/boom", pid, m, pivot - 0.25 * (end - pivot), end, 0.01))
                _tripod_legs(out, pid, m, pivot[1], 0.32)
            elif spec.shape == "legs":
                ft = part.children[0] if part.children else None
                r = (ft.diameter if ft is not None else 0.406) / 2.0
                for k in range(3):
                    a = 2.0 * math.pi * k / 3.0 + math.pi / 6.0
                    c, s = math.cos(a), math.sin(a)
                    bracket = mount + np.array([(r + 0.02) * c, -0.06, (r + 0.02) * s])
                    foot = (mount[0] + (r + 0.09) * c, 0.012, mount[2] + (r + 0.09) * s)
                    out.append(_cap(f"{pid}/leg{k + 1}", pid, m, bracket, foot, 0.01))
            else:
                out.append(_cap(f"{pid}/tube", pid, m, (0, 0, 0), mount - (0, 0.035, 0), 0.016))
                _tripod_legs(out, pid, m, 0.35, 0.30)
        elif spec.family == "holder":
            if spec.shape == "holder":
                top = np.array([0.0, 0.12, 0.0])
                out.append(_cap(f"{pid}/post", pid, m, (0, 0, 0), top, 0.014))
                for k, (child, at) in enumerate(zip(part.children, kids), 1):
                    under = at - np.array([0.0, child.depth * 0.45, 0.0])
                    out.append(_cap(f"{pid}/arm{k}", pid, m, top, under, 0.009))
            elif kids:
                end = kids[0] - np.array([0.0, 0.035, 0.0])
                knee = np.array([0.0, end[1] * 0.6, end[2] * 0.2])
                out.append(_cap(f"{pid}/rod", pid, m, (0, 0, 0), knee, 0.012))
                out.append(_cap(f"{pid}/arm", pid, m, knee, end, 0.009))
        shape = pedal_shape(part)
        if shape is not None:
            out.append(_cap(f"{pid}/pedal", pid, m, (0, 0.03, shape.heel_z + 0.02),
                            (0, 0.06, shape.toe_z), 0.045, "pedal"))
    # The throne: seat and post.
    t = np.eye(4)
    t[:3, 3] = np.asarray(kit.throne_position, float) * (1.0, 0.0, 1.0)
    h = float(kit.throne_height)
    out.append(_cyl("throne/seat", "_throne", t, (0, h - 0.035, 0), (0, 1, 0), 0.185, 0.035,
                    "throne"))
    out.append(_cap("throne/post", "_throne", t, (0, 0, 0), (0, h - 0.07, 0), 0.02, "throne"))
    return out


# ------------------------------------------------------------------------------ body

def _figure_height(rig: DrummerRig) -> float:
    sk = rig.skel
    c = sk.zero_centers()
    top = c[:, 1].max()
    if sk.has_site("skull_tip"):
        j, off = sk.site("skull_tip")
        top = max(top, (c[j] + off)[1])
    bottom = min(c[:, 1].min(), 0.0)
    return float(top - bottom) if top - bottom > 0.5 else DEFAULT_HEIGHT


def body_capsules(rig: DrummerRig) -> list[BodyCapsule]:
    """The drummer's capsules from the rig's joints and sites (zero pose -> local offsets).
    Radii are the default drummer's (drumtutor.core.hanim.drummer.generate) scaled by height."""
    sk = rig.skel
    c = sk.zero_centers()
    k = _figure_height(rig) / DEFAULT_HEIGHT
    out: list[BodyCapsule] = []

    def add(name, kind, side, ja: str, pa, jb: str, pb, radius) -> None:
        ia, ib = sk.index(ja), sk.index(jb)
        out.append(BodyCapsule(name, kind, side, ia, np.asarray(pa, float) - c[ia], ib,
                               np.asarray(pb, float) - c[ib], radius * k))

    def at(name: str) -> np.ndarray:
        return c[sk.index(name)]

    def first(*names: str) -> str | None:
        return next((n for n in names if sk.has_joint(n)), None)

    pelvis = first("sacroiliac", "HumanoidRoot")
    lower = first("vl5", "vl3", "vl1", "vt12")
    mid = first("vt6", "vt5", "vt7", "vt8")
    upper = first("vt1", "vt2", "vt3")
    neck = first("vc4", "vc3", "vc5", "vc1", "vc7")
    skull = first("skullbase")
    lhip, rhip = at("l_hip"), at("r_hip")
    if pelvis:
        # Pelvis: across the hips, a little above them.
        add("pelvis", "pelvis", "", pelvis, lhip + (-0.02 * k, 0.04 * k, -0.02 * k),
            pelvis, rhip + (0.02 * k, 0.04 * k, -0.02 * k), 0.095)
    spine = [j for j in (lower, mid, upper) if j]
    sh_l, sh_r = at("l_shoulder"), at("r_shoulder")
    chest_y = min(sh_l[1], sh_r[1]) - 0.03 * k
    if spine:
        # Two capsules side by side from the waist to the chest, split at the mid spine.
        hip_top = max(lhip[1], rhip[1]) + 0.10 * k
        owners = spine if len(spine) > 1 else spine * 2
        levels = [hip_top] + [at(j)[1] for j in owners[1:-1]] + [chest_y]
        for i in range(len(owners) - 1):
            ja, jb = owners[i], owners[i + 1]
            za, zb = at(ja)[2] + 0.01 * k, at(jb)[2] + 0.01 * k
            for tag, sx in (("l", 1.0), ("r", -1.0)):
                dx = sx * 0.055 * k
                add(f"torso_{tag}{i + 1}", "torso", "", ja, (dx, levels[i], za), jb,
                    (dx, levels[i + 1], zb), 0.105)
    if neck and skull:
        add("neck", "neck", "", neck, at(neck) - (0, 0.04 * k, 0), skull, at(skull), 0.05)
    if skull:
        s = at(skull)
        top = s + (0, 0.165 * k, 0)
        if sk.has_site("skull_tip"):
            j, off = sk.site("skull_tip")
            top = c[j] + off
        add("head", "head", "", skull, s + (top - s) * 0.3 + (0, 0, 0.015 * k), skull,
            s + (top - s) * 0.6, 0.095)
    for side, p in (("RH", "r"), ("LH", "l")):
        sh, el, wr = at(f"{p}_shoulder"), at(f"{p}_elbow"), at(f"{p}_wrist")
        add(f"{p}_upperarm", "upper", side, f"{p}_shoulder", sh, f"{p}_elbow", el,
            UPPER_ARM_RADIUS)
        add(f"{p}_forearm", "fore", side, f"{p}_elbow", el, f"{p}_wrist", wr,
            FOREARM_RADIUS)
        if sk.has_site(f"{p}_stick_tip") and sk.has_site(f"{p}_stick_butt"):
            jt, ot = sk.site(f"{p}_stick_tip")
            jb, ob = sk.site(f"{p}_stick_butt")
            tip, butt = c[jt] + ot, c[jb] + ob
            # The fist: from the wrist to where the stick runs through the palm.
            d = tip - butt
            u = float(np.clip((wr - butt) @ d / (d @ d), 0.0, 1.0))
            grip = butt + u * d
            add(f"{p}_hand", "hand", side, f"{p}_wrist", wr, f"{p}_wrist", grip, 0.042)
            out.append(BodyCapsule(f"{p}_stick", "stick", side, jb, ob, jt, ot, STICK_RADIUS))
        hip, knee, ankle = at(f"{p}_hip"), at(f"{p}_knee"), at(f"{p}_ankle")
        # A thigh is thicker at the hip than at the knee: start it a little inside the hip.
        add(f"{p}_thigh", "thigh", side, f"{p}_hip", hip + (0, -0.02 * k, 0), f"{p}_knee",
            knee, 0.068)
        add(f"{p}_calf", "calf", side, f"{p}_knee", knee, f"{p}_ankle",
            ankle + (0, 0.03 * k, 0), 0.046)
    return out


# ------------------------------------------------------------------------------ pairs

def _body_pair_allowed(a: BodyCapsule, b: BodyCapsule) -> bool:
    """Body against body: only what involves an arm or a stick, minus adjacent segments."""
    if a.kind not in ARM_PARTS and b.kind not in ARM_PARTS:
        return False
    if a.kind not in ARM_PARTS:
        a, b = b, a
    if b.kind in ARM_PARTS:
        if a.side != b.side:
            return True
        # Same arm: the chain's neighbours touch by design (upper-fore, fore-hand,
        # hand-stick); the stick may still go through its own forearm or upper arm.
        kinds = {a.kind, b.kind}
        return kinds in ({"stick", "fore"}, {"stick", "upper"}, {"hand", "upper"})
    # An arm against the trunk or legs: the upper arm hangs from the shoulder beside the
    # chest and neck, so only its own head check remains.
    if a.kind == "upper":
        return b.kind == "head"
    return True


def _kit_pair_allowed(b: BodyCapsule, s: KitShape) -> bool:
    if s.role == "throne":  # the seat under the pelvis, the legs beside and on it
        return b.kind in ARM_PARTS
    if s.role == "pedal":  # the feet on their pedals (the legs rest above them)
        return b.kind in ARM_PARTS
    return True


@dataclass
class CollisionModel:
    """Shapes and pairs of one rig at one kit; ``penetrations`` measures poses."""

    rig: DrummerRig
    body: list[BodyCapsule]
    kit: list[KitShape]
    pairs: np.ndarray  # (P, 2) int32: body capsule index, other index
    pair_kind: np.ndarray  # (P,) int8: 0 body-kit, 1 body-body
    pair_names: list[str]
    kit_parts: list[str]  # distinct part ids, in order of first appearance
    _arrays: dict = field(default_factory=dict)

    @classmethod
    def build(cls, rig: DrummerRig, kit: Kit) -> CollisionModel:
        return cls.from_shapes(rig, body_capsules(rig), kit_shapes(kit))

    @classmethod
    def from_shapes(cls, rig: DrummerRig, body: list[BodyCapsule], shapes: list[KitShape]
                    ) -> CollisionModel:
        pairs, kinds, names = [], [], []
        for i, b in enumerate(body):
            for j, s in enumerate(shapes):
                if _kit_pair_allowed(b, s):
                    pairs.append((i, j))
                    kinds.append(0)
                    names.append(f"{b.name} ~ {s.name}")
        for i, a in enumerate(body):
            for j in range(i + 1, len(body)):
                if _body_pair_allowed(a, body[j]):
                    x, y = (i, j) if a.kind in ARM_PARTS else (j, i)
                    pairs.append((x, y))
                    kinds.append(1)
                    names.append(f"{body[x].name} ~ {body[y].name}")
        parts = list(dict.fromkeys(s.part for s in shapes))
        model = cls(rig, body, shapes, np.array(pairs, np.int32).reshape(-1, 2),
                    np.array(kinds, np.int8), names, parts)
        model._pack()
        return model

    def _pack(self) -> None:
        b = self.body
        sh = self.kit
        part_index = {p: i for i, p in enumerate(self.kit_parts)}
        kind_code = {k: i for i, k in enumerate(ARM_PARTS + TORSO_PARTS + LEG_PARTS)}
        self._arrays = {
            "bj": np.array([[c.joint_a, c.joint_b] for c in b], np.int32).reshape(-1, 2),
            "bo": np.array([[c.offset_a, c.offset_b] for c in b], float).reshape(-1, 2, 3),
            "br": np.array([c.radius for c in b], float),
            # 0 right arm, 1 left arm, -1 elsewhere: which hand's contacts apply.
            "bside": np.array([{"RH": 0, "LH": 1}.get(c.side, -1) if c.kind == "stick" else -1
                            for c in b], np.int32),
            "bkind": np.array([kind_code[c.kind] for c in b], np.int32),
            "kk": np.array([s.kind for s in sh], np.int8),
            "ka": np.array([s.a for s in sh], float).reshape(-1, 3),
            "kb": np.array([s.b for s in sh], float).reshape(-1, 3),
            "kr": np.array([s.radius for s in sh], float),
            "kh": np.array([s.half for s in sh], float),
            "kpart": np.array([part_index[s.part] for s in sh], np.int32),
        }
        lo, hi = [], []
        for s in sh:
            if s.kind == CAPSULE:
                lo.append(np.minimum(s.a, s.b) - s.radius)
                hi.append(np.maximum(s.a, s.b) + s.radius)
            else:
                # A cylinder's box: its two cap discs.
                ext = s.radius * np.sqrt(np.clip(1.0 - s.b ** 2, 0.0, 1.0)) + s.half * np.abs(s.b)
                lo.append(s.a - ext)
                hi.append(s.a + ext)
        self._arrays["klo"] = np.array(lo, float).reshape(-1, 3)
        self._arrays["khi"] = np.array(hi, float).reshape(-1, 3)

    # ---- queries ------------------------------------------------------------------------
    def pair_index(self, name: str) -> int:
        return self.pair_names.index(name)

    def pairs_where(self, body_kinds=None, kit_roles=None, other_kinds=None) -> np.ndarray:
        """Indices of the pairs whose body capsule is of ``body_kinds`` and whose other
        shape is a kit shape of ``kit_roles`` ("*" any) or a body capsule of
        ``other_kinds``."""
        sel = []
        for p, ((i, j), k) in enumerate(zip(self.pairs, self.pair_kind)):
            if body_kinds is not None and self.body[i].kind not in body_kinds:
                continue
            if k == 0:
                if kit_roles is None or (kit_roles != "*" and self.kit[j].role not in kit_roles):
                    continue
            else:
                if other_kinds is None or self.body[j].kind not in other_kinds:
                    continue
            sel.append(p)
        return np.array(sel, np.int64)

    def part_id(self, index: int) -> str:
        return self.kit_parts[index]

    def endpoints(self, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Body capsule ends (F, C, 3) twice, for poses (F, J, 3)."""
        poses = np.ascontiguousarray(poses, float).reshape(-1, len(self.rig.skel), 3)
        a = self._arrays
        ea = np.empty((len(poses), len(self.body), 3))
        eb = np.empty_like(ea)
        root = self.rig.root
        run = aot.compiled_or_loaded("body_ends", _body_ends)
        if run is None:  # the same numbers in numpy (collide_np)
            return collide_np.body_ends(self.rig.skel.parent, self.rig.skel.offset, poses,
                                        root.rotation, root.position, a["bj"], a["bo"])
        run(self.rig.skel.parent, self.rig.skel.offset, poses, root.rotation, root.position,
            a["bj"], a["bo"], ea, eb)
        return ea, eb

    def penetrations(self, poses: np.ndarray, contact_part: np.ndarray | None = None,
                     contact_trim: np.ndarray | None = None,
                     ends: tuple[np.ndarray, np.ndarray] | None = None,
                     only: np.ndarray | None = None) -> np.ndarray:
        """Signed penetration (F, P) float32 in metres of every pair at every pose (F, J, 3).

        ``contact_part (F, 2)`` int: per frame, the index (into ``kit_parts``) of the part
        the right / left stick is touching by design (-1 none); ``contact_trim (F, 2)``:
        how far back from the tip the stick's contact with it is (0 tip strokes,
        ``tip_to_contact``: edge strokes and rimshots). ``contacts`` makes both from strokes.
        ``ends``: ``endpoints(poses)`` when the caller has them already. ``only``: pair
        indices to measure (then the result is (F, len(only)), in that order)."""
        poses = np.ascontiguousarray(poses, float).reshape(-1, len(self.rig.skel), 3)
        n = len(poses)
        if contact_part is None:
            contact_part = np.full((n, 2), -1, np.int32)
        if contact_trim is None:
            contact_trim = np.zeros((n, 2))
        ea, eb = self.endpoints(poses) if ends is None else ends
        a = self._arrays
        pairs, kinds = self.pairs, self.pair_kind
        if only is not None:
            pairs = np.ascontiguousarray(pairs[only])
            kinds = np.ascontiguousarray(kinds[only])
        out = np.empty((n, len(pairs)), np.float32)
        run = aot.compiled_or_loaded("penetrations", _penetrations)
        if run is None:  # the same numbers in numpy (collide_np)
            collide_np.penetrations(
                ea, eb, a["br"], a["bside"], pairs, kinds, a["kk"], a["ka"],
                a["kb"], a["kr"], a["kh"], a["kpart"], a["klo"], a["khi"],
                np.ascontiguousarray(contact_part, np.int32),
                np.ascontiguousarray(contact_trim, float), out, cull=CULL, window=WINDOW,
                tip_allowance=TIP_CONTACT_ALLOWANCE, edge_trim=EDGE_TRIM, iters=GOLDEN_ITERS)
            return out
        run(ea, eb, a["br"], a["bside"], pairs, kinds, a["kk"], a["ka"], a["kb"], a["kr"],
            a["kh"], a["kpart"], a["klo"], a["khi"], np.ascontiguousarray(contact_part, np.int32),
            np.ascontiguousarray(contact_trim, float), out)
        return out

    def group_max(self, pen: np.ndarray, groups: list[np.ndarray]
                  ) -> tuple[np.ndarray, np.ndarray]:
        """Per frame and group of pairs (each an array of pair indices): the deepest
        penetration (F, G) and the pair giving it (F, G; -1 for an empty group), in one
        pass over ``pen (F, P)``."""
        member = [[] for _ in range(pen.shape[1])]
        for g, sel in enumerate(groups):
            for p in np.asarray(sel, np.int64):
                member[int(p)].append(g)
        ptr = np.zeros(pen.shape[1] + 1, np.int64)
        ptr[1:] = np.cumsum([len(m) for m in member])
        flat = np.array([g for m in member for g in m], np.int64)
        run = aot.compiled_or_loaded("group_max", _group_max)
        if run is None:
            return collide_np.group_max(np.ascontiguousarray(pen, np.float32), groups)
        best = np.full((pen.shape[0], len(groups)), -np.inf, np.float32)
        arg = np.full((pen.shape[0], len(groups)), -1, np.int64)
        run(np.ascontiguousarray(pen, np.float32), ptr, flat, best, arg)
        return best, arg

    def contacts(self, strokes, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(contact_part, contact_trim)`` for ``penetrations`` at ``times`` (F,): within
        ``CONTACT_WINDOW`` of a hand's stroke, that stick on the struck part."""
        times = np.asarray(times, float)
        part = np.full((len(times), 2), -1, np.int32)
        trim = np.zeros((len(times), 2))
        index = {p: i for i, p in enumerate(self.kit_parts)}
        role = {k.part: k.role for k in self.kit}
        for s in strokes:
            h = {"RH": 0, "LH": 1}.get(s.limb)
            if h is None:
                continue
            pid = s.hitpoint.split("/", 1)[0]
            if pid not in index:
                continue
            lo = np.searchsorted(times, s.time - CONTACT_WINDOW, side="left")
            hi = np.searchsorted(times, s.time + CONTACT_WINDOW, side="right")
            part[lo:hi, h] = index[pid]
            trim[lo:hi, h] = tip_to_contact(s.kind, role.get(pid, ""))
        return part, trim


def forward_many(rig: DrummerRig, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World joint centres (F, J, 3) and rotations (F, J, 3, 3) of poses (F, J, 3), in
    one compiled loop (``rig.forward`` per frame costs a Python call each)."""
    poses = np.ascontiguousarray(poses, float).reshape(-1, len(rig.skel), 3)
    run = aot.compiled_or_loaded("fk_many", _fk_many)
    if run is None:  # the same numbers in numpy (drumtutor.core.ik.fk.forward_batch)
        return collide_np.fk_many(rig.skel.parent, rig.skel.offset, poses, rig.root.rotation,
                                  rig.root.position)
    pos = np.empty(poses.shape)
    rot = np.empty(poses.shape + (3,))
    run(rig.skel.parent, rig.skel.offset, poses, rig.root.rotation, rig.root.position, pos,
        rot)
    return pos, rot


# ------------------------------------------------------------------------------ kernels

@njit(cache=True)
def _fk_many(parent, offset, poses, root_rot, root_pos, pos, rot):
    for f in range(poses.shape[0]):
        fk.fk_all(parent, offset, poses[f], root_rot, root_pos, pos[f], rot[f])


@njit(cache=True)
def _body_ends(parent, offset, poses, root_rot, root_pos, bj, bo, ea, eb):
    n, nj = poses.shape[0], parent.shape[0]
    pos = np.empty((nj, 3))
    rot = np.empty((nj, 3, 3))
    for f in range(n):
        fk.fk_all(parent, offset, poses[f], root_rot, root_pos, pos, rot)
        for c in range(bj.shape[0]):
            for e in range(2):
                j = bj[c, e]
                o0, o1, o2 = bo[c, e, 0], bo[c, e, 1], bo[c, e, 2]
                for i in range(3):
                    v = pos[j, i] + rot[j, i, 0] * o0 + rot[j, i, 1] * o1 + rot[j, i, 2] * o2
                    if e == 0:
                        ea[f, c, i] = v
                    else:
                        eb[f, c, i] = v


@njit(cache=True)
def _group_max(pen, ptr, flat, best, arg):
    for f in range(pen.shape[0]):
        for p in range(pen.shape[1]):
            v = pen[f, p]
            for k in range(ptr[p], ptr[p + 1]):
                g = flat[k]
                if v > best[f, g]:
                    best[f, g] = v
                    arg[f, g] = p


@njit(cache=True, inline="always")
def _clamp01(x):
    return 0.0 if x < 0.0 else (min(x, 1.0))


@njit(cache=True)
def segment_distance(p0, p1, p2, q0, q1, q2, r0, r1, r2, s0, s1, s2):
    """Shortest distance between segments p-q and r-s (points given as coordinates)."""
    d10, d11, d12 = q0 - p0, q1 - p1, q2 - p2
    d20, d21, d22 = s0 - r0, s1 - r1, s2 - r2
    w0, w1, w2 = p0 - r0, p1 - r1, p2 - r2
    a = d10 * d10 + d11 * d11 + d12 * d12
    e = d20 * d20 + d21 * d21 + d22 * d22
    f = d20 * w0 + d21 * w1 + d22 * w2
    if a < 1e-12 and e < 1e-12:
        return math.sqrt(w0 * w0 + w1 * w1 + w2 * w2)
    if a < 1e-12:
        s = 0.0
        t = _clamp01(f / e)
    else:
        c = d10 * w0 + d11 * w1 + d12 * w2
        if e < 1e-12:
            t = 0.0
            s = _clamp01(-c / a)
        else:
            b = d10 * d20 + d11 * d21 + d12 * d22
            den = a * e - b * b
            s = _clamp01((b * f - c * e) / den) if den > 1e-12 else 0.0
            t = (b * s + f) / e
            if t < 0.0:
                t = 0.0
                s = _clamp01(-c / a)
            elif t > 1.0:
                t = 1.0
                s = _clamp01((b - c) / a)
    x0 = p0 + d10 * s - (r0 + d20 * t)
    x1 = p1 + d11 * s - (r1 + d21 * t)
    x2 = p2 + d12 * s - (r2 + d22 * t)
    return math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)


@njit(cache=True, inline="always")
def _cyl_sd(x0, x1, x2, c0, c1, c2, n0, n1, n2, radius, half):
    """Signed distance from a point to a solid capped cylinder."""
    d0, d1, d2 = x0 - c0, x1 - c1, x2 - c2
    ax = d0 * n0 + d1 * n1 + d2 * n2
    e0, e1, e2 = d0 - ax * n0, d1 - ax * n1, d2 - ax * n2
    dr = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2) - radius
    dy = abs(ax) - half
    inside = min(max(dr, dy), 0.0)
    mr = max(dr, 0.0)
    my = max(dy, 0.0)
    return inside + math.sqrt(mr * mr + my * my)


@njit(cache=True)
def segment_cylinder_sd(p0, p1, p2, q0, q1, q2, c0, c1, c2, n0, n1, n2, radius, half,
                        enough=math.inf):
    """Least signed distance of the points of segment p-q to a capped cylinder: golden
    section on a convex function of the segment parameter. The search stops early once
    the least distance is surely above ``enough`` (the distance is 1-Lipschitz, so inside
    the bracket it is at most the segment's length times the bracket's width lower)."""
    g = 0.6180339887498949
    lo, hi = 0.0, 1.0
    length = math.sqrt((q0 - p0) ** 2 + (q1 - p1) ** 2 + (q2 - p2) ** 2)
    t1 = hi - g * (hi - lo)
    t2 = lo + g * (hi - lo)
    f1 = _cyl_sd(p0 + (q0 - p0) * t1, p1 + (q1 - p1) * t1, p2 + (q2 - p2) * t1,
                 c0, c1, c2, n0, n1, n2, radius, half)
    f2 = _cyl_sd(p0 + (q0 - p0) * t2, p1 + (q1 - p1) * t2, p2 + (q2 - p2) * t2,
                 c0, c1, c2, n0, n1, n2, radius, half)
    for _ in range(GOLDEN_ITERS):
        if min(f1, f2) - length * (hi - lo) > enough:
            return min(f1, f2) - length * (hi - lo)
        if f1 < f2:
            hi = t2
            t2, f2 = t1, f1
            t1 = hi - g * (hi - lo)
            f1 = _cyl_sd(p0 + (q0 - p0) * t1, p1 + (q1 - p1) * t1, p2 + (q2 - p2) * t1,
                         c0, c1, c2, n0, n1, n2, radius, half)
        else:
            lo = t1
            t1, f1 = t2, f2
            t2 = lo + g * (hi - lo)
            f2 = _cyl_sd(p0 + (q0 - p0) * t2, p1 + (q1 - p1) * t2, p2 + (q2 - p2) * t2,
                         c0, c1, c2, n0, n1, n2, radius, half)
    best = min(f1, f2)
    # The ends, where a convex minimum at the boundary is found exactly.
    best = min(best, _cyl_sd(p0, p1, p2, c0, c1, c2, n0, n1, n2, radius, half))
    best = min(best, _cyl_sd(q0, q1, q2, c0, c1, c2, n0, n1, n2, radius, half))
    return best


@njit(cache=True)
def _window_boxes(ea, eb, br, f0, f1, lo, hi):
    """Each capsule's box over frames f0..f1 (its swept volume lies inside)."""
    for c in range(ea.shape[1]):
        for a in range(3):
            mn = min(ea[f0, c, a], eb[f0, c, a])
            mx = max(ea[f0, c, a], eb[f0, c, a])
            for f in range(f0 + 1, f1):
                mn = min(mn, ea[f, c, a], eb[f, c, a])
                mx = max(mx, ea[f, c, a], eb[f, c, a])
            lo[c, a] = mn - br[c]
            hi[c, a] = mx + br[c]


@njit(cache=True, inline="always")
def _apart(lo, hi, i, lo2, hi2, j):
    """Boxes more than CULL apart along some axis."""
    return (lo[i, 0] - CULL > hi2[j, 0] or hi[i, 0] + CULL < lo2[j, 0]
            or lo[i, 1] - CULL > hi2[j, 1] or hi[i, 1] + CULL < lo2[j, 1]
            or lo[i, 2] - CULL > hi2[j, 2] or hi[i, 2] + CULL < lo2[j, 2])


@njit(cache=True)
def _penetrations(ea, eb, br, bside, pairs, pair_kind, kk, ka, kb, kr, kh, kpart, klo, khi,
                  contact_part, contact_trim, out):
    """Two-level broad phase: a pair whose boxes over a window of WINDOW frames are CULL
    apart is skipped for the whole window; else each frame is tested, box then shape."""
    n = ea.shape[0]
    nc = ea.shape[1]
    lo = np.empty((nc, 3))
    hi = np.empty((nc, 3))
    # A capsule that has not moved since the last frame (the trunk and the legs, mostly)
    # gives the same answers again, except a stick, whose contacts come and go.
    still = np.zeros((n, nc), np.bool_)
    for f in range(1, n):
        for c in range(nc):
            same = bside[c] < 0
            for a in range(3):
                if ea[f, c, a] != ea[f - 1, c, a] or eb[f, c, a] != eb[f - 1, c, a]:
                    same = False
            still[f, c] = same
    for f0 in range(0, n, WINDOW):
        f1 = min(n, f0 + WINDOW)
        _window_boxes(ea, eb, br, f0, f1, lo, hi)
        for p in range(pairs.shape[0]):
            i = pairs[p, 0]
            j = pairs[p, 1]
            body = pair_kind[p] == 1
            if (_apart(lo, hi, i, lo, hi, j) if body else _apart(lo, hi, i, klo, khi, j)):
                for f in range(f0, f1):
                    out[f, p] = -CULL
                continue
            for f in range(f0, f1):
                if f > 0 and still[f, i] and (not body or still[f, j]):
                    out[f, p] = out[f - 1, p]
                    continue
                p0, p1, p2 = ea[f, i, 0], ea[f, i, 1], ea[f, i, 2]
                q0, q1, q2 = eb[f, i, 0], eb[f, i, 1], eb[f, i, 2]
                r = br[i]
                if body:
                    d = segment_distance(p0, p1, p2, q0, q1, q2, ea[f, j, 0], ea[f, j, 1],
                                         ea[f, j, 2], eb[f, j, 0], eb[f, j, 1], eb[f, j, 2])
                    out[f, p] = max(r + br[j] - d, -CULL)
                    continue
                # This frame's box against the shape's, CULL apart or more.
                m = CULL + r
                if (min(p0, q0) - m > khi[j, 0] or max(p0, q0) + m < klo[j, 0]
                        or min(p1, q1) - m > khi[j, 1] or max(p1, q1) + m < klo[j, 1]
                        or min(p2, q2) - m > khi[j, 2] or max(p2, q2) + m < klo[j, 2]):
                    out[f, p] = -CULL
                    continue
                allowance = 0.0
                h = bside[i]
                if h >= 0 and contact_part[f, h] == kpart[j]:
                    # The stick on the part it strikes: the tip rests on it; an edge
                    # stroke's tip reaches past the rim or edge: measure up to its contact.
                    allowance = r + TIP_CONTACT_ALLOWANCE
                    trim = contact_trim[f, h]
                    if trim > 0.0:
                        d0, d1, d2 = q0 - p0, q1 - p1, q2 - p2
                        length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                        u = max(0.0, 1.0 - (trim + EDGE_TRIM) / max(length, 1e-9))
                        q0, q1, q2 = p0 + d0 * u, p1 + d1 * u, p2 + d2 * u
                if kk[j] == 0:
                    d = segment_distance(p0, p1, p2, q0, q1, q2, ka[j, 0], ka[j, 1], ka[j, 2],
                                         kb[j, 0], kb[j, 1], kb[j, 2])
                    pen = r + kr[j] - d
                else:
                    sd = segment_cylinder_sd(p0, p1, p2, q0, q1, q2, ka[j, 0], ka[j, 1],
                                             ka[j, 2], kb[j, 0], kb[j, 1], kb[j, 2], kr[j],
                                             kh[j], r + CULL)
                    pen = r - sd
                if allowance > 0.0 and pen > 0.0:
                    pen = max(pen - allowance, 0.0)
                out[f, p] = max(pen, -CULL)

