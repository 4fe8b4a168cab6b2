"""Measures a performance the way a teacher would look at it: is each stick on its
hitpoint at the stroke's time, at a sane angle, the hand above the surface it plays, every
joint in its range, nothing going through the kit, the body or the other arm, no hand
snapping between drums, and every stroke reachable in time?

``check_performance`` samples every frame at ``CHECK_FPS`` (the fastest render rate)
through the collision model (``drumtutor.core.motion.collide``) and gives one record per stroke and
a summary; ``drumtutor check-motion`` prints them, and ``--strict`` fails on a breach of
``THRESHOLDS`` or of a posture rule.

A second pass at ``POSTURE_FPS`` (drumtutor.core.motion.posture: four times the rate, so a
snap cannot hide between two 60 fps frames) measures each hand stroke by the posture and
between-frames rules (elbows, the hand over the shoulder and over its surface, joint speeds,
tip speed, snaps, limits, collisions again) and says whether it is *clean*; the summary's
``posture`` gives the share of clean hand strokes and the count by rule.

Frames are charged to strokes so a record says what happened around it: a limb's frames to
its nearest stroke (collisions of that limb, crossings, limits), and the moves *into* a
stroke (since that hand's previous impact) to the stroke (peak tip and joint speeds).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from drumtutor.core.hanim import drummer as D
from drumtutor.core.motion import posture as P
from drumtutor.core.motion.arms import stick_angle_deg
from drumtutor.core.motion.collide import ARM_PARTS, LEG_PARTS, CollisionModel, forward_many
from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.planner import unreachable_strokes
from drumtutor.core.motion.rig import (
    RIMSHOT_TIP_TO_CONTACT,
    SIDE_PREFIX,
    rim_error,
    tip_to_contact,
)

REACH_TOLERANCE = 0.01  # a stroke whose contact misses by more is unreachable
LIMIT_EPS = 1e-6
CHECK_FPS = 60.0  # every frame at the fastest render rate (render-video --fps 60)
SWEEP_FPS = CHECK_FPS  # the name older code used
# What --strict fails on: the bar every demo must meet on every tested kit and tempo.
THRESHOLDS = {
    "collision_mm": 5.0,  # deepest penetration of any pair
    "tip_speed_mps": 15.0,  # stick tip speed in the air
}
HAND_SIDE = {"RH": "RH", "LH": "LH", "RF": "RH", "LF": "LH"}  # limb -> body side


@dataclass
class StrokeCheck:
    time: float
    hitpoint: str
    kind: str
    limb: str | None
    velocity: int
    tip_error_m: float | None
    stick_angle_deg: float | None
    limit_violations: int
    crossings: int
    unreachable: bool
    # Deepest penetration (mm) of a pair involving this stroke's limb around the stroke,
    # the pair and when; 0 / None when nothing of the limb touches anything.
    collision_mm: float = 0.0
    collision_pair: str | None = None
    collision_time: float | None = None
    # Hand strokes: the hand's (wrist and fist) least height above the struck surface at
    # impact, along its normal (m; negative: below it).
    hand_height_m: float | None = None
    # Peak stick-tip speed in the air (m/s) and peak arm-joint angular speed (deg/s) on
    # the way into this stroke, since the hand's previous impact.
    tip_speed_mps: float | None = None
    joint_speed_dps: float | None = None
    joint: str | None = None
    # The thighs' least clearance from the kit (mm; negative: penetration) near the stroke.
    thigh_clearance_mm: float | None = None
    # The trunk at the stroke (drumtutor.core.motion.torso): turned (+ to the left) and leant
    # forward beyond the seated lean, degrees.
    torso_yaw_deg: float | None = None
    torso_lean_deg: float | None = None
    # Posture and between-frames figures at POSTURE_FPS (drumtutor.core.motion.posture),
    # hand strokes only, over the frames nearest this stroke (positions) or the moves into
    # it (speeds): the elbow's least distance in front of the trunk's frontal plane (mm,
    # negative: behind), the upper arm's largest angle from hanging, the wrist's largest
    # height over what it may reach (mm, positive: too high), peak joint speeds, the peak tip
    # speed in the air, the peak wrist/elbow point speed, the deepest collision of the
    # limb, arm joint-limit violations; the rules breached and whether the stroke is clean.
    elbow_forward_mm: float | None = None
    upper_arm_deg: float | None = None
    hand_over_shoulder_mm: float | None = None
    shoulder_speed_dps: float | None = None
    elbow_speed_dps: float | None = None
    wrist_speed_dps: float | None = None
    air_tip_speed_mps: float | None = None
    snap_mps: float | None = None
    sub_collision_mm: float | None = None
    sub_collision_pair: str | None = None
    arm_limit_violations: int | None = None
    rules: list[str] | None = None
    clean: bool | None = None


@dataclass
class Sweep:
    """Every frame of the performance through the collision model."""

    times: np.ndarray  # (F,)
    poses: np.ndarray  # (F, J, 3)
    pen: np.ndarray  # (F, P) signed penetration, m
    model: CollisionModel
    ends: tuple[np.ndarray, np.ndarray] = field(default=None)  # body capsule ends (F, C, 3)
    # Per frame, the deepest pair of each of GROUPS: depth (F, G) and pair index (F, G).
    group_depth: np.ndarray = field(default=None)
    group_pair: np.ndarray = field(default=None)


GROUPS = ("RH", "LH", "RF", "LF", "crossing", "thigh")


def limit_violations(perf: Performance, angles: np.ndarray) -> int:
    sk = perf.rig.skel
    return int(np.count_nonzero((angles < sk.llimit - LIMIT_EPS) | (angles > sk.ulimit + LIMIT_EPS)))


def _violations(perf: Performance, poses: np.ndarray) -> np.ndarray:
    """(F,) joint-limit violations per pose (F, J, 3)."""
    sk = perf.rig.skel
    bad = (poses < sk.llimit - LIMIT_EPS) | (poses > sk.ulimit + LIMIT_EPS)
    return bad.reshape(len(poses), -1).sum(axis=1)


def arms_cross(perf: Performance, angles: np.ndarray) -> bool:
    """Do the two arms or sticks interpenetrate in this pose?"""
    model = collision_model(perf)
    pen = model.penetrations(angles[None])
    return bool((pen[0, _crossing_pairs(model)] > 0.0).any())


def collision_model(perf: Performance) -> CollisionModel:
    model = getattr(perf, "_collision_model", None)
    if model is None:
        model = CollisionModel.build(perf.rig, perf.kit)
        perf._collision_model = model
    return model


def _crossing_pairs(model: CollisionModel) -> np.ndarray:
    """Arm against arm (upper arm, forearm, stick) of the two sides: what clearance.py
    keeps apart and check-motion has always called a crossing."""
    sel = model.pairs_where(body_kinds=("upper", "fore", "stick"),
                            other_kinds=("upper", "fore", "stick"))
    return np.array([p for p in sel
                     if model.body[model.pairs[p, 0]].side != model.body[model.pairs[p, 1]].side],
                    np.int64)


def sweep(perf: Performance, fps: float = CHECK_FPS) -> Sweep:
    model = collision_model(perf)
    times = np.arange(0.0, perf.length + 0.5 / fps, 1.0 / fps)
    poses = perf.angles_many(times)
    part, trim = model.contacts(perf.strokes, times)
    ends = model.endpoints(poses)
    pen = model.penetrations(poses, part, trim, ends)
    limbs = _limb_pairs(model)
    groups = [limbs[g] for g in GROUPS[:4]] + [
        _crossing_pairs(model), model.pairs_where(body_kinds=("thigh",), kit_roles="*")]
    depth, pair = model.group_max(pen, groups)
    return Sweep(times, poses, pen, model, ends, depth, pair)


def _limb_pairs(model: CollisionModel) -> dict[str, np.ndarray]:
    """Limb -> the pairs that involve it (its arm and stick, or its leg)."""
    out = {}
    for limb, side in HAND_SIDE.items():
        kinds = ARM_PARTS if limb in ("RH", "LH") else LEG_PARTS
        sel = [p for p, (i, j) in enumerate(model.pairs)
               if (model.body[i].kind in kinds and model.body[i].side == side)
               or (model.pair_kind[p] == 1 and model.body[j].kind in kinds
                   and model.body[j].side == side)]
        out[limb] = np.array(sel, np.int64)
    return out


def _group_argmax(keys: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(group keys, index of the largest value in each group) for int ``keys``."""
    if not len(keys):
        return keys, keys
    order = np.lexsort((values, keys))
    last = np.r_[np.flatnonzero(np.diff(keys[order])), len(order) - 1]
    return keys[order[last]], order[last]


