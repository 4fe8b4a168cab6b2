"""Fitting any H-Anim humanoid to play the drums (the thesis let the user pick the figure).

The motion code speaks the default drummer's joint names (``drumtutor.core.hanim.drummer``): pelvis
``sacroiliac``, spine ``vl5`` (lower) / ``vt6`` (middle) / ``vt1`` (the one the shoulders
hang from), neck ``vc4``, head ``skullbase``, and the limbs' H-Anim names, plus the sites
``l_/r_stick_tip``, ``_stick_butt``, ``_toe_tip`` and ``_heel``.  ``fit_for_drumming``
turns a loaded figure into one that has all of them, in place:

* the spine joints the figure has are given the roles above (nancy has one lumbar joint,
  dork a lumbar and a cervical one the arms hang from; a full figure has 24); a missing
  neck becomes a joint halfway between the head and the joint it hangs from, so the head
  can still turn without turning the shoulders;
* joints without limits get the default drummer's (normal adult ranges after the AAOS,
  see ``drumtutor.core.hanim.drummer``), a spine role the figure lacks adding its range to the
  nearest spine joint it has, so the whole back bends as far as a human back;
* sticks: a site pair and a stick mesh on each wrist at the default drummer's matched
  grip, scaled to the figure's hand; feet: toe and heel sites from the foot's geometry.

A figure that lacks what drumming needs (two arms down to the wrists, two legs down to the
ankles) is refused with ``FILE: humanoid: ...``.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from drumtutor.core.base.errors import HanimError
from drumtutor.core.hanim import mesh as geo
from drumtutor.core.hanim.model import Humanoid, Joint, Mesh, Segment, Site

SIDES = ("l", "r")
ARM = ("shoulder", "elbow", "wrist")
LEG = ("hip", "knee", "ankle")
SPINE_ROLES = ("vl5", "vt6", "vt1")  # lower, middle, upper (the shoulders' parent)
NECK, HEAD, PELVIS, ROOT = "vc4", "skullbase", "sacroiliac", "HumanoidRoot"
# The joints the IK skeleton of a fitted figure keeps (the default drummer's set).
IK_JOINTS = (ROOT, PELVIS, *SPINE_ROLES, NECK, HEAD,
             *(f"{s}_{n}" for s in SIDES for n in ("sternoclavicular", *ARM, *LEG)))

# Default drummer proportions (drumtutor.core.hanim.drummer.generate), as fractions of a length of
# the figure: the fist grips the stick this far down the hand and this far in front of
# the wrist's axis; a missing foot is this long.
GRIP_DOWN = 0.45  # of the hand's length
GRIP_FORWARD = 0.064  # of the hand's length
HAND_OF_HEIGHT = 0.108
ANKLE_OF_HEIGHT = 0.039  # the ankle's height above the floor (Drillis & Contini)
TOE_OF_HEIGHT, HEEL_OF_HEIGHT, SOLE_OF_HEIGHT = 0.118, 0.034, 0.011
MAX_SLANT_DEG = 45.0  # a limb further from hanging straight down is not in the zero pose
SITE_ABOVE_SOLE = 0.02  # m: the default drummer's toe and heel sites sit this high
STICK_COLOUR = (0.86, 0.70, 0.46)


@dataclass
class Fit:
    """What fitting changed, for messages and for exporting under the figure's own names."""

    source_names: dict[str, str] = field(default_factory=dict)  # joint name now -> as read
    virtual: list[str] = field(default_factory=list)  # joints added (no geometry of their own)
    defaulted: list[str] = field(default_factory=list)  # joints given default limits
    height: float = 0.0  # m, floor to the top of the figure
    leg_length: float = 0.0  # m, thigh plus shank
    hand_length: float = 0.0


def refuse(path: Path | str | None, message: str) -> HanimError:
    return HanimError(message, str(path) if path is not None else "<humanoid>", "humanoid")


def _joint(h: Humanoid, name: str) -> Joint | None:
    for j in h.joints:
        if j.name == name:
            return j
    return None


def _is_below(j: Joint, anc: Joint) -> bool:
    return any(a is anc for a in j.path_to_root()[1:])


