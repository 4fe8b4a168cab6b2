"""Frame pacing: the worker renders the newest request and drops the stale ones."""
from __future__ import annotations

import threading
import time

from drumtutor.core.render.worker import RenderWorker


def test_renders_latest_request_and_drops_others():
    started = threading.Event()
    requested = threading.Event()
    rendered: list[float] = []

    def make():
        def render(t: float):
            started.set()
            # A slow frame: the first lasts until the requests below are all in (an event,
            # not a sleep, so a loaded machine cannot let a request through meanwhile).
            if t == 0.0:
                assert requested.wait(30)
            rendered.append(t)
            return f"frame@{t}"
        return render

    w = RenderWorker(make).start()
    try:
        w.request(0.0)
        assert started.wait(30)
        for k in range(1, 20):       # twenty requests while the first frame renders
            w.request(k / 10)
        requested.set()
        t, frame = w.wait_for(1.9, timeout=30.0)
        assert t == 1.9 and frame == "frame@1.9"
        assert rendered[-1] == 1.9 and len(rendered) <= 3
        assert w.stats.dropped >= 17
        assert w.stats.requested == 20
    finally:
        w.stop()


def test_builds_its_renderer_on_its_own_thread():
    seen = {}

    def make():
        seen["thread"] = threading.current_thread().name
        return lambda t: t

    w = RenderWorker(make).start()
    w.request(1.0)
    assert w.wait_for(1.0)[0] == 1.0
    w.stop()
    assert seen["thread"] == "render-worker"


def test_render_error_is_kept_not_raised():
    def make():
        def render(t):
            raise RuntimeError("boom")
        return render

    w = RenderWorker(make).start()
    w.request(0.0)
    w.wait_for(0.0, timeout=2.0)
    w.stop()
    assert isinstance(w.error, RuntimeError)


def test_worker_with_real_viewport(kit):
    from drumtutor.core.motion.pose import ScenePose
    from drumtutor.core.render.viewport import Viewport

    def make():
        vp = Viewport(96, 54)
        vp.set_kit(kit)
        return lambda t: vp.draw(ScenePose(time=t, show_drummer=False))

    w = RenderWorker(make).start()
    w.request(0.25)
    t, frame = w.wait_for(0.25, timeout=10.0)
    w.stop()
    assert t == 0.25 and frame.image.shape == (54, 96, 3) and w.stats.rendered == 1


def test_viewport_worker_follows_the_clock_and_view_changes(kit):
    from drumtutor.core.motion.pose import ScenePose
    from drumtutor.core.render.worker import ViewportWorker

    now = {"t": 0.5}
    w = ViewportWorker(96, 54, lambda t: ScenePose(time=t, show_drummer=False),
                       clock=lambda: now["t"]).start()
    try:
        w.set_kit(kit)
        first = w.wait_for(0.0, timeout=10.0)[1]
        assert first.image.shape == (54, 96, 3)
        w.tick()
        t, frame = w.wait_for(0.5, timeout=10.0)
        assert t == 0.5
        w.orbit(0.8, 0.0)          # a paused view still redraws after a camera change
        before = w.stats.rendered
        deadline = time.monotonic() + 10
        while w.stats.rendered == before and time.monotonic() < deadline:
            time.sleep(0.01)
        _, turned = w.latest()
        assert (abs(turned.image.astype(int) - frame.image.astype(int))).mean() > 3
        w.resize(64, 36)
        deadline = time.monotonic() + 10
        while w.latest()[1].image.shape != (36, 64, 3) and time.monotonic() < deadline:
            time.sleep(0.01)
        assert w.latest()[1].image.shape == (36, 64, 3)
    finally:
        w.stop()
    assert w.error is None


def _nice_of(tid: int) -> int:
    import os

    return os.getpriority(os.PRIO_PROCESS, tid)


def test_the_rendering_thread_and_what_it_starts_run_nicer_than_the_ui():
    """llvmpipe's drawing threads are started by the thread that makes the GL context
    and inherit its priority: the worker lowers its own before it makes the renderer, and
    the thread that asked for frames keeps its own."""
    import sys

    import pytest

    from drumtutor.core.render.worker import RENDER_NICE

    if not sys.platform.startswith("linux"):
        pytest.skip("per-thread nice values are Linux's")
    seen: dict[str, int] = {}

    def make():
        seen["worker"] = _nice_of(threading.get_native_id())
        child = threading.Thread(  # as llvmpipe's threads are, from the worker thread
            target=lambda: seen.setdefault("started", _nice_of(threading.get_native_id())))
        child.start()
        child.join()
        return lambda t: t

    main = _nice_of(threading.get_native_id())
    w = RenderWorker(make).start()
    try:
        w.request(0.0)
        assert w.wait_for(0.0, timeout=5.0) is not None
    finally:
        w.stop()
    assert seen["worker"] == min(19, main + RENDER_NICE)
    assert seen["started"] == seen["worker"]
    assert _nice_of(threading.get_native_id()) == main
