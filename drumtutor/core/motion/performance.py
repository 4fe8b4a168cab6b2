"""The whole performance of a song on a kit: strokes with their limbs, and the drummer's
pose and the drums' motion at any time. Built once per (kit, song, tempo, planner); then
``angles_at(t)`` / ``scene_pose(t)`` are cheap, pure lookups."""
from __future__ import annotations

import copy
from dataclasses import dataclass

import numpy as np

from drumtutor.core.hanim import drummer as D
from drumtutor.core.kit.model import Kit
from drumtutor.core.motion import clearance, drums, reroute
from drumtutor.core.motion.arms import ArmPlanner, ArmTrack, build_arm_track
from drumtutor.core.motion.collide import forward_many
from drumtutor.core.motion.head import HEAD_CLOCK, head_angles
from drumtutor.core.motion.legs import build_foot_track
from drumtutor.core.motion.pedals import pedal_transforms
from drumtutor.core.motion.plan import planned_strokes, reach_table
from drumtutor.core.motion.pose import HIHAT_TOP, ScenePose
from drumtutor.core.motion.rig import SIDE_PREFIX, DrummerRig, euler_matrix, hihat_foot, pedal_parts
from drumtutor.core.motion.torso import TorsoTrack, plan_torso, resolve_arms, runs, scaled
from drumtutor.core.song.model import Song
from drumtutor.core.timeline.strokes import Stroke, length_seconds
from drumtutor.core.timeline.tempomap import played_tempos

PEDAL_LAG = 0.015  # s: the pedal board follows the foot this late
HIHAT_GAP = 0.015  # m: the top cymbal's lift off the bottom one, fully open
NECK_SHARE = 0.6  # of the head's turn taken by the neck, the rest by the skull base
HANDS = ("RH", "LH")
FEET = ("RF", "LF")
# A turned passage is kept where it plays as cleanly as check-motion asks with a margin
# (reroute's figures: 3 mm, 14 m/s), or no worse than upright.
TURN_KEEP_DEPTH = 0.003  # m
TURN_KEEP_SPEED = 14.0  # m/s
TURN_CHECK_FPS = 60.0  # check-motion's frames
TURN_LEVELS = (1.0, 0.5)  # a passage that plays worse turned is tried at half, then upright