def check_drummable(h: Humanoid, path=None) -> None:
    """Raise ``FILE: humanoid: ...`` unless the figure has two arms and two legs."""
    for limb, names, what in (("arm", ARM, "two arms (shoulder, elbow, wrist)"),
                              ("leg", LEG, "two legs (hip, knee, ankle)")):
        for s in SIDES:
            chain = [_joint(h, f"{s}_{n}") for n in names]
            for n, j in zip(names, chain):
                if j is None:
                    raise refuse(path, f"no {s}_{n} joint: a drummer needs {what}")
            for upper, lower in itertools.pairwise(chain):
                if not _is_below(lower, upper):
                    raise refuse(path, f"{lower.name} does not hang from {upper.name}: "
                                 f"a drummer needs {what}")
            side = "left" if s == "l" else "right"
            along = chain[-1].center - chain[0].center
            if np.linalg.norm(along) < 0.05:
                raise refuse(path, f"the {side} {limb} is shorter than 5 cm")
            # The default limits are about the H-Anim zero pose's axes: a limb held out
            # (a T-pose) would get them turned by 90 degrees.
            slant = math.degrees(math.acos(max(-1.0, min(1.0, -along[1] / np.linalg.norm(along)))))
            if slant > MAX_SLANT_DEG:
                raise refuse(path, f"the {side} {limb} points {slant:.0f} degrees away from "
                             "straight down: a figure must stand in the H-Anim zero pose "
                             "(arms hanging at the sides)")


def _subtree_points(j: Joint) -> np.ndarray:
    pts = [m.positions for k in j.iter() for seg in k.segments for m in seg.meshes
           if len(m.positions)]
    return np.concatenate(pts).astype(np.float64) if pts else np.zeros((0, 3))


def _figure_extent(h: Humanoid) -> tuple[float, float]:
    """(floor y, top y) of the figure in its zero pose."""
    lo, hi = h.bounds()
    ys = [j.center[1] for j in h.joints]
    floor = min(float(lo[1]), min(ys))
    top = max(float(hi[1]), max(ys))
    return floor, top