def _nearest(times: np.ndarray, at: np.ndarray) -> np.ndarray:
    """For each of ``times``, the index of the nearest of the sorted ``at``."""
    k = np.clip(np.searchsorted(at, times), 1, len(at) - 1) if len(at) > 1 else np.zeros(
        len(times), int)
    if len(at) > 1:
        k = k - ((times - at[k - 1]) < (at[k] - times))
    return k


def check_performance(perf: Performance, fps: float = CHECK_FPS,
                      posture_fps: float | None = P.POSTURE_FPS
                      ) -> tuple[list[StrokeCheck], dict]:
    """``posture_fps``: the rate of the posture pass (None: no posture pass)."""
    out, summary = _check(perf, fps)
    if posture_fps:
        summary["posture"] = posture_pass(perf, out, posture_fps)
        summary["breaches"] = breaches(summary)
    return out, summary


def _check(perf: Performance, fps: float) -> tuple[list[StrokeCheck], dict]:
    late = set(unreachable_strokes(perf.kit, perf.strokes))
    m = perf.kit.world_matrices()
    sw = sweep(perf, fps)
    model = sw.model
    sk = perf.rig.skel
    strokes = perf.strokes
    out: list[StrokeCheck] = []
    step = 60.0 / perf.tempo / 8.0
    at_strokes = perf.angles_many(np.array([s.time for s in strokes])) if strokes else None
    ends_at = model.endpoints(at_strokes) if strokes else None
    cap = {b.name: i for i, b in enumerate(model.body)}
    toes = {f: sk.site(f"{SIDE_PREFIX[f]}_toe_tip") for f in ("RF", "LF")}
    pos_at, rot_at = forward_many(perf.rig, at_strokes) if strokes else (None, None)
    where: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    for i, s in enumerate(strokes):
        tip_err = angle = hand_h = None
        if s.hitpoint not in where:
            where[s.hitpoint] = (perf.kit.hitpoint_world(s.hitpoint, m),
                                 perf.kit.hitpoint_normal(s.hitpoint, m))
        p, n = where[s.hitpoint]
        if s.limb in ("RH", "LH"):
            st = cap.get(f"{SIDE_PREFIX[s.limb]}_stick")
            if st is not None:
                butt, tip = ends_at[0][i, st], ends_at[1][i, st]
            else:
                butt, tip = perf.rig.stick(at_strokes[i], s.limb)
            d = (tip - butt) / np.linalg.norm(tip - butt)
            part = perf.kit.hitpoint_ref(s.hitpoint).part
            reach = tip_to_contact(s.kind, part.role)
            contact = tip - d * reach
            if reach == RIMSHOT_TIP_TO_CONTACT:  # a rimshot strikes the rim anywhere along it
                tip_err = rim_error(contact, m[part.id][:3, 3], n, p)
            else:
                tip_err = float(np.linalg.norm(contact - p))
            angle = stick_angle_deg(d, n)
            h = cap.get(f"{SIDE_PREFIX[s.limb]}_hand")
            if h is not None:
                wrist, fist = ends_at[0][i, h], ends_at[1][i, h]
                hand_h = float(min((wrist - p) @ n, (fist - p) @ n))
        elif s.limb in ("RF", "LF"):
            pedal = perf.rig.foot_pedal.get(s.limb)
            j, off = toes[s.limb]
            toe = pos_at[i, j] + rot_at[i, j] @ off
            tip_err = float(np.linalg.norm(toe - (p if pedal is None else pedal)))
        out.append(StrokeCheck(s.time, s.hitpoint, s.kind, s.limb, s.velocity, tip_err, angle, 0,
                               0, i in late or (tip_err is not None and tip_err > REACH_TOLERANCE),
                               hand_height_m=hand_h))
    if not strokes:
        return out, summarize(out, sw, perf)
    # Limits around each stroke, from the upswing to the rebound (between frames too).
    offsets = step * np.array([-2.0, -1.0, 0.0, 0.5, 1.0])
    window = np.array([s.time for s in strokes])[:, None] + offsets[None]
    viol = _violations(perf, perf.angles_many(window.ravel())).reshape(window.shape).sum(axis=1)
    for c, v in zip(out, viol):
        c.limit_violations += int(v)
    # Every frame: charged to the nearest stroke of the limb concerned.
    times = sw.times
    hand_idx = np.array([i for i, s in enumerate(strokes) if s.limb in ("RH", "LH")], int)
    cross = sw.group_depth[:, GROUPS.index("crossing")] > 0.0
    fviol = _violations(perf, sw.poses)
    if len(hand_idx):
        k = hand_idx[_nearest(times, np.array([strokes[i].time for i in hand_idx]))]
        viol_acc = np.zeros(len(strokes), int)
        cross_acc = np.zeros(len(strokes), int)
        np.add.at(viol_acc, k, fviol)
        np.add.at(cross_acc, k, cross.astype(int))
        for i in hand_idx:
            out[i].limit_violations += int(viol_acc[i])
            out[i].crossings += int(cross_acc[i])
    for g, limb in enumerate(GROUPS[:4]):
        idx = np.array([i for i, s in enumerate(strokes) if s.limb == limb], int)
        if not len(idx):
            continue
        depth, pair = sw.group_depth[:, g], sw.group_pair[:, g]
        k = _nearest(times, np.array([strokes[i].time for i in idx]))
        groups, frames = _group_argmax(k, depth)
        for n, f in zip(groups, frames):
            if depth[f] > 0.0 and pair[f] >= 0:
                i = idx[n]
                out[i].collision_mm = float(depth[f]) * 1000.0
                out[i].collision_pair = model.pair_names[pair[f]]
                out[i].collision_time = float(times[f])
    # Thigh clearance near every stroke.
    clear = -sw.group_depth[:, GROUPS.index("thigh")].astype(float)
    if len(times) and np.isfinite(clear).all():
        k = _nearest(times, np.array([s.time for s in strokes]))
        per = np.full(len(strokes), np.inf)
        np.minimum.at(per, k, clear)
        # Strokes at the same time share frames: each also gets the frame nearest to it.
        own = _nearest(np.array([s.time for s in strokes]), times)
        per = np.minimum(per, clear[own])
        for c, v in zip(out, per):
            if np.isfinite(v):
                c.thigh_clearance_mm = float(v) * 1000.0
    _speeds(perf, sw, out)
    _torso(perf, out)
    return out, summarize(out, sw, perf)


