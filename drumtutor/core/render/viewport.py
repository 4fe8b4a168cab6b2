"""What the app's 3D pane draws: a rendered image when OpenGL works, the text schematic
when it does not. The app never crashes for want of a GPU: ``Viewport`` catches
``RenderUnavailable`` once, keeps its one-line message, and serves schematics from then on.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from drumtutor.core.motion.pose import ScenePose
from drumtutor.core.render.camera import Camera
from drumtutor.core.render.context import RenderUnavailable
from drumtutor.core.render.schematic import schematic


@dataclass
class Frame:
    """Exactly one of ``image`` ((H, W, 3) uint8) or ``text`` (lines) is set."""

    time: float
    image: np.ndarray | None = None
    text: list[str] | None = None


class Viewport:
    def __init__(self, width: int, height: int, cols: int = 60, rows: int = 24,
                 samples: int = 0) -> None:
        self.cols, self.rows = cols, rows
        self.message: str | None = None
        self.view = None
        self.kit = None
        self.camera_name = "drummer"
        self.camera: Camera | None = None
        try:
            from drumtutor.core.render.view import KitView

            self.view = KitView(width, height, samples=samples)
        except RenderUnavailable as exc:
            self.message = str(exc)

    @property
    def available(self) -> bool:
        return self.view is not None

    def set_kit(self, kit) -> None:
        self.kit = kit
        if self.view is not None:
            self.view.set_kit(kit)
            self.camera = None

    def set_drummer(self, humanoid) -> None:
        if self.view is not None:
            self.view.set_drummer(humanoid)
            self.camera = None

    def use_camera(self, name: str) -> None:
        self.camera_name = name
        self.camera = None

    def _camera(self, pose: ScenePose | None) -> Camera | None:
        if self.view is not None and self.camera is None:
            self.camera = self.view.preset(self.camera_name, pose)
        return self.camera

    def orbit(self, d_yaw: float, d_pitch: float) -> None:
        cam = self._camera(None)
        if cam is not None:
            cam.orbit(d_yaw, d_pitch)

    def zoom(self, factor: float) -> None:
        cam = self._camera(None)
        if cam is not None:
            cam.zoom(factor)

    def pan(self, dx: float, dy: float) -> None:
        cam = self._camera(None)
        if cam is not None:
            cam.pan(dx, dy)

    def resize(self, width: int, height: int, cols: int | None = None,
               rows: int | None = None) -> None:
        self.cols = cols or self.cols
        self.rows = rows or self.rows
        if self.view is not None:
            self.view.resize(width, height)

    def show_markers(self, on: bool) -> None:
        if self.view is not None:
            self.view.show_markers = on

    def select(self, part_id: str | None) -> None:
        if self.view is not None:
            self.view.selected = part_id

    def draw(self, pose: ScenePose | None) -> Frame:
        t = pose.time if pose is not None else 0.0
        if self.view is None:
            if self.kit is None:
                return Frame(t, text=[(self.message or "").ljust(self.cols)[: self.cols]])
            tips = pose.stick_tips if pose is not None else None
            return Frame(t, text=schematic(self.kit, self.cols, self.rows, tips))
        return Frame(t, image=self.view.render(self._camera(pose), pose))
