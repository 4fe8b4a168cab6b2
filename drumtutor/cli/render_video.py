"""``drumtutor render-video SONG -o OUT.mp4|OUT.gif``: the animation with its audio."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drumtutor.cli import outputs
from drumtutor.core.base.atomic import output_path
from drumtutor.core.base.errors import DrumtutorError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "render-video", help="render a song's animation to MP4 (with audio) or GIF",
        description="Render the drummer playing a song to an H.264 MP4 with the song's "
                    "audio, or to an animated GIF.")
    p.add_argument("song", metavar="SONG", help="a song file (.toml)")
    outputs.add(p, "OUT.mp4|OUT.gif", "video to write (atomically)")
    p.add_argument("--fps", type=int, default=30, choices=[15, 24, 25, 30, 50, 60],
                   help="frames per second (30)")
    p.add_argument("--size", default="640x360", metavar="WxH", help="frame size (640x360)")
    p.add_argument("--camera", default="drummer",
                   choices=["drummer", "front", "left", "right", "top"], help="view (drummer)")
    p.add_argument("--seconds", type=float, default=None,
                   help="length to render (default: the whole song)")
    p.add_argument("--msaa", type=int, default=0, metavar="N", help="anti-aliasing samples (0)")
    p.add_argument("--drummer", metavar="FILE.wrl",
                   help="an H-Anim humanoid to play instead of the default drummer")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from drumtutor.core.render.loading import load_drummer, load_subject, parse_size
    from drumtutor.core.render.posing import pose_source
    from drumtutor.core.render.video import progress_bar, render_video
    from drumtutor.core.render.view import KitView

    out = Path(args.output)
    if out.suffix.lower() not in (".mp4", ".gif"):
        raise DrumtutorError("the video is written as .mp4 or .gif", str(out))
    if out.suffix.lower() == ".gif" and args.fps > 50:
        raise DrumtutorError(f"--fps {args.fps}: a GIF plays at most 50 fps (its delays are "
                             "whole centiseconds and viewers slow shorter ones)")
    outputs.check(args)  # said before minutes of rendering, not after
    width, height = parse_size(args.size)
    if out.suffix.lower() == ".mp4" and (width % 2 or height % 2):
        raise DrumtutorError(f"--size {args.size}: H.264 needs even width and height")
    subject = load_subject(args.song)
    if subject.song is None:
        raise DrumtutorError("render-video needs a song (this is a kit)", args.song)
    if args.seconds is not None and args.seconds <= 0:
        raise DrumtutorError(f"--seconds {args.seconds}: must be positive")
    from drumtutor.core.timeline.strokes import length_seconds

    seconds = args.seconds if args.seconds is not None else length_seconds(subject.song)
    figure = None
    if args.drummer:
        from drumtutor.core.motion.figure import figure_or_error

        figure = figure_or_error(args.drummer)
    humanoid = (figure.humanoid if figure else
                load_drummer(lambda m: print(f"drumtutor: {m}", file=sys.stderr)))
    pose_at = pose_source(subject.kit, subject.song, humanoid, figure=figure)
    view = KitView(width, height, samples=max(0, args.msaa))
    try:
        view.set_kit(figure.fit_kit(subject.kit) if figure else subject.kit)
        if humanoid is not None:
            view.set_drummer(humanoid)
        camera = view.preset(args.camera, pose_at(0.0))
        # The whole song keeps its ringing tail; --seconds cuts picture and sound.
        # Rendered into a temp file of our own beside OUT, which replaces OUT (fsync,
        # rename) only when the video is whole: a kill or a failure keeps the old one.
        with output_path(out) as tmp:
            result = render_video(tmp, view, camera, pose_at, seconds, args.fps,
                                  subject.kit, subject.song, progress_bar("render-video"),
                                  to_audio_end=args.seconds is None)
    finally:
        view.release()
    note = "with audio" if result.audio else "video only"
    print(f"{out}: {result.frames} frames, {result.seconds:.2f} s at {args.fps} fps ({note}), "
          f"{result.speed:.2f}x real time", file=sys.stderr)
    return 0