def _torso(perf: Performance, out: list[StrokeCheck]) -> None:
    torso = getattr(perf, "torso", None)
    if torso is None or not out:
        return
    deg = torso.degrees_at(np.array([c.time for c in out]))
    for c, (yaw, lean) in zip(out, deg):
        c.torso_yaw_deg = round(float(yaw), 3)
        c.torso_lean_deg = round(float(lean), 3)


def _speeds(perf: Performance, sw: Sweep, out: list[StrokeCheck]) -> None:
    """Peak in-air tip speed and arm-joint angular speed on the way into each hand stroke."""
    model = sw.model
    times = sw.times
    if len(times) < 2:
        return
    dt = np.diff(times)
    sk = perf.rig.skel
    for limb in ("RH", "LH"):
        idx = [i for i, s in enumerate(perf.strokes) if s.limb == limb]
        if not idx:
            continue
        stick = next((c for c, b in enumerate(model.body)
                      if b.kind == "stick" and b.side == limb), None)
        impacts = np.array([perf.strokes[i].time for i in idx])
        # Interval k (times[k] .. times[k+1]) goes into the first impact at or after its end.
        into = np.searchsorted(impacts, times[1:] - 1e-9)
        # Intervals that hold an impact strictly inside are the bounce, not flight.
        held = np.searchsorted(impacts, times[:-1] + 1e-9) < np.searchsorted(
            impacts, times[1:] - 1e-9)
        into = np.minimum(into, len(idx) - 1)
        if stick is not None:
            tip = sw.ends[1][:, stick]
            v = np.linalg.norm(np.diff(tip, axis=0), axis=1) / dt
            v[held] = 0.0
            peak = np.zeros(len(idx))
            np.maximum.at(peak, into, v)
            for n, i in enumerate(idx):
                out[i].tip_speed_mps = float(peak[n])
        joints = perf.rig.arms[limb].chain.joints
        w = np.linalg.norm(np.diff(sw.poses[:, joints], axis=0), axis=2) / dt[:, None]
        j_best = w.argmax(axis=1)
        wmax = w[np.arange(len(w)), j_best]
        # The fastest interval of each group (by the stroke it goes into).
        for k in _group_argmax(into, wmax)[1]:
            n = into[k]
            i = idx[n]
            out[i].joint_speed_dps = float(math.degrees(wmax[k]))
            out[i].joint = sk.names[joints[j_best[k]]] if wmax[k] > 0 else None