@dataclass
class Performance:
    kit: Kit
    song: Song
    tempo: float
    strokes: list[Stroke]
    length: float
    rig: DrummerRig
    arms: dict[str, ArmTrack]
    feet: dict[str, ArmTrack]
    head_yaw_pitch: np.ndarray  # (N, 2) on the 50 ms clock
    planner: ArmPlanner
    _times: list[float] | None = None
    _world: dict | None = None
    torso: TorsoTrack | None = None  # the trunk's turn and lean (drumtutor.core.motion.torso)

    @classmethod
    def build(cls, kit: Kit, song: Song, tempo: float | None = None, planner: str | None = None,
              block: int | None = None, loops: int = 1, rig: DrummerRig | None = None,
              figure=None) -> Performance:
        """``figure``: which humanoid plays (drumtutor.core.motion.figure; None: the default)."""
        tempo = float(tempo or song.tempo)
        own_rig = rig is not None
        rig = rig or DrummerRig.for_kit(kit, figure)
        ap = ArmPlanner(rig, kit)
        # The reach table the sticking was planned with (kept in memory and on disk by the
        # kit's geometry), so the impacts of hitpoints the song never strikes are not solved
        # again; made with this planner when it is not there. A rig of the caller's own
        # has a reach of its own.
        reach = ap.reach() if own_rig else reach_table(kit, figure, planner=ap)
        ss = planned_strokes(kit, song, tempo, block, loops, planner, reach=reach)
        length = length_seconds(song, tempo, block, loops)
        # the longest bar, each block by its meter and tempo (written as before: same bits)
        tempos = played_tempos(song, tempo)
        bar = max(song.meter_of(i).bar_steps * 60.0 / t / 8.0 for i, t in enumerate(tempos))
        # Each block's strokes are timed by its own tempo (a slow block's downstrokes and
        # rebounds are its sixteenths and thirty-seconds, not the song's).
        arms = {h: build_arm_track(ap, h, [(i, s) for i, s in enumerate(ss) if s.limb == h],
                                   tempo, bar, length, tempos) for h in HANDS}
        hh_foot, hh_part = hihat_foot(kit)
        hh_strokes = [s for s in ss if hh_part and s.hitpoint.split("/", 1)[0] == hh_part]
        feet = {f: build_foot_track(rig, f, [(i, s) for i, s in enumerate(ss) if s.limb == f],
                                    tempo, length, hh_strokes if f == hh_foot else None,
                                    tempos)
                for f in FEET}
        perf = cls(kit, song, tempo, ss, length, rig, arms, feet, np.zeros((1, 2)), ap)
        clearance.repair(ap, arms, perf._body_angles, length, ss)
        reroute.reroute(ap, arms, ss, length)  # what still goes through the kit or body
        # The trunk turns toward what the arm would reach badly; the arm keys there are
        # solved again from the turned shoulders (after the repairs, which solve upright).
        perf.torso = plan_torso(ap, ss, length)
        perf.arms = _verified_turns(perf, ap)
        perf.head_yaw_pitch = perf._head_track()
        return perf

    # ---- poses ---------------------------------------------------------------------------
    def _body_angles(self, times: np.ndarray) -> np.ndarray:
        """Arms and feet at ``times`` (F,), head level: (F, J, 3)."""
        out = np.repeat(self.rig.seated[None], len(times), axis=0)
        if self.torso is not None:
            self.torso.apply(self.rig, out, times)
        for track in (*self.arms.values(), *self.feet.values()):
            out[:, track.joints] = track.sample(times)
        return out

    def _head_track(self) -> np.ndarray:
        times = np.arange(0.0, self.length + HEAD_CLOCK, HEAD_CLOCK)
        pos, rot = forward_many(self.rig, self._body_angles(times))  # one compiled loop
        mids = np.zeros((len(times), 3))
        for side in HANDS:  # the head looks between the two stick tips
            j, off = self.rig.skel.site(f"{SIDE_PREFIX[side]}_stick_tip")
            mids += 0.5 * (pos[:, j] + rot[:, j] @ off)
        eye = self.rig.joint_world(self.rig.seated, D.HEAD)
        sk = self.rig.skel
        neck, skull = self.rig.head_joints
        lo = np.array([sk.llimit[neck, 1] + sk.llimit[skull, 1], sk.llimit[neck, 0] + sk.llimit[skull, 0]])
        hi = np.array([sk.ulimit[neck, 1] + sk.ulimit[skull, 1], sk.ulimit[neck, 0] + sk.ulimit[skull, 0]])
        return head_angles(times, mids, eye, (lo, hi))

    def angles_many(self, times) -> np.ndarray:
        """The drummer's joint angles (F, J, 3) at ``times`` (F,) seconds."""
        times = np.atleast_1d(np.asarray(times, float))
        out = self._body_angles(times)
        k = times / HEAD_CLOCK
        i0 = np.clip(np.floor(k).astype(int), 0, len(self.head_yaw_pitch) - 1)
        i1 = np.clip(i0 + 1, 0, len(self.head_yaw_pitch) - 1)
        f = np.clip(k - np.floor(k), 0.0, 1.0)[:, None]
        yp = self.head_yaw_pitch[i0] * (1 - f) + self.head_yaw_pitch[i1] * f
        neck, skull = self.rig.head_joints
        sk = self.rig.skel
        for j, share in ((neck, NECK_SHARE), (skull, 1.0 - NECK_SHARE)):
            out[:, j, 1] = np.clip(self.rig.seated[j, 1] + share * yp[:, 0], sk.llimit[j, 1],
                                   sk.ulimit[j, 1])
            out[:, j, 0] = np.clip(self.rig.seated[j, 0] + share * yp[:, 1], sk.llimit[j, 0],
                                   sk.ulimit[j, 0])
        return out

    def angles_at(self, t: float) -> np.ndarray:
        return self.angles_many(np.array([t]))[0]

    def stick_tips(self, angles: np.ndarray) -> dict[str, np.ndarray]:
        return {"right": self.rig.stick(angles, "RH")[1], "left": self.rig.stick(angles, "LH")[1]}

    def hihat_opening(self, t: float) -> tuple[str | None, float]:
        """(hi-hat part id, how open 0..1) at ``t``: follows the foot on its pedal."""
        foot, part = hihat_foot(self.kit)
        if foot is None:
            return None, 0.0
        j = self.rig.skel.index(f"{SIDE_PREFIX[foot]}_ankle")
        up, down = self.rig.seated[j, 0], self.rig.foot_press.get(foot, self.rig.seated[j, 0])
        a = self.feet[foot].sample(np.array([t]))[0, 0, 0]
        span = down - up
        return part, float(np.clip((down - a) / span, 0.0, 1.0)) if abs(span) > 1e-9 else 0.0

    def pedal_press(self, t: float) -> dict[str, float]:
        """Foot -> how far its pedal is down (0 up .. 1 down). The board follows the foot
        a moment late: the foot starts ahead of the pedal."""
        out = {}
        for foot, track in self.feet.items():
            j = int(track.joints[0])
            up, down = self.rig.seated[j, 0], self.rig.foot_press.get(foot, self.rig.seated[j, 0])
            if abs(down - up) < 1e-9:
                continue
            a = track.sample(np.array([t - PEDAL_LAG]))[0, 0, 0]
            out[foot] = float(np.clip((a - up) / (down - up), 0.0, 1.0))
        return out

    def part_transforms(self, t: float) -> dict[str, np.ndarray]:
        if self._times is None:
            self._times = [s.time for s in self.strokes]
            self._world = self.kit.world_matrices()
        out = drums.part_transforms(self.kit, self.strokes, t, self._world, self._times)
        owners = pedal_parts(self.kit)
        for foot, press in self.pedal_press(t).items():
            if foot in owners:
                out.update(pedal_transforms(owners[foot], press))
        part, opening = self.hihat_opening(t)
        if part is not None:
            lift = np.eye(4)
            lift[1, 3] = HIHAT_GAP * opening
            out[part + HIHAT_TOP] = lift
        return out

    def scene_pose(self, t: float):
        """What the renderer draws at time ``t`` (drumtutor.core.motion.pose.ScenePose)."""
        a = self.angles_at(t)
        rots = {name: euler_matrix(a[j]) for j, name in enumerate(self.rig.skel.names)}
        return ScenePose(time=t, root=self.rig.root.matrix(), joint_rotations=rots,
                         stick_tips=self.stick_tips(a), part_transforms=self.part_transforms(t))



