"""A picture of the running app for the README: ``python -m drumtutor.tui.screenshot OUT.svg
[--song SONG] [--mode song|kit] [--size 120x40]``. Runs the app headless (no terminal,
silent audio), waits until the sticking and the 3D view are ready, and saves Textual's
SVG screenshot; with ``--png`` also a PNG when ``cairosvg`` is installed."""
from __future__ import annotations

import argparse
import asyncio
import os
import time
from pathlib import Path


async def _shoot(song: Path, out: Path, mode: str, size: tuple[int, int], steps: int) -> None:
    from drumtutor.core.edit.document import Document
    from drumtutor.core.edit.loading import open_song_or_kit
    from drumtutor.tui.app import DrumtutorApp

    kit, s, _ = open_song_or_kit(song)
    app = DrumtutorApp(Document(kit, s, song), None, "halfblock")
    async with app.run_test(size=size) as pilot:
        for _ in range(steps):
            await pilot.press("right")
        if mode == "kit":
            await pilot.press("f2", "down", "down", "down")
        deadline = time.monotonic() + 30
        view = app.view

        def ready() -> bool:
            return (app.sticking_revision == app.doc.revision and view.frames > 0
                    and (mode == "kit" or app.performance is not None)
                    and view.frame_time is not None
                    and abs(view.frame_time - app.view_time()) < 1e-9)

        while not ready() and time.monotonic() < deadline:
            await pilot.pause()
            await asyncio.sleep(0.05)
        await pilot.pause()
        app.save_screenshot(str(out.name), str(out.parent))


def main(argv: list[str] | None = None) -> int:
    from drumtutor.core.base import paths

    p = argparse.ArgumentParser(prog="python -m drumtutor.tui.screenshot")
    p.add_argument("output", type=Path)
    p.add_argument("--song", type=Path, default=paths.DEFAULT_SONG)
    p.add_argument("--mode", choices=["song", "kit"], default="song")
    p.add_argument("--size", default="120x40")
    p.add_argument("--steps", type=int, default=8, help="cursor steps to the right first")
    p.add_argument("--png", action="store_true", help="also write OUT.png (needs cairosvg)")
    args = p.parse_args(argv)
    os.environ.setdefault("DRUMTUTOR_AUDIO", "null")
    w, h = (int(v) for v in args.size.lower().split("x"))
    args.output.parent.mkdir(parents=True, exist_ok=True)
    asyncio.run(_shoot(args.song, args.output, args.mode, (w, h), args.steps))
    if args.png:
        import cairosvg

        cairosvg.svg2png(url=str(args.output), write_to=str(args.output.with_suffix(".png")))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