SPEED_JOINTS = (("shoulder", "shoulder_speed"), ("elbow", "elbow_speed"), ("wrist", "wrist_speed"))


def posture_pass(perf: Performance, out: list[StrokeCheck], fps: float = P.POSTURE_FPS) -> dict:
    """Fills the posture fields of every hand stroke in ``out`` from a sweep at ``fps``
    and returns the summary's ``posture`` section."""
    sw = sweep(perf, fps)
    times = sw.times
    sk = perf.rig.skel
    pos, rot = forward_many(perf.rig, sw.poses)
    low, high = _trunk_joints(sk)
    left, up, fwd = P.trunk_frame(pos[:, sk.index(D.L_SHOULDER)], pos[:, sk.index(D.R_SHOULDER)],
                                  pos[:, low], pos[:, high])
    m = perf.kit.world_matrices()
    model = sw.model
    behind_share = {}
    for g, limb in enumerate(("RH", "LH")):
        idx = np.array([i for i, c in enumerate(out) if c.limb == limb], int)
        pre = SIDE_PREFIX[limb]
        sh, el, wr = (sk.index(f"{pre}_{n}") for n in ("shoulder", "elbow", "wrist"))
        fwd_e, _, raised = P.elbow_offsets(pos[:, sh], pos[:, el], left, up, fwd, limb)
        behind_share[limb] = round(float(np.mean(fwd_e < -P.BOUNDS["elbow_behind_m"])), 4) \
            if len(times) else 0.0
        if not len(idx) or len(times) < 2:
            continue
        impacts = np.array([out[i].time for i in idx])
        k = P.nearest(times, impacts)
        kin = P.into(times, impacts)
        n = len(idx)
        target_y = np.array([perf.kit.hitpoint_world(out[i].hitpoint, m)[1] for i in idx])
        over = P.hand_over_shoulder(pos[:, wr, 1], pos[:, sh, 1], times, impacts, target_y)
        own = P.nearest(impacts, times)  # each stroke's own frame, should none be nearest it
        e_min = -P.frame_max(k, -fwd_e, own)
        r_max = P.frame_max(k, raised, own)
        o_max = P.frame_max(k, over, own)
        speeds = {}
        for joint, key in SPEED_JOINTS:
            j = sk.index(f"{pre}_{joint}")
            w = P.relative_angular_speed(rot[:, j], rot[:, int(sk.parent[j])], times)
            speeds[key] = P.per_stroke_max(kin, w, n, 0.0)[0]
        snap = np.maximum(P.point_speed(pos[:, wr], times), P.point_speed(pos[:, el], times))
        snap_max = P.per_stroke_max(kin, snap, n, 0.0)[0]
        stick = next((c for c, b in enumerate(model.body)
                      if b.kind == "stick" and b.side == limb), None)
        tip_max = np.zeros(n)
        if stick is not None:
            v = P.point_speed(sw.ends[1][:, stick], times)
            v[P.held_intervals(times, impacts)] = 0.0
            tip_max = P.per_stroke_max(kin, v, n, 0.0)[0]
        depth, pair = sw.group_depth[:, g], sw.group_pair[:, g]
        d_max, d_at = P.per_stroke_max(k, depth.astype(float), n, 0.0)
        joints = perf.rig.arms[limb].chain.joints
        a = sw.poses[:, joints]
        viol = ((a < sk.llimit[joints] - LIMIT_EPS) | (a > sk.ulimit[joints] + LIMIT_EPS)
                ).reshape(len(a), -1).sum(axis=1)
        v_acc = np.zeros(n, int)
        np.add.at(v_acc, k, viol)
        for s, i in enumerate(idx):
            c = out[i]
            c.elbow_forward_mm = round(float(e_min[s]) * 1000.0, 2)
            c.upper_arm_deg = round(float(r_max[s]), 2)
            c.hand_over_shoulder_mm = round(float(o_max[s]) * 1000.0, 2)
            for _, key in SPEED_JOINTS:
                setattr(c, key + "_dps", round(float(speeds[key][s]), 1))
            c.air_tip_speed_mps = round(float(tip_max[s]), 3)
            c.snap_mps = round(float(snap_max[s]), 3)
            c.sub_collision_mm = round(max(float(d_max[s]), 0.0) * 1000.0, 2)
            f = d_at[s]
            c.sub_collision_pair = (model.pair_names[pair[f]]
                                    if f >= 0 and depth[f] > 0.0 and pair[f] >= 0 else None)
            c.arm_limit_violations = int(v_acc[s])
            c.rules = stroke_rules(c)
            c.clean = not c.rules
    return posture_summary(out, fps, behind_share)


