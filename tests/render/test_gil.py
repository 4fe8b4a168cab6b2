"""Reading a frame back waits for the drawing without holding Python's GIL
(drumtutor/core/render/context.finish_drawing): moderngl holds it in every GL call, and llvmpipe
rasterises while the frame is read, so the app's UI thread stood still for the whole
render (keys waited 15-50 ms). Checked without timing: with a switch interval far longer
than the test, another thread can only run while the rendering thread lets go of the
GIL, and it must have run by the time the wait for the drawing returns."""
from __future__ import annotations

import sys
import threading
import time

from drumtutor.core.render import context
from drumtutor.core.render.camera import preset


def test_the_wait_for_the_drawing_lets_other_threads_run(gl_ctx, kit, monkeypatch):
    from drumtutor.core.render.view import KitView

    assert context._gl_finish() is not None  # EGL hands out glFinish here
    view = KitView(1280, 720, ctx=gl_ctx)
    view.set_kit(kit)
    lo, hi = view.bounds()
    camera = preset("front", lo, hi, 1280 / 720)
    view.render(camera)  # shaders compiled, buffers made: the next render only draws

    started, ran = threading.Event(), threading.Event()
    seen: list[bool] = []
    real = context.finish_drawing

    def marked(ctx) -> None:
        started.set()
        real(ctx)
        seen.append(ran.is_set())

    def other() -> None:
        started.wait()
        ran.set()

    monkeypatch.setattr(context, "finish_drawing", marked)
    old = sys.getswitchinterval()
    sys.setswitchinterval(30.0)  # no forced switches: only a released GIL lets `other` run
    try:
        helper = threading.Thread(target=other)
        helper.start()
        time.sleep(0.05)  # `other` is waiting for the event (the GIL released)
        frame = view.render(camera)
    finally:
        sys.setswitchinterval(old)
        started.set()
        helper.join(10)
        view.release()
    assert seen and seen[0], "the other thread could not run while the frame was drawn"
    assert frame.shape == (720, 1280, 3) and frame.any()

