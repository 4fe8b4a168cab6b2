"""GPU side of the scene: mesh batches uploaded once as static buffers, drawn as layers.

A ``Batch`` gathers meshes with their materials and an object index each; an uploaded
``GpuLayer`` keeps one model matrix and one tint per object in uniform arrays, so moving a
drum, posing the drummer or highlighting a part rewrites a few hundred floats and never
touches the vertex buffers.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from drumtutor.core.render.camera import Camera
from drumtutor.core.render.context import OffscreenTarget, open_context
from drumtutor.core.render.materials import BACKGROUND, Material
from drumtutor.core.render.meshes import Mesh
from drumtutor.core.render.shaders import FRAGMENT, VERTEX

# Floats per vertex: position 3, normal 3, colour 3, material 4, object index 1.
STRIDE = 14


@dataclass
class Batch:
    """Meshes waiting to be uploaded, grouped by object (one model matrix each)."""

    names: list[str] = field(default_factory=list)
    _verts: list[np.ndarray] = field(default_factory=list)
    _tris: list[np.ndarray] = field(default_factory=list)
    _count: int = 0

    def add_object(self, name: str) -> int:
        self.names.append(name)
        return len(self.names) - 1

    def add(self, obj: int, mesh: Mesh, material: Material,
            colors: np.ndarray | None = None) -> None:
        """Add ``mesh`` to object ``obj``; ``colors`` (N,3) overrides the material colour
        per vertex (the humanoid's own Material colours)."""
        n = len(mesh.positions)
        if n == 0 or mesh.triangle_count == 0:
            return
        v = np.empty((n, STRIDE), dtype=np.float32)
        v[:, 0:3] = mesh.positions
        v[:, 3:6] = mesh.normals
        packed = material.packed()
        v[:, 6:9] = packed[0:3] if colors is None else colors
        v[:, 9:13] = packed[3:7]
        v[:, 13] = obj
        self._verts.append(v)
        self._tris.append(mesh.triangles.astype(np.uint32) + self._count)
        self._count += n

    @property
    def triangle_count(self) -> int:
        return int(sum(len(t) for t in self._tris))

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        if not self._verts:
            return np.zeros((0, STRIDE), np.float32), np.zeros((0, 3), np.uint32)
        return np.concatenate(self._verts), np.concatenate(self._tris)


def _bucket(n: int) -> int:
    b = 8
    while b < n:
        b *= 2
    return b


class GpuLayer:
    """One uploaded batch plus its per-object matrices and tints."""

    def __init__(self, renderer: Renderer, batch: Batch, cull: bool = False,
                 depth: bool = True) -> None:
        self.names = list(batch.names) or ["_"]
        self.index = {name: i for i, name in enumerate(self.names)}
        self.cull = cull
        self.depth = depth
        self.visible = True
        self.triangle_count = batch.triangle_count
        n = len(self.names)
        self.models = np.tile(np.eye(4, dtype=np.float32), (n, 1, 1))
        self.tints = np.zeros((n, 4), dtype=np.float32)
        self._size = _bucket(n)
        self.program = renderer.program(self._size)
        ctx = renderer.ctx
        verts, tris = batch.arrays()
        self.vbo = ctx.buffer(verts.tobytes()) if len(verts) else None
        self.ibo = ctx.buffer(tris.tobytes()) if len(tris) else None
        self.vao = None
        if self.vbo is not None:
            self.vao = ctx.vertex_array(
                self.program,
                [(self.vbo, "3f 3f 3f 4f 1f", "in_pos", "in_nrm", "in_col", "in_mat", "in_obj")],
                index_buffer=self.ibo, index_element_size=4,
            )

    def set_matrix(self, obj: int | str, matrix: np.ndarray) -> None:
        i = self.index[obj] if isinstance(obj, str) else obj
        self.models[i] = matrix

    def set_tint(self, obj: int | str, rgb: tuple[float, float, float] | None,
                 amount: float = 0.65) -> None:
        i = self.index[obj] if isinstance(obj, str) else obj
        self.tints[i] = (0, 0, 0, 0) if rgb is None else (*rgb, amount)

    def draw(self, ctx: Any) -> None:
        if not self.visible or self.vao is None:
            return
        n = len(self.names)
        models = np.tile(np.eye(4, dtype=np.float32), (self._size, 1, 1))
        models[:n] = self.models
        tints = np.zeros((self._size, 4), dtype=np.float32)
        tints[:n] = self.tints
        # GL wants column-major matrices: transpose each.
        self.program["u_model"].write(np.ascontiguousarray(models.transpose(0, 2, 1)).tobytes())
        self.program["u_tint"].write(tints.tobytes())
        flags = 0
        if self.depth:
            flags |= ctx.DEPTH_TEST
        if self.cull:
            flags |= ctx.CULL_FACE
        ctx.enable_only(flags)
        self.vao.render()

    def release(self) -> None:
        for obj in (self.vao, self.vbo, self.ibo):
            if obj is not None:
                obj.release()
        self.vao = self.vbo = self.ibo = None


# Key light from above-front-left of the drummer, a cool fill from the right, a rim
# light from behind: directions are where the light travels (world, Y up).
LIGHTS: tuple[tuple[tuple[float, float, float], tuple[float, float, float]], ...] = (
    ((0.35, -0.85, -0.40), (0.72, 0.70, 0.65)),
    ((-0.60, -0.45, 0.30), (0.30, 0.33, 0.40)),
    ((0.10, -0.40, 0.90), (0.30, 0.28, 0.26)),
)


class Renderer:
    """Owns the GL context, the off-screen target and the layers; draws frames."""

    def __init__(self, width: int, height: int, samples: int = 0, textures: bool = False,
                 ctx: Any = None) -> None:
        self.ctx = ctx if ctx is not None else open_context()
        self.samples = samples
        self.textures = textures
        self.background = BACKGROUND
        self._programs: dict[int, Any] = {}
        self.layers: dict[str, GpuLayer] = {}
        self.order: list[str] = []
        self.target = OffscreenTarget(self.ctx, width, height, samples)

    @property
    def size(self) -> tuple[int, int]:
        return self.target.width, self.target.height

    def resize(self, width: int, height: int) -> None:
        if (width, height) == self.size:
            return
        self.target.release()
        self.target = OffscreenTarget(self.ctx, width, height, self.samples)

    def program(self, size: int) -> Any:
        if size not in self._programs:
            # 16 floats of matrix and 4 of tint per object, plus the view-projection.
            limit = int(self.ctx.info.get("GL_MAX_VERTEX_UNIFORM_COMPONENTS", 4096) or 4096)
            if 20 * size + 32 > limit:
                raise ValueError(f"a layer of {size} objects exceeds this GPU's "
                                 f"{limit} vertex uniforms; split the model")
            self._programs[size] = self.ctx.program(
                vertex_shader=VERTEX.replace("{n_obj}", str(size)), fragment_shader=FRAGMENT)
        return self._programs[size]

    def set_layer(self, name: str, batch: Batch, cull: bool = False,
                  depth: bool = True) -> GpuLayer:
        """Upload ``batch`` as layer ``name`` (replacing any earlier one); layers draw in
        the order they were first set."""
        if name in self.layers:
            self.layers[name].release()
        else:
            self.order.append(name)
        layer = GpuLayer(self, batch, cull=cull, depth=depth)
        self.layers[name] = layer
        return layer

    def remove_layer(self, name: str) -> None:
        if name in self.layers:
            self.layers.pop(name).release()
            self.order.remove(name)

    @property
    def triangle_count(self) -> int:
        return sum(layer.triangle_count for layer in self.layers.values() if layer.visible)

    def render(self, camera: Camera) -> np.ndarray:
        """Draw every visible layer from ``camera``; the frame as (H, W, 3) uint8."""
        self.draw(camera)
        return self.target.read()

    def draw(self, camera: Camera) -> None:
        ctx = self.ctx
        w, h = self.size
        self.target.use()
        self.target.fbo.clear(*self.background, 1.0, depth=1.0)
        vp = camera.view_projection(w, h).astype(np.float32)
        eye = camera.eye.astype(np.float32)
        dirs = np.array([d for d, _ in LIGHTS], dtype=np.float32)
        dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
        cols = np.array([c for _, c in LIGHTS], dtype=np.float32)
        for prog in self._programs.values():
            prog["u_viewproj"].write(np.ascontiguousarray(vp.T).tobytes())
            prog["u_eye"].value = tuple(eye)
            prog["u_light_dir"].write(dirs.tobytes())
            prog["u_light_col"].write(cols.tobytes())
            prog["u_sky"].value = (0.36, 0.37, 0.40)
            prog["u_ground"].value = (0.26, 0.23, 0.21)
            prog["u_textures"].value = 1 if self.textures else 0
        for name in self.order:
            self.layers[name].draw(ctx)

    def release(self) -> None:
        for layer in self.layers.values():
            layer.release()
        self.layers.clear()
        self.order.clear()
        self.target.release()
        for prog in self._programs.values():
            prog.release()
        self._programs.clear()