def _trunk_joints(sk) -> tuple[int, int]:
    """(low, high) joints of the trunk's up axis: the lower spine (vl5) and the joint both
    shoulders hang from (vt1 on the default drummer). A humanoid without a vl5 uses its
    root; the high joint is found from the shoulders, whatever its name."""
    def chain(j: int) -> list[int]:
        out = []
        while j >= 0:
            out.append(j)
            j = int(sk.parent[j])
        return out

    left, right = chain(sk.index(D.L_SHOULDER)), chain(sk.index(D.R_SHOULDER))
    high = next(j for j in left if j in set(right))
    names = set(sk.names)
    low = sk.index(D.LOWER_SPINE) if D.LOWER_SPINE in names else chain(high)[-1]
    return low, high


def stroke_rules(c: StrokeCheck) -> list[str]:
    """The posture rules (drumtutor.core.motion.posture.RULES) a hand stroke breaches."""
    b = P.BOUNDS
    hits = {
        "collision": (c.sub_collision_mm or 0.0) > b["collision_mm"],
        "elbow_behind": c.elbow_forward_mm is not None
        and -c.elbow_forward_mm > b["elbow_behind_m"] * 1000.0,
        "upper_arm_raised": (c.upper_arm_deg or 0.0) > b["upper_arm_deg"],
        "hand_over_shoulder": (c.hand_over_shoulder_mm or -1.0) > b["hand_over_shoulder_m"] * 1000.0,
        "hand_below_surface": P.hand_height_breach(c.hand_height_m, c.kind),
        "shoulder_speed": (c.shoulder_speed_dps or 0.0) > b["shoulder_speed_dps"],
        "elbow_speed": (c.elbow_speed_dps or 0.0) > b["elbow_speed_dps"],
        "wrist_speed": (c.wrist_speed_dps or 0.0) > b["wrist_speed_dps"],
        "tip_speed": (c.air_tip_speed_mps or 0.0) > b["tip_speed_mps"],
        "snap": (c.snap_mps or 0.0) > b["snap_mps"],
        "joint_limits": bool(c.arm_limit_violations),
        "unreachable": bool(c.unreachable),
    }
    return [r for r in P.RULES if hits[r]]


