"""``drumtutor export-motion SONG -o OUT.bvh|OUT.json``: the performance as data: the
figure's skeleton and joint rotations per frame (BVH, opens in Blender), or per frame the
world positions of every joint and both sticks' ends, with the strokes and the kit's parts
as simple shapes (JSON). Conventions: ``drumtutor.core.motion.export``."""
from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from drumtutor.cli import outputs
from drumtutor.core.base.atomic import write_error
from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.base.limits import MAX_EXPORT_FRAMES


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "export-motion", help="write the drummer's motion on a song as BVH or JSON",
        description="Write the performance of a song as data: OUT.bvh (the figure's "
                    "skeleton and its joint rotations per frame) or OUT.json (per frame "
                    "the world positions of every joint and both stick ends; the strokes; "
                    "the kit's parts as simple shapes). Metres, Y up.")
    p.add_argument("song", metavar="SONG", help="a song file (.toml)")
    outputs.add(p, "OUT.bvh|OUT.json", "motion file to write (atomically)")
    p.add_argument("--fps", type=float, default=30.0, help="frames per second (30)")
    p.add_argument("--tempo", type=float, help="play at this tempo (BPM)")
    p.add_argument("--kit", help="play on this kit instead of the song's")
    p.add_argument("--drummer", metavar="FILE.wrl",
                   help="an H-Anim humanoid to play instead of the default drummer")
    p.add_argument("--seconds", type=float, default=None,
                   help="length to export (default: the whole song)")
    p.add_argument("--planner", choices=["natural", "thesis"], help="hand planner")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = Path(args.output)
    kind = out.suffix.lower()
    if kind not in (".bvh", ".json"):
        raise DrumtutorError("the motion is written as .bvh or .json", str(out))
    if not (math.isfinite(args.fps) and 1 <= args.fps <= 240):
        raise DrumtutorError(f"--fps {args.fps:g}: must be 1..240")
    if args.seconds is not None and not (math.isfinite(args.seconds) and args.seconds > 0):
        raise DrumtutorError(f"--seconds {args.seconds:g}: must be positive")
    if args.tempo is not None and not (math.isfinite(args.tempo) and 1 <= args.tempo <= 200):
        raise DrumtutorError(f"--tempo {args.tempo:g}: must be 1..200 BPM")
    outputs.check(args)

    from drumtutor.core.base.atomic import write_text_atomic
    from drumtutor.core.kit.files import load_kit
    from drumtutor.core.motion import cached
    from drumtutor.core.motion.export import bvh_text, json_data, sample
    from drumtutor.core.motion.figure import figure_or_error
    from drumtutor.core.song.files import load_song
    from drumtutor.core.timeline.strokes import length_seconds

    figure = figure_or_error(args.drummer) if args.drummer else None
    kit = load_kit(args.kit) if args.kit else None
    song, kit = load_song(args.song, kit)
    tempo = args.tempo or song.tempo
    seconds = args.seconds if args.seconds is not None else length_seconds(song, tempo)
    if seconds * args.fps > MAX_EXPORT_FRAMES:  # before the performance is built
        raise DrumtutorError(f"{seconds:g} s at {args.fps:g} fps is {seconds * args.fps:.0f} "
                             f"frames (at most {MAX_EXPORT_FRAMES}; fewer --seconds or a "
                             "lower --fps)")
    perf = cached.performance(kit, song, tempo, args.planner, figure=figure)
    frames = sample(perf, args.fps, seconds)
    if kind == ".bvh":
        text = bvh_text(perf, frames, args.fps)
    else:
        text = json.dumps(json_data(perf, frames, args.fps), separators=(",", ":")) + "\n"
    try:
        write_text_atomic(out, text)
    except OSError as exc:
        raise write_error(exc, out) from None
    print(f"{out}: {len(frames.times)} frames at {args.fps:g} fps, {seconds:.2f} s, "
          f"{len(perf.rig.skel)} joints ({perf.rig.figure.name if perf.rig.figure else 'default drummer'})")
    return 0
