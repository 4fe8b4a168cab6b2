"""Which humanoid plays: the default drummer, or any H-Anim figure (``--drummer FILE.wrl``).

A ``Figure`` is the humanoid fitted for drumming (``drumtutor.core.hanim.drumming``: role names,
default limits, sticks, foot sites) with its IK skeleton, and what it needs from the kit:
a throne sized to its legs.  The default drummer goes through unchanged (same skeleton,
same throne), so everything it did before stays as it was.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np

from drumtutor.core.base.errors import DrumtutorError, HanimError
from drumtutor.core.hanim.drumming import IK_JOINTS, Fit, fit_for_drumming, leg_length
from drumtutor.core.ik import Skeleton


@dataclass(eq=False)
class Figure:
    humanoid: object
    skel: Skeleton
    path: Path | None = None  # None: the default drummer
    fit: Fit | None = None  # None: the default drummer (nothing was changed)
    leg_length: float = 0.0
    height: float = 0.0
    default_leg: float = 0.0  # the default drummer's leg length, for sizing the throne
    notes: list[str] = field(default_factory=list)

    @property
    def is_default(self) -> bool:
        return self.path is None

    @property
    def name(self) -> str:
        return "default drummer" if self.path is None else self.path.name

    def source_name(self, joint: str) -> str:
        """The joint's name in the figure's own file ('' for a joint added by fitting)."""
        if self.fit is None:
            return joint
        return self.fit.source_names.get(joint, joint)

    # ---- the throne ----------------------------------------------------------------------
    @property
    def leg_scale(self) -> float:
        return 1.0 if self.is_default else self.leg_length / self.default_leg

    def throne(self, kit) -> tuple[float, np.ndarray]:
        """(seat height, throne position on the floor) for this figure at ``kit``: the
        kit's throne, raised or lowered with the legs' length and moved back or forward
        so the hips keep the same proportion of leg to pedal distance."""
        pos = np.asarray(kit.throne_position, float).copy()
        if self.is_default:
            return float(kit.throne_height), pos
        s = self.leg_scale
        pedals = [kit.hitpoint_world(r.id) for r in kit.hitpoints()
                  if r.hitpoint.kind in ("right-foot", "left-foot")]
        if pedals:
            pz = float(np.mean([p[2] for p in pedals]))
            pos[2] = pz + s * (pos[2] - pz)
        return float(kit.throne_height) * s, pos

    def fit_kit(self, kit):
        """A copy of ``kit`` whose throne is where this figure sits (for drawing it)."""
        if self.is_default:
            return kit
        h, pos = self.throne(kit)
        return dataclasses.replace(kit, throne_height=h,
                                   throne_position=tuple(float(v) for v in pos))


@lru_cache(maxsize=1)
def default_figure() -> Figure:
    from drumtutor.core.motion import cached

    return cached.default_figure(_build_default_figure)  # read back: no VRML parse


def _build_default_figure() -> Figure:
    from drumtutor.core.hanim.drummer import load_default_drummer

    h = load_default_drummer()
    skel = Skeleton.from_humanoid(h)
    legs = leg_length(h)
    lo, hi = h.bounds()
    return Figure(h, skel, None, None, legs, float(hi[1] - lo[1]), legs)




def load_figure(path: str | Path | None) -> Figure:
    """The figure in ``path`` fitted for drumming (None: the default drummer). Bad or
    unfit files raise ``FILE: ...: message`` (``HanimError``)."""
    if path is None:
        return default_figure()
    p = Path(path)
    if not p.is_file():
        raise HanimError("no such file", str(p))
    st = p.stat()
    return _load(str(p.resolve()), st.st_mtime_ns, st.st_size, str(p))


@lru_cache(maxsize=4)
def _load(resolved: str, _mtime: int, _size: int, shown: str) -> Figure:
    from drumtutor.core.hanim.loader import load_humanoid

    try:
        h = load_humanoid(resolved)
    except HanimError as exc:
        raise HanimError(exc.message, exc.file or shown, exc.where) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise HanimError(f"cannot read: {exc}", shown) from None
    fit = fit_for_drumming(h, shown)
    keep = [n for n in IK_JOINTS if h.has_joint(n)]
    root = h.root.name
    if root not in keep:
        keep.insert(0, root)
    try:
        skel = Skeleton.from_humanoid(h, joints=keep)
    except ValueError as exc:
        raise HanimError(str(exc), shown, "humanoid") from None
    notes = []
    if fit.virtual:
        notes.append(f"added joints {', '.join(fit.virtual)}")
    if fit.defaulted:
        notes.append(f"default limits on {len(fit.defaulted)} joints")
    base = default_figure()
    return Figure(h, skel, Path(shown), fit, fit.leg_length, fit.height, base.leg_length,
                  notes)


def figure_or_error(path: str | Path | None) -> Figure:
    """``load_figure`` for the command line: every failure is a one-line DrumtutorError."""
    try:
        return load_figure(path)
    except DrumtutorError:
        raise
    except (ValueError, KeyError) as exc:
        raise HanimError(str(exc).strip("'\""), str(path), "humanoid") from None


# ---- pressing a pedal with the whole leg --------------------------------------------------
LEG_PRESS_TOLERANCE = 0.003  # m: an ankle-only press that misses by more uses the leg too


def press_legs(rig) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Foot -> (joint indices [ankle, knee, hip], their pressed angles (3, 3)) for a fitted
    figure whose ankle alone cannot bring the toe onto the pedal: a foot whose ankle sits
    high above the sole, or a short foot, presses on an arc that runs backwards, so the
    knee and hip help (the heel comes up, as in heel-up playing). The default drummer's
    pedal stroke is its ankle alone, as before (empty answer)."""
    fig = rig.figure
    if fig is None or fig.is_default:
        return {}
    out = {}
    sk = rig.skel
    for foot, pedal in rig.foot_pedal.items():
        if pedal is None or foot not in rig.foot_press:
            continue
        s = "r" if foot == "RF" else "l"
        joints = np.array([sk.index(f"{s}_ankle"), sk.index(f"{s}_knee"), sk.index(f"{s}_hip")])
        pose = rig.seated.copy()
        pose[joints[0], 0] = rig.foot_press[foot]

        def toe(p: np.ndarray, site: str = f"{s}_toe_tip") -> np.ndarray:
            return sk.site_positions(p, rig.root)[site]

        if np.linalg.norm(toe(pose) - pedal) <= LEG_PRESS_TOLERANCE:
            continue
        # Gauss-Newton on (ankle X, knee X, hip X) for the toe's height and reach; the
        # ankle's share is damped so the heel lifts no more than it must.
        damp = np.array([1.0, 4.0, 4.0]) * 1e-3
        x = pose[joints, 0].copy()
        for _ in range(30):
            pose[joints, 0] = np.clip(x, sk.llimit[joints, 0], sk.ulimit[joints, 0])
            r = toe(pose) - pedal
            if np.linalg.norm(r) < 1e-4:
                break
            jac = np.empty((3, 3))
            for k in range(3):
                q = pose.copy()
                q[joints[k], 0] += 1e-5
                jac[:, k] = (toe(q) - toe(pose)) / 1e-5
            step = np.linalg.solve(jac.T @ jac + np.diag(damp), -jac.T @ r)
            x = pose[joints, 0] + step
        out[foot] = (joints, pose[joints].copy())
    return out
