"""The whole 3D view: room, kit, markers and drummer on one renderer, posed per frame.

    view = KitView(320, 180)            # RenderUnavailable when there is no GL
    view.set_kit(kit); view.set_drummer(humanoid)
    frame = view.render(view.preset("drummer"), pose)   # (H, W, 3) uint8
"""
from __future__ import annotations

from typing import Any

import numpy as np

from drumtutor.core.motion.pose import ScenePose
from drumtutor.core.render import materials as mat
from drumtutor.core.render.camera import Camera, preset
from drumtutor.core.render.drummer_scene import DrummerScene
from drumtutor.core.render.kit_scene import (
    MARKER_RADIUS,
    THRONE_ID,
    build_kit_geometry,
    kit_matrices,
    marker_batch,
    room_batch,
    scene_bounds,
)
from drumtutor.core.render.meshes import translate
from drumtutor.core.render.scene import Renderer


class KitView:
    """Owns a ``Renderer`` and keeps its layers in step with a kit, a drummer and a pose."""

    def __init__(self, width: int, height: int, samples: int = 0, textures: bool = False,
                 ctx: Any = None) -> None:
        self.renderer = Renderer(width, height, samples=samples, textures=textures, ctx=ctx)
        self.kit = None
        self.geometry = None
        self.drummer: DrummerScene | None = None
        self.show_markers = False
        self.selected: str | None = None
        self.marker_ids: list[str] = []
        self.renderer.set_layer("room", room_batch(), cull=True)

    # ---- content
    def set_kit(self, kit) -> None:
        """(Re)build the kit's meshes: call after adding, removing or resizing parts.
        Moves and rotations need only ``render`` (matrices are read every frame)."""
        self.kit = kit
        self.geometry = build_kit_geometry(kit)
        self.renderer.set_layer("kit", self.geometry.batch())
        refs = kit.hitpoints()
        self.marker_ids = [r.id for r in refs]
        layer = self.renderer.set_layer("markers", marker_batch([r.hitpoint.kind for r in refs]),
                                        depth=False)
        layer.visible = self.show_markers
        self._order_layers()

    def set_drummer(self, humanoid) -> None:
        if humanoid is None:
            self.drummer = None
            self.renderer.remove_layer("drummer")
            return
        self.drummer = DrummerScene(humanoid)
        self.renderer.set_layer("drummer", self.drummer.batch())
        self._order_layers()

    def _order_layers(self) -> None:
        # Near things first so the depth test rejects the room's hidden pixels before
        # shading them; the markers, drawn without depth test, last.
        wanted = ["drummer", "kit", "room", "markers"]
        self.renderer.order = [n for n in wanted if n in self.renderer.layers] + [
            n for n in self.renderer.order if n not in wanted]

    def resize(self, width: int, height: int) -> None:
        self.renderer.resize(width, height)

    @property
    def size(self) -> tuple[int, int]:
        return self.renderer.size

    @property
    def triangle_count(self) -> int:
        return self.renderer.triangle_count

    # ---- per frame
    def apply(self, pose: ScenePose | None) -> None:
        """Write every object's matrix and tint for ``pose``."""
        pose = pose or ScenePose(show_drummer=False)
        if self.kit is not None:
            layer = self.renderer.layers["kit"]
            mats = kit_matrices(self.kit, pose.part_transforms)
            for obj, m in mats.items():
                if obj in layer.index:
                    layer.set_matrix(obj, m)
                    part_id = obj.split(":", 1)[0]  # a hi-hat's top cymbal is part of it
                    layer.set_tint(obj, mat.HIGHLIGHT if part_id == self.selected else None)
            markers = self.renderer.layers["markers"]
            markers.visible = self.show_markers
            if self.show_markers:
                world = self.kit.world_matrices()
                for i, hid in enumerate(self.marker_ids):
                    p = self.kit.hitpoint_world(hid, world)
                    # Lift the ball by its radius so it sits on the surface, not in it.
                    markers.set_matrix(i, translate(p + (0.0, MARKER_RADIUS * 0.5, 0.0)))
        drummer = self.renderer.layers.get("drummer")
        if drummer is not None and self.drummer is not None:
            drummer.visible = pose.show_drummer
            if pose.show_drummer:
                for i, m in enumerate(self.drummer.segment_matrices(pose)):
                    drummer.set_matrix(i, m)

    def render(self, camera: Camera, pose: ScenePose | None = None) -> np.ndarray:
        self.apply(pose)
        return self.renderer.render(camera)

    # ---- framing
    def bounds(self, pose: ScenePose | None = None,
               throne: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """World box of the drums, cymbals (and throne) plus the drummer's hands and stick
        tips: what the default framing must show."""
        if self.kit is None or self.geometry is None:
            return np.array([-0.6, 0.0, -0.3]), np.array([0.6, 1.3, 1.0])
        pose = pose or ScenePose()
        mats = kit_matrices(self.kit, pose.part_transforms)
        ids = [p.id for p in self.kit.parts() if p.spec.family in ("drum", "cymbal", "percussion")]
        lo, hi = scene_bounds(self.geometry, mats, ids + ([THRONE_ID] if throne else []))
        if self.drummer is not None and pose.show_drummer:
            pts = self.drummer.hands_world(pose)
            pts += list(pose.stick_tips.values())
            if pts:
                p = np.array(pts)
                lo, hi = np.minimum(lo, p.min(axis=0)), np.maximum(hi, p.max(axis=0))
        lo = lo.copy()
        lo[1] = min(lo[1], 0.0)
        return lo, hi

    def head_position(self, pose: ScenePose | None) -> np.ndarray | None:
        if self.drummer is None or pose is None or not pose.show_drummer:
            return None
        pts = self.drummer.hands_world(pose)
        return pts[-1] if len(pts) == 3 else None

    def preset(self, name: str, pose: ScenePose | None = None) -> Camera:
        lo, hi = self.bounds(pose, throne=name != "drummer")
        w, h = self.size
        head = self.head_position(pose)
        if head is None and self.kit is not None:
            # No drummer: put the eye where a seated drummer's head would be.
            tx, _, tz = self.kit.throne_position
            head = np.array([tx, self.kit.throne_height + 0.75, tz])
        return preset(name, lo, hi, w / h, head=head)

    def release(self) -> None:
        self.renderer.release()
