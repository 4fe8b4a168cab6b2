"""Headless OpenGL: an EGL standalone context and an off-screen framebuffer.

EGL is asked for explicitly because moderngl's default standalone backend needs an X11
display, which a terminal over SSH does not have. Mesa's llvmpipe renders on the CPU
when there is no GPU; a GPU driver is used when one is installed.
"""
from __future__ import annotations

import ctypes
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from drumtutor.core.base.errors import DrumtutorError

INSTALL_HINT = (
    "3D view unavailable (no EGL/OpenGL): install it with "
    "`apt-get install libegl1 libgl1 libegl-mesa0 libgl1-mesa-dri`"
)


class RenderUnavailable(DrumtutorError):
    """No OpenGL context could be made; the app falls back to the text schematic."""


def create_gl_context() -> Any:
    """A moderngl standalone context on EGL (GL 3.3 core). Tests monkeypatch this to
    simulate a machine without EGL, so every context in the renderer comes from here."""
    import moderngl

    return moderngl.create_standalone_context(backend="egl", require=330)


def open_context() -> Any:
    """The GL context, or ``RenderUnavailable`` with the one-line install hint."""
    try:
        return create_gl_context()
    except Exception as exc:  # ImportError, OSError (libEGL missing), moderngl.Error
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise RenderUnavailable(f"{INSTALL_HINT} ({detail})") from exc


@lru_cache(maxsize=1)
def _gl_finish() -> Callable[[], None] | None:
    """``glFinish`` called through ctypes, or None where EGL does not hand it out.

    moderngl holds Python's GIL in every GL call, and with llvmpipe the call that reads
    the frame back is where the CPU rasterises it: 15-50 ms in which no other Python
    thread runs (the app's UI thread included: keys waited). A ctypes call lets go of the
    GIL, so the rendering thread waits here for the drawing to finish while the others
    run, and the read that follows only copies the finished pixels."""
    try:  # libegl1's runtime name, opened directly (find_library would run ldconfig)
        egl = ctypes.CDLL("libEGL.so.1")
        get_proc = egl.eglGetProcAddress
    except (OSError, AttributeError):
        return None
    get_proc.restype = ctypes.c_void_p
    get_proc.argtypes = [ctypes.c_char_p]
    address = get_proc(b"glFinish")
    if not address:
        return None
    return ctypes.CFUNCTYPE(None)(address)


def finish_drawing(ctx: Any) -> None:
    """Wait for the GL commands issued so far, letting other Python threads run."""
    finish = _gl_finish()
    if finish is not None:
        finish()
    else:
        ctx.finish()


@dataclass
class OffscreenTarget:
    """An RGBA8 colour + depth framebuffer of a fixed size. With ``samples`` > 0 the
    scene is drawn into a multisampled buffer and resolved into the plain one on read."""

    ctx: Any
    width: int
    height: int
    samples: int = 0
    fbo: Any = field(init=False)
    _resolve: Any = field(init=False, default=None)

    def __post_init__(self) -> None:
        if self.width < 1 or self.height < 1:
            raise ValueError(f"frame size must be positive, got {self.width}x{self.height}")
        size = (self.width, self.height)
        plain = self.ctx.framebuffer(
            color_attachments=[self.ctx.renderbuffer(size, 4)],
            depth_attachment=self.ctx.depth_renderbuffer(size),
        )
        if self.samples > 0:
            samples = min(self.samples, int(self.ctx.info.get("GL_MAX_SAMPLES", 4) or 4))
            self.fbo = self.ctx.framebuffer(
                color_attachments=[self.ctx.renderbuffer(size, 4, samples=samples)],
                depth_attachment=self.ctx.depth_renderbuffer(size, samples=samples),
            )
            self._resolve = plain
        else:
            self.fbo = plain

    def use(self) -> None:
        self.fbo.use()
        self.ctx.viewport = (0, 0, self.width, self.height)

    def read(self) -> np.ndarray:
        """The frame as (H, W, 3) uint8, top row first (GL's rows run bottom-up)."""
        source = self.fbo
        finish_drawing(self.ctx)  # the drawing, then the resolve, each without the GIL
        if self._resolve is not None:
            self.ctx.copy_framebuffer(self._resolve, self.fbo)
            source = self._resolve
            finish_drawing(self.ctx)
        raw = source.read(components=3, alignment=1)
        frame = np.frombuffer(raw, dtype=np.uint8).reshape(self.height, self.width, 3)
        return np.ascontiguousarray(frame[::-1])

    def release(self) -> None:
        for fb in (self.fbo, self._resolve):
            if fb is None:
                continue
            for att in (*fb.color_attachments, fb.depth_attachment):
                if att is not None:
                    att.release()
            fb.release()
        self._resolve = None


def renderer_name(ctx: Any) -> str:
    """``GL_RENDERER`` of a context (e.g. 'llvmpipe (LLVM 15...)'), for reports."""
    return str(ctx.info.get("GL_RENDERER", "unknown"))