# What each rule's worst case is judged by: the stroke field and whether larger is worse.
RULE_FIGURE = {
    "collision": ("sub_collision_mm", 1), "elbow_behind": ("elbow_forward_mm", -1),
    "upper_arm_raised": ("upper_arm_deg", 1), "hand_over_shoulder": ("hand_over_shoulder_mm", 1),
    "hand_below_surface": ("hand_height_m", -1), "shoulder_speed": ("shoulder_speed_dps", 1),
    "elbow_speed": ("elbow_speed_dps", 1), "wrist_speed": ("wrist_speed_dps", 1),
    "tip_speed": ("air_tip_speed_mps", 1), "snap": ("snap_mps", 1),
    "joint_limits": ("arm_limit_violations", 1), "unreachable": ("tip_error_m", 1),
}


def posture_summary(out: list[StrokeCheck], fps: float, behind_share: dict) -> dict:
    hand = [c for c in out if c.limb in ("RH", "LH") and c.rules is not None]
    by_rule = {r: sum(r in c.rules for c in hand) for r in P.RULES}
    worst = {}
    for r, (name, sign) in RULE_FIGURE.items():
        bad = [c for c in hand if r in c.rules and getattr(c, name) is not None]
        if bad:
            w = max(bad, key=lambda c: sign * getattr(c, name))
            worst[r] = {"value": getattr(w, name), "time": round(w.time, 4), "limb": w.limb,
                        "hitpoint": w.hitpoint}
    clean = sum(c.clean for c in hand)
    return {"fps": float(fps), "hand_strokes": len(hand), "clean": clean,
            "clean_share": round(clean / len(hand), 6) if hand else 1.0,
            "by_rule": by_rule, "worst": worst, "elbow_behind_frame_share": behind_share,
            "bounds": dict(P.BOUNDS)}