def _assign_spine(h: Humanoid) -> tuple[dict[str, Joint], Joint]:
    """Spine role -> joint, and the joint both shoulders hang from."""
    ls, rs = _joint(h, "l_shoulder"), _joint(h, "r_shoulder")
    left = ls.path_to_root()[1:]
    right_ids = {id(j) for j in rs.path_to_root()[1:]}
    common = next(j for j in left if id(j) in right_ids)
    # Clavicles are not spine: climb above them to the trunk.
    while common.parent is not None and "clavic" in common.name:
        common = common.parent
    path = common.path_to_root()[::-1]  # root ... common
    spine = [j for j in path[1:] if j.name != PELVIS]
    roles: dict[str, Joint] = {}
    if not spine:
        return roles, common
    roles["vl5"] = next((j for j in spine if j.name == "vl5"), spine[0])
    if len(spine) >= 2:
        roles["vt1"] = spine[-1]
    if len(spine) >= 3:
        middle = spine[spine.index(roles["vl5"]) + 1:-1] or spine[1:-1]
        roles["vt6"] = next((j for j in middle if j.name == "vt6"), middle[len(middle) // 2])
    return roles, common


def _rename(h: Humanoid, joint: Joint, name: str, fit: Fit) -> None:
    if joint.name == name:
        return
    other = _joint(h, name)
    if other is not None and other is not joint:
        # A joint of that name exists but plays no role: keep it out of the way.
        other.name = f"{name}_unmapped"
        fit.source_names[other.name] = fit.source_names.pop(name, name)
    fit.source_names[name] = fit.source_names.pop(joint.name, joint.name)
    joint.name = name


def _insert_joint(h: Humanoid, name: str, parent: Joint, child: Joint | None,
                  center: np.ndarray, fit: Fit) -> Joint:
    """A geometry-less joint ``name`` at ``center`` between ``parent`` and ``child``."""
    j = Joint(name=name, center=np.asarray(center, float).copy(), source_name=name)
    j.parent = parent
    if child is not None:
        k = parent.children.index(child)
        parent.children[k] = j
        j.children = [child]
        child.parent = j
    else:
        parent.children.append(j)
    h.joints = [x for x, _ in h.iter_joints()]
    fit.virtual.append(name)
    fit.source_names[name] = ""
    return j


@lru_cache(maxsize=1)
def _default_limits() -> dict[str, tuple[tuple[float, ...], ...]]:
    """Joint name -> (llimit, ulimit, stiffness) of the default drummer (read once)."""
    from drumtutor.core.hanim.drummer import load_default_drummer

    return {j.name: (tuple(j.llimit), tuple(j.ulimit), tuple(j.stiffness))
            for j in load_default_drummer().joints if j.llimit or j.ulimit}


def _apply_limits(h: Humanoid, roles: dict[str, Joint], fit: Fit) -> None:
    d = _default_limits()
    lim = {k: (np.array(v[0]), np.array(v[1]), np.array(v[2])) for k, v in d.items()}
    # A spine role the figure lacks lends its range to the nearest one it has.
    order = list(SPINE_ROLES)
    present = [r for r in order if r in roles]
    if present:
        for r in order:
            if r in roles:
                continue
            k = order.index(r)
            near = min(present, key=lambda p: abs(order.index(p) - k))
            lo, hi, st = lim[near]
            lim[near] = (lo + lim[r][0], hi + lim[r][1], st)
    for name, (lo, hi, st) in lim.items():
        j = _joint(h, name)
        if j is None or j.llimit or j.ulimit:
            continue
        j.llimit, j.ulimit = [float(v) for v in lo], [float(v) for v in hi]
        j.stiffness = [float(v) for v in st]
        fit.defaulted.append(name)


def _rotation_between(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vector a onto unit vector b."""
    v = np.cross(a, b)
    c = float(np.dot(a, b))
    if np.linalg.norm(v) < 1e-9:
        return np.eye(3) if c > 0 else np.diag([-1.0, -1.0, 1.0])
    k = np.array([[0, -v[2], v[1]], [v[2], 0, -v[0]], [-v[1], v[0], 0]])
    return np.eye(3) + k + k @ k * (1.0 / (1.0 + c))


def _add_site(h: Humanoid, joint: Joint, name: str, pos: np.ndarray) -> None:
    seg = joint.segments[0] if joint.segments else None
    s = Site(name=name, position=np.asarray(pos, float).copy(), source_name=name)
    s.joint, s.segment = joint, seg
    joint.sites.append(s)
    h.sites.append(s)


def _add_sticks(h: Humanoid, fit: Fit, height: float) -> None:
    from drumtutor.core.hanim.drummer import generate as G

    for s, side in (("l", 1.0), ("r", -1.0)):
        if any(x.name == f"{s}_stick_tip" for x in h.sites):
            continue
        el, wr = _joint(h, f"{s}_elbow"), _joint(h, f"{s}_wrist")
        u = wr.center - el.center
        u = u / np.linalg.norm(u)
        pts = _subtree_points(wr)
        hand = float(np.max((pts - wr.center) @ u)) if len(pts) else 0.0
        if not HAND_OF_HEIGHT * 0.5 * height < hand < HAND_OF_HEIGHT * 1.5 * height:
            hand = HAND_OF_HEIGHT * height
        fit.hand_length = hand
        # The default drummer's grip, built for a hanging forearm, turned onto this one.
        rot = _rotation_between(np.array([0.0, -1.0, 0.0]), u)
        grip = wr.center + rot @ np.array([0.0, -GRIP_DOWN * hand, GRIP_FORWARD * hand])
        d = rot @ np.array([-math.sin(G.STICK_INWARD) * side * math.cos(G.STICK_DOWN),
                            -math.sin(G.STICK_DOWN),
                            math.cos(G.STICK_INWARD) * math.cos(G.STICK_DOWN)])
        butt = grip - G.STICK_GRIP * d
        tip = grip + (G.STICK_LENGTH - G.STICK_GRIP) * d
        _add_site(h, wr, f"{s}_stick_tip", tip)
        _add_site(h, wr, f"{s}_stick_butt", butt)
        pts, faces = G.tube(tuple(butt), tuple(tip), [(0.0, 0.0072), (0.55, 0.0072),
                                                     (0.85, 0.0056), (1.0, 0.0042)],
                            n=8, round0=False, round1=False, up=(0.0, 1.0, 0.0))
        pos, nrm, tri = geo.vertex_normals(np.asarray(pts, float), geo.fan(faces), 1.0)
        seg = Segment(name=f"{s}_stick", meshes=[Mesh(pos, nrm, tri, diffuse=STICK_COLOUR,
                                                         name=f"{s}_stick_shape")])
        seg.joint = wr
        wr.segments.append(seg)
        h.segments.append(seg)


def _choose_ankles(h: Humanoid, floor: float, height: float, fit: Fit) -> dict[str, Joint]:
    """The joint each foot presses the pedal with: of the ankle and the foot joints below
    it, the one nearest a human ankle's height. A figure whose "ankle" sits high up the
    shank (dork: 20 cm) would press a pedal on an arc that runs backwards; its midtarsal
    joint, 5 cm above the sole, is where its foot bends. Returns side -> the whole foot's
    top joint (for the foot's geometry)."""
    tops = {}
    for s in SIDES:
        an = _joint(h, f"{s}_ankle")
        tops[s] = an
        want = floor + ANKLE_OF_HEIGHT * height
        chain, j = [an], an
        while len(j.children) == 1 or any(c.name.endswith(("subtalar", "midtarsal"))
                                          for c in j.children):
            j = next((c for c in j.children if c.name.endswith(("subtalar", "midtarsal"))),
                     j.children[0])
            chain.append(j)
        best = min(chain, key=lambda k: abs(k.center[1] - want))
        if best is not an and abs(an.center[1] - want) > 0.04 * height:
            _rename(h, best, f"{s}_ankle", fit)
    return tops


def _add_feet(h: Humanoid, floor: float, height: float, tops: dict[str, Joint]) -> None:
    for s in SIDES:
        have = {x.name for x in h.sites}
        if f"{s}_toe_tip" in have and f"{s}_heel" in have:
            continue
        an = _joint(h, f"{s}_ankle")
        pts = _subtree_points(tops[s])
        pts = pts[pts[:, 1] < an.center[1] + 0.02] if len(pts) else pts
        if len(pts) >= 4 and np.ptp(pts[:, 2]) > 0.05 * height:
            front, back, sole = float(pts[:, 2].max()), float(pts[:, 2].min()), float(pts[:, 1].min())
        else:
            front = an.center[2] + TOE_OF_HEIGHT * height
            back = an.center[2] - HEEL_OF_HEIGHT * height
            sole = floor
        y = sole + SITE_ABOVE_SOLE
        if f"{s}_toe_tip" not in have:
            _add_site(h, an, f"{s}_toe_tip", np.array([an.center[0], y, front]))
        if f"{s}_heel" not in have:
            _add_site(h, an, f"{s}_heel", np.array([an.center[0], y, back]))


def leg_length(h: Humanoid) -> float:
    """Thigh plus shank (hip to knee to ankle centres), both legs' mean: what sizes the
    throne (the feet and soles of figures differ too much to measure from the floor)."""
    out = []
    for s in SIDES:
        hip, knee, ankle = (_joint(h, f"{s}_{n}").center for n in LEG)
        out.append(np.linalg.norm(knee - hip) + np.linalg.norm(ankle - knee))
    return float(np.mean(out))


def fit_for_drumming(h: Humanoid, path=None) -> Fit:
    """Give ``h`` (in place) what the drumming code needs; see the module docstring."""
    check_drummable(h, path)
    fit = Fit(source_names={j.name: j.name for j in h.joints})
    floor, top = _figure_extent(h)
    fit.height = top - floor
    if not 0.5 <= fit.height <= 3.0:
        raise refuse(path, f"the figure is {fit.height:.2f} m tall: a drummer is 0.5 to "
                     "3 m (H-Anim figures are in metres)")
    roles, trunk = _assign_spine(h)
    for role, j in roles.items():
        _rename(h, j, role, fit)
    head = _joint(h, HEAD)
    if head is None:
        neck = _joint(h, NECK)
        base = neck if neck is not None and _is_below(neck, trunk) else trunk
        head = _insert_joint(h, HEAD, base, None,
                             trunk.center + np.array([0.0, 0.1 * fit.height, 0.0]), fit)
    if _joint(h, NECK) is None or not _is_below(head, _joint(h, NECK)):
        between = [j for j in head.path_to_root()[1:] if _is_below(j, trunk)]
        cervical = [j for j in between if j.name.startswith("vc")]
        if cervical:
            _rename(h, next((j for j in cervical if j.name == NECK), cervical[len(cervical) // 2]),
                    NECK, fit)
        else:
            if _joint(h, NECK) is not None:  # a vc4 elsewhere in the tree plays no role
                _rename(h, _joint(h, NECK), f"{NECK}_unmapped", fit)
            # Halfway down to the joint the head hangs from: the head turns about its
            # neck, and no bone of an exported skeleton has zero length.
            _insert_joint(h, NECK, head.parent, head,
                          0.5 * (head.center + head.parent.center), fit)
    _apply_limits(h, roles, fit)
    tops = _choose_ankles(h, floor, fit.height, fit)
    fit.leg_length = leg_length(h)
    _add_sticks(h, fit, fit.height)
    _add_feet(h, floor, fit.height, tops)
    h.__dict__.pop("_name_cache", None)
    return fit
