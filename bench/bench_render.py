"""Renderer speed on this machine (llvmpipe when there is no GPU): frames per second of
the full scene (room + default kit + drummer) at three sizes, and render-video speed in
times real time. Prints figures; asserts nothing."""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from drumtutor.core.kit.files import load_kit
from drumtutor.core.render.context import RenderUnavailable, renderer_name
from drumtutor.core.render.loading import load_drummer
from drumtutor.core.render.posing import pose_source
from drumtutor.core.render.view import KitView

ROOT = Path(__file__).resolve().parents[1]
SIZES = ((320, 180), (640, 360), (1280, 720))


def fps(view: KitView, pose_at, seconds: float = 1.5) -> tuple[float, float]:
    """(frames/s with read-back, frames/s drawing only), the drummer camera, posing
    every frame as live playback does."""
    cam = view.preset("drummer", pose_at(0.0))
    view.render(cam, pose_at(0.0))  # warm: shader compile, first upload
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        view.render(cam, pose_at(n / 60.0))
        n += 1
    full = n / (time.perf_counter() - t0)
    n, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds / 2:
        view.apply(pose_at(n / 60.0))
        view.renderer.draw(cam)
        view.renderer.ctx.finish()
        n += 1
    return full, n / (time.perf_counter() - t0)


def main() -> int:
    kit = load_kit(ROOT / "kits" / "default.toml")
    humanoid = load_drummer()
    pose_at = pose_source(kit, None, humanoid)
    try:
        view = KitView(*SIZES[0])
    except RenderUnavailable as exc:
        print(f"render: skipped: {exc}")
        return 0
    view.set_kit(kit)
    if humanoid is not None:
        view.set_drummer(humanoid)
    print(f"renderer: {renderer_name(view.renderer.ctx)}")
    print(f"scene: {view.triangle_count} triangles (room + kit"
          f"{' + drummer' if humanoid is not None else ''})")
    for w, h in SIZES:
        view.resize(w, h)
        full, draw = fps(view, pose_at)
        print(f"full scene {w}x{h}: {full:6.1f} fps with read-back "
              f"({1000 / full:5.1f} ms/frame), {draw:6.1f} fps draw only")
    view.release()

    from drumtutor.core.render.video import render_video
    from drumtutor.core.song.files import load_song

    song, skit = load_song(ROOT / "songs" / "rock-beat.toml")
    view = KitView(640, 360)
    view.set_kit(skit)
    if humanoid is not None:
        view.set_drummer(humanoid)
    pose_at = pose_source(skit, song, humanoid)
    cam = view.preset("drummer", pose_at(0.0))
    with tempfile.TemporaryDirectory() as tmp:
        for fps_v, secs in ((30, 4.0), (60, 4.0)):
            out = Path(tmp) / f"bench{fps_v}.mp4"
            res = render_video(out, view, cam, pose_at, secs, fps_v)
            print(f"render-video 640x360 @{fps_v} fps (H.264, no audio): "
                  f"{res.speed:5.2f}x real time ({res.frames} frames in {res.wall_s:.2f} s)")
        out = Path(tmp) / "bench_audio.mp4"
        from drumtutor.core.timeline.strokes import length_seconds

        t0 = time.perf_counter()
        res = render_video(out, view, cam, pose_at, length_seconds(song), 30, skit, song)
        print(f"render-video 640x360 @30 fps with audio, whole song ({res.seconds:.1f} s): "
              f"{res.speed:5.2f}x real time ({time.perf_counter() - t0:.2f} s)")
    view.release()
    return 0


if __name__ == "__main__":
    sys.exit(main())