def _collisions(sw: Sweep, floor_mm: float = 1.0) -> list[dict]:
    """Pairs that penetrate deeper than ``floor_mm`` anywhere, deepest first."""
    if not len(sw.times):
        return []
    deepest = sw.pen.max(axis=0)
    out = []
    for p in np.flatnonzero(deepest * 1000.0 > floor_mm):
        col = sw.pen[:, p]
        over = np.flatnonzero(col * 1000.0 > THRESHOLDS["collision_mm"])
        f = int(np.argmax(col))
        out.append({
            "pair": sw.model.pair_names[p],
            "max_mm": round(float(col[f]) * 1000.0, 2),
            "time": round(float(sw.times[f]), 4),
            "frames_over_threshold": len(over),
            "first_over": None if not len(over) else round(float(sw.times[over[0]]), 4),
            "last_over": None if not len(over) else round(float(sw.times[over[-1]]), 4),
        })
    out.sort(key=lambda c: -c["max_mm"])
    return out


def summarize(checks: list[StrokeCheck], sw: Sweep | None = None,
              perf: Performance | None = None) -> dict:
    hand = [c for c in checks if c.limb in ("RH", "LH")]
    angles = [c.stick_angle_deg for c in hand if c.stick_angle_deg is not None]
    tip = [c.stick_angle_deg for c in hand if c.kind == "tip"]
    edge = [c.stick_angle_deg for c in hand if c.kind == "shoulder"]
    errs = [c.tip_error_m for c in hand if c.tip_error_m is not None]
    feet = [c.tip_error_m for c in checks if c.limb in ("RF", "LF")]
    out = {
        "strokes": len(checks),
        "hand_strokes": len(hand),
        "max_tip_error_m": max(errs, default=0.0),
        "max_toe_error_m": max(feet, default=0.0),
        "min_stick_angle_deg": min(angles, default=None),
        "max_stick_angle_deg": max(angles, default=None),
        "tip_stroke_angle_deg": [min(tip), max(tip)] if tip else None,
        "edge_stroke_angle_deg": [min(edge), max(edge)] if edge else None,
        "limit_violations": sum(c.limit_violations for c in checks),
        "crossings": sum(c.crossings for c in checks),
        "unreachable": sum(c.unreachable for c in checks),
    }
    tip_hands = [c for c in hand if c.kind == "tip" and c.hand_height_m is not None]
    low = min(tip_hands, key=lambda c: c.hand_height_m, default=None)
    out["min_tip_hand_height_m"] = None if low is None else low.hand_height_m
    out["min_tip_hand_height_at"] = None if low is None else [low.time, low.hitpoint, low.limb]
    out["tip_strokes_hand_below"] = sum(c.hand_height_m <= 0.0 for c in tip_hands)
    fast = max((c for c in hand if c.tip_speed_mps is not None),
               key=lambda c: c.tip_speed_mps, default=None)
    out["max_tip_speed_mps"] = None if fast is None else fast.tip_speed_mps
    out["max_tip_speed_into"] = None if fast is None else [fast.time, fast.hitpoint, fast.limb]
    snap = max((c for c in hand if c.joint_speed_dps is not None),
               key=lambda c: c.joint_speed_dps, default=None)
    out["max_joint_speed_dps"] = None if snap is None else snap.joint_speed_dps
    out["max_joint_speed_joint"] = None if snap is None else snap.joint
    out["max_joint_speed_into"] = None if snap is None else [snap.time, snap.hitpoint, snap.limb]
    if sw is not None:
        cols = _collisions(sw)
        out["fps"] = float(round(1.0 / (sw.times[1] - sw.times[0]), 3)) if len(sw.times) > 1 else None
        out["frames"] = len(sw.times)
        out["max_penetration_mm"] = cols[0]["max_mm"] if cols else 0.0
        out["max_penetration_pair"] = cols[0]["pair"] if cols else None
        out["max_penetration_time"] = cols[0]["time"] if cols else None
        out["collisions"] = cols
        depth = sw.group_depth[:, GROUPS.index("thigh")] if len(sw.times) else np.zeros(0)
        if len(depth) and np.isfinite(depth).all():
            f = int(np.argmax(depth))
            out["min_thigh_clearance_mm"] = round(-float(depth[f]) * 1000.0, 2)
            out["min_thigh_clearance_pair"] = sw.model.pair_names[
                sw.group_pair[f, GROUPS.index("thigh")]]
        else:
            out["min_thigh_clearance_mm"] = None
            out["min_thigh_clearance_pair"] = None
    torso = getattr(perf, "torso", None) if perf is not None else None
    if torso is not None and sw is not None and len(sw.times):
        deg = torso.degrees_at(sw.times)
        out["max_torso_yaw_deg"] = round(float(np.abs(deg[:, 0]).max()), 3)
        out["max_torso_lean_deg"] = round(float(np.abs(deg[:, 1]).max()), 3)
    out["breaches"] = breaches(out)
    return out


