"""A perspective orbit camera: a target point, yaw/pitch about it, a distance.

The eye sits at ``target + distance * (sin(yaw)cos(pitch), sin(pitch), cos(yaw)cos(pitch))``:
yaw 0 puts it in front of the kit (+Z, the audience), yaw pi behind the drummer.
Presets are computed from the scene's bounding box so any kit is framed.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

PRESETS = ("drummer", "front", "left", "right", "top")


def look_at(eye: np.ndarray, target: np.ndarray, up: np.ndarray) -> np.ndarray:
    """World -> camera matrix (camera looks down its -Z)."""
    f = target - eye
    f = f / max(np.linalg.norm(f), 1e-12)
    s = np.cross(f, up)
    if np.linalg.norm(s) < 1e-9:  # looking straight along `up`
        s = np.cross(f, np.array([0.0, 0.0, -1.0]))
    s = s / np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fovy: float, aspect: float, near: float, far: float) -> np.ndarray:
    f = 1.0 / math.tan(fovy / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


@dataclass
class Camera:
    """Orbit camera. Angles in radians, distances in metres."""

    target: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.8, 0.3]))
    yaw: float = math.pi
    pitch: float = 0.5
    distance: float = 2.5
    fovy: float = math.radians(45.0)
    near: float = 0.05
    far: float = 30.0
    name: str = "custom"

    def __post_init__(self) -> None:
        self.target = np.asarray(self.target, dtype=np.float64).reshape(3)

    # ---- geometry
    @property
    def eye(self) -> np.ndarray:
        cp = math.cos(self.pitch)
        d = np.array([math.sin(self.yaw) * cp, math.sin(self.pitch), math.cos(self.yaw) * cp])
        return self.target + self.distance * d

    def view_matrix(self) -> np.ndarray:
        up = np.array([0.0, 1.0, 0.0])
        if abs(math.cos(self.pitch)) < 1e-6:
            # Straight down: screen-up is the direction the drummer faces (+Z) rotated
            # by yaw, so the top view keeps the kit at the top of the picture.
            up = np.array([-math.sin(self.yaw), 0.0, -math.cos(self.yaw)])
        return look_at(self.eye, self.target, up)

    def projection_matrix(self, aspect: float) -> np.ndarray:
        return perspective(self.fovy, aspect, self.near, self.far)

    def view_projection(self, width: int, height: int) -> np.ndarray:
        return self.projection_matrix(width / height) @ self.view_matrix()

    def project(self, points_world: Sequence[Sequence[float]] | np.ndarray, width: int,
                height: int) -> np.ndarray:
        """Pixel coordinates (x right, y down, origin at the top-left corner of the
        top-left pixel) of world points, shape (N, 2); NaN for points behind the eye."""
        p = np.asarray(points_world, dtype=np.float64).reshape(-1, 3)
        clip = np.c_[p, np.ones(len(p))] @ self.view_projection(width, height).T
        w = clip[:, 3]
        out = np.full((len(p), 2), np.nan)
        ok = w > 1e-9
        ndc = clip[ok, :2] / w[ok, None]
        out[ok, 0] = (ndc[:, 0] + 1.0) * 0.5 * width
        out[ok, 1] = (1.0 - ndc[:, 1]) * 0.5 * height
        return out

    # ---- interaction
    def orbit(self, d_yaw: float, d_pitch: float) -> None:
        self.yaw = (self.yaw + d_yaw) % (2.0 * math.pi)
        self.pitch = float(np.clip(self.pitch + d_pitch, -0.2, math.pi / 2.0))

    def zoom(self, factor: float) -> None:
        """factor > 1 moves closer."""
        if factor <= 0:
            raise ValueError("zoom factor must be positive")
        self.distance = float(np.clip(self.distance / factor, 0.3, 20.0))

    def pan(self, dx: float, dy: float) -> None:
        """Move the target in the screen plane, in metres (dx right, dy up)."""
        v = self.view_matrix()
        right, up = v[0, :3], v[1, :3]
        self.target = self.target + dx * right + dy * up

    def copy(self) -> Camera:
        return Camera(self.target.copy(), self.yaw, self.pitch, self.distance, self.fovy,
                      self.near, self.far, self.name)


def fit(camera: Camera, bounds_min: Sequence[float], bounds_max: Sequence[float],
        aspect: float, margin: float = 0.92) -> Camera:
    """Move ``camera`` along its view direction until the box just fits the picture
    (every corner within ``margin`` of the frame's half-width / half-height)."""
    lo = np.asarray(bounds_min, dtype=np.float64)
    hi = np.asarray(bounds_max, dtype=np.float64)
    corners = _corners(lo, hi)
    h = 1000
    w = round(h * aspect)

    def fits(d: float) -> bool:
        camera.distance = d
        p = camera.project(corners, w, h)
        if np.isnan(p).any():
            return False
        nx = np.abs(p[:, 0] / w * 2.0 - 1.0)
        ny = np.abs(p[:, 1] / h * 2.0 - 1.0)
        return bool(max(nx.max(), ny.max()) <= margin)

    near, far = 0.2, 25.0
    for _ in range(40):
        mid = 0.5 * (near + far)
        if fits(mid):
            far = mid
        else:
            near = mid
    camera.distance = far
    return camera


def preset(name: str, bounds_min: Sequence[float], bounds_max: Sequence[float],
           aspect: float = 16 / 9, head: Sequence[float] | None = None) -> Camera:
    """A named view framing the box [bounds_min, bounds_max] (kit, plus the drummer's
    hands when posed). ``drummer``: behind and above the drummer's head looking forward
    and down; ``front``: the audience; ``left``/``right``: from the drummer's left/right
    (+X / -X); ``top``: straight down, the kit at the top of the picture."""
    lo = np.asarray(bounds_min, dtype=np.float64)
    hi = np.asarray(bounds_max, dtype=np.float64)
    center = (lo + hi) / 2.0
    fovy = math.radians(40.0)
    if name == "drummer":
        # The eye above and just behind the head, looking at the middle of the kit;
        # backed off along that line until the whole box is in view.
        h = np.asarray(head, dtype=np.float64) if head is not None else \
            np.array([center[0], 1.3, lo[2]])
        # A seated drummer's head is right behind the snare, so the eye goes well above
        # it: from there the snare, both sticks and every drum are in sight.
        target = np.array([center[0], 0.42 * (lo[1] + hi[1]), center[2] + 0.25])
        d = h + np.array([0.0, 1.10, 0.0]) - target
        dist = float(np.linalg.norm(d))
        cam = Camera(target, math.atan2(d[0], d[2]), math.asin(d[1] / dist), dist,
                     math.radians(55.0), name=name)
        fit(cam, lo, hi, aspect, margin=0.96)
        cam.distance = max(cam.distance, dist)
        return cam
    views = {
        "front": (0.0, math.radians(14.0)),
        "left": (math.pi / 2.0, math.radians(14.0)),
        "right": (-math.pi / 2.0, math.radians(14.0)),
        "top": (math.pi, math.pi / 2.0),
    }
    if name not in views:
        raise ValueError(f"unknown camera {name!r}; expected one of {', '.join(PRESETS)}")
    yaw, pitch = views[name]
    return fit(Camera(center, yaw, pitch, 3.0, fovy, name=name), lo, hi, aspect)


def _corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                     for z in (lo[2], hi[2])])