def _verified_turns(perf: Performance, planner: ArmPlanner) -> dict[str, ArmTrack]:
    """The arms re-solved for ``perf.torso`` (drumtutor.core.motion.torso.resolve_arms), with every
    turned passage that plays worse than upright turned half as far, or not at all: the
    repairs (clearance, reroute) plan upright, so a turn can bring a shoulder over a drum
    or swing the arm faster than the upright plan did. Each passage's frames
    (check-motion's, at 60 fps) go through the collision model turned and upright; a
    passage is kept where it is clean (TURN_KEEP_DEPTH, TURN_KEEP_SPEED) or no worse.
    Passages do not interact: the arms are as planned upright where a turn starts and
    ends."""
    full = perf.torso
    passages = runs(full)
    if not passages:
        return perf.arms
    upright = copy.deepcopy(perf.arms)
    grid = np.arange(0.0, perf.length + 0.5 / TURN_CHECK_FPS, 1.0 / TURN_CHECK_FPS)
    times = grid[np.logical_or.reduce([(grid >= t0) & (grid <= t1) for t0, t1 in passages])]
    base = None  # the upright figures, measured when a passage is not clean turned
    scale = [1.0] * len(passages)
    for attempt in range(len(TURN_LEVELS) + 1):
        torso = scaled(full, passages, scale)
        turned = copy.deepcopy(upright)
        resolve_arms(planner, turned, torso, keep_planners=True)
        if attempt == len(TURN_LEVELS):
            break  # upright through what was worse at every level
        figures = _passage_figures(perf, turned, torso, times, passages)
        if base is None and any(d > TURN_KEEP_DEPTH or v > TURN_KEEP_SPEED
                                for d, v in figures):
            base = _passage_figures(perf, upright, scaled(full, passages, [0.0] * len(passages)),
                                    times, passages)
        worse = [n for n, ((d1, v1), (d0, v0)) in enumerate(zip(figures, base or figures))
                 if scale[n] > 0.0 and (d1 > max(d0, TURN_KEEP_DEPTH) + 1e-6
                                        or v1 > max(v0, TURN_KEEP_SPEED) + 1e-6)]
        if not worse:
            break
        for n in worse:  # the next level down: half, then upright
            scale[n] = next((f for f in TURN_LEVELS if f < scale[n]), 0.0)
    perf.torso = torso
    planner.__dict__.pop("_turned_planners", None)  # for building only (see resolve_arms)
    return turned


def _passage_figures(perf: Performance, arms: dict[str, ArmTrack], torso: TorsoTrack,
                     times: np.ndarray, passages: list[tuple[float, float]]
                     ) -> list[tuple[float, float]]:
    """Per passage, (the deepest penetration of any pair in m, the fastest stick tip in
    the air in m/s) with ``arms`` and ``torso`` at ``times`` (check-motion's frames)."""
    model, _ = perf.planner.collision()
    saved = perf.arms, perf.torso, perf.head_yaw_pitch
    perf.arms, perf.torso = arms, torso
    perf.head_yaw_pitch = perf._head_track()
    try:
        poses = perf.angles_many(times)
    finally:
        perf.arms, perf.torso, perf.head_yaw_pitch = saved
    part, trim = model.contacts(perf.strokes, times)
    ends = model.endpoints(poses)
    depth = model.penetrations(poses, part, trim, ends).max(axis=1)
    speed = np.zeros(len(times))
    dt = np.diff(times)
    for side in HANDS:
        stick = next((c for c, b in enumerate(model.body)
                      if b.kind == "stick" and b.side == side), None)
        if stick is None or len(times) < 2:
            continue
        v = np.linalg.norm(np.diff(ends[1][:, stick], axis=0), axis=1) / dt
        impacts = np.array(sorted(s.time for s in perf.strokes if s.limb == side))
        # An interval that holds an impact is the bounce, not flight (as check-motion).
        held = np.searchsorted(impacts, times[:-1] + 1e-9) < np.searchsorted(
            impacts, times[1:] - 1e-9)
        v[held | (dt > 1.5 / TURN_CHECK_FPS)] = 0.0
        speed[1:] = np.maximum(speed[1:], v)
    out = []
    for t0, t1 in passages:
        sel = (times >= t0) & (times <= t1)
        out.append((float(depth[sel].max(initial=0.0)), float(speed[sel].max(initial=0.0))))
    return out