def breaches(summary: dict) -> list[str]:
    """What ``--strict`` fails on, one readable line each."""
    out = []
    pen = summary.get("max_penetration_mm")
    if pen is not None and pen > THRESHOLDS["collision_mm"]:
        out.append(f"collision {pen:.1f} mm > {THRESHOLDS['collision_mm']:g} mm "
                   f"({summary['max_penetration_pair']} at {summary['max_penetration_time']:.3f} s)")
    below = summary.get("tip_strokes_hand_below", 0)
    if below:
        t, hid, limb = summary["min_tip_hand_height_at"]
        out.append(f"{below} tip strokes with the hand not above the surface (lowest "
                   f"{summary['min_tip_hand_height_m'] * 1000:.0f} mm: {limb} on {hid} at {t:.3f} s)")
    v = summary.get("max_tip_speed_mps")
    if v is not None and v > THRESHOLDS["tip_speed_mps"]:
        t, hid, limb = summary["max_tip_speed_into"]
        out.append(f"tip speed {v:.1f} m/s > {THRESHOLDS['tip_speed_mps']:g} m/s in the air "
                   f"({limb} into {hid} at {t:.3f} s)")
    if summary["limit_violations"]:
        out.append(f"{summary['limit_violations']} joint-limit violations")
    if summary["unreachable"]:
        out.append(f"{summary['unreachable']} unreachable strokes")
    post = summary.get("posture")
    if post and post["clean"] < post["hand_strokes"]:
        rules = ", ".join(f"{r} {n}" for r, n in post["by_rule"].items() if n)
        out.append(f"posture: {post['hand_strokes'] - post['clean']} of {post['hand_strokes']} "
                   f"hand strokes not clean at {post['fps']:g} fps ({rules})")
    return out


def _record(c: StrokeCheck) -> dict:
    d = {f.name: getattr(c, f.name) for f in fields(c)}
    if all(v is None or isinstance(v, (bool, int, float, str)) for v in d.values()):
        return d  # what asdict gives, without its deep copy of every value
    return asdict(c)


def to_json(checks: list[StrokeCheck], summary: dict) -> dict:
    return {"strokes": [_record(c) for c in checks], "summary": summary}
