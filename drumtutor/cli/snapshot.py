"""``drumtutor snapshot SONG|KIT -o OUT.png``: one rendered frame as a PNG."""
from __future__ import annotations

import argparse
import io
import math
import sys
from pathlib import Path

from drumtutor.cli import outputs
from drumtutor.core.base.atomic import write_bytes_atomic, write_error
from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.base.limits import MAX_RENDER_SAMPLES


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "snapshot", help="render one frame of a song or kit to a PNG",
        description="Render the 3D view of a kit (or a song's kit and drummer at a time) "
                    "to a PNG file.")
    p.add_argument("source", metavar="SONG|KIT", help="a song or kit file (.toml)")
    outputs.add(p, "OUT.png", "PNG to write (atomically)")
    p.add_argument("--at", type=float, default=0.0, metavar="SECONDS",
                   help="song time to show (default 0)")
    p.add_argument("--size", default="1280x720", metavar="WxH", help="image size (1280x720)")
    p.add_argument("--camera", default="drummer",
                   choices=["drummer", "front", "left", "right", "top"], help="view (drummer)")
    p.add_argument("--orbit", default=None, metavar="YAW,PITCH",
                   help="turn the camera about the kit by these degrees from the preset "
                        "(e.g. -40,10)")
    p.add_argument("--zoom", type=float, default=1.0, metavar="F",
                   help="move closer (F > 1) or farther (F < 1) than the preset")
    p.add_argument("--markers", action="store_true", help="show the hitpoints")
    p.add_argument("--select", metavar="PART", help="highlight a part, as the kit editor does")
    p.add_argument("--no-drummer", action="store_true", help="draw the kit alone")
    p.add_argument("--drummer", metavar="FILE.wrl",
                   help="an H-Anim humanoid to play instead of the default drummer")
    p.add_argument("--msaa", type=int, default=4, metavar="N",
                   help="multisample anti-aliasing samples, 0 to turn off (4)")
    p.add_argument("--textures", action="store_true", help="simple procedural textures")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from PIL import Image

    from drumtutor.core.render.loading import load_drummer, load_subject, parse_size
    from drumtutor.core.render.posing import pose_source
    from drumtutor.core.render.view import KitView

    out = Path(args.output)
    if out.suffix.lower() != ".png":
        raise DrumtutorError("the snapshot is written as PNG: name it OUT.png", str(out))
    if args.at < 0:
        raise DrumtutorError(f"--at {args.at}: time must be >= 0")
    outputs.check(args)
    width, height = parse_size(args.size)
    samples = max(1, args.msaa) * width * height
    if samples > MAX_RENDER_SAMPLES:
        raise DrumtutorError(f"--size {width}x{height} with --msaa {args.msaa}: "
                             f"{samples / 1e6:.0f} million samples (at most "
                             f"{MAX_RENDER_SAMPLES / 1e6:.0f} million; a smaller size or "
                             "fewer samples)")
    orbit = _orbit(args.orbit)
    if args.zoom <= 0:
        raise DrumtutorError(f"--zoom {args.zoom}: must be positive")
    subject = load_subject(args.source)
    if args.select and subject.kit.find(args.select) is None:
        raise DrumtutorError(f"--select: no part {args.select!r} in the kit", args.source)
    figure = None
    if args.drummer and not args.no_drummer:
        from drumtutor.core.motion.figure import figure_or_error

        figure = figure_or_error(args.drummer)
    humanoid = (None if args.no_drummer else figure.humanoid if figure else
                load_drummer(lambda m: print(f"drumtutor: {m}", file=sys.stderr)))
    pose = pose_source(subject.kit, subject.song, humanoid, figure=figure)(args.at)
    view = KitView(width, height, samples=max(0, args.msaa), textures=args.textures)
    try:
        view.set_kit(figure.fit_kit(subject.kit) if figure else subject.kit)
        if humanoid is not None:
            view.set_drummer(humanoid)
        view.show_markers = args.markers
        view.selected = args.select
        camera = view.preset(args.camera, pose)
        camera.orbit(*orbit)
        camera.zoom(args.zoom)
        frame = view.render(camera, pose)
    finally:
        view.release()
    # Encoded in memory, then written atomically: a kill leaves the old PNG or the new one,
    # never a part of one, and never writes through a link (no file leaked).
    png = io.BytesIO()
    Image.fromarray(frame).save(png, format="PNG")
    try:
        write_bytes_atomic(out, png.getvalue())
    except OSError as exc:
        raise write_error(exc, out) from None
    return 0


def _orbit(text: str | None) -> tuple[float, float]:
    if not text:
        return 0.0, 0.0
    try:
        yaw, pitch = (math.radians(float(v)) for v in text.split(","))
    except ValueError:
        raise DrumtutorError(f"--orbit {text!r} must look like -40,10 (degrees)") from None
    return yaw, pitch
