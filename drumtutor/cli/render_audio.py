"""``drumtutor render-audio SONG -o OUT.wav``: the song's sound as a 16-bit stereo WAV."""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from drumtutor.cli import outputs
from drumtutor.core.base.atomic import write_error
from drumtutor.core.base.errors import SongError

LONG_RENDER_S = 20.0  # songs longer than this get a progress bar on a terminal


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "render-audio", help="render a song (or one block looped) to a WAV file",
        description="Render a song's audio, the tail of the last sounds included, to a "
                    "16-bit stereo WAV. The same song always gives the same bytes.")
    p.add_argument("song", type=Path, metavar="SONG", help="song file (.toml)")
    outputs.add(p, "OUT.wav", "WAV file to write (atomically)")
    p.add_argument("--tempo", type=float, default=None, metavar="BPM",
                   help="tempo (default: the song's); blocks with a tempo of their own "
                        "scale with it")
    p.add_argument("--block", type=int, default=None, metavar="N",
                   help="render only this block (counted from 1), looped --loops times")
    p.add_argument("--loops", type=int, default=1, metavar="K",
                   help="how many times to play --block (without it: the whole song)")
    p.add_argument("--rate", type=int, choices=(44100, 48000), default=44100,
                   help="sample rate in Hz (default 44100)")
    p.add_argument("--metronome", action="store_true", help="add the metronome's clicks")
    p.add_argument("--count-in", action="store_true", help="one bar of clicks before the song")
    p.set_defaults(func=run)


class _Bar:
    """A one-line progress bar on stderr."""

    def __init__(self) -> None:
        self.last = -1

    def __call__(self, done: int, total: int) -> None:
        pct = int(100 * done / max(total, 1))
        if pct != self.last:
            self.last = pct
            filled = pct * 30 // 100
            sys.stderr.write(f"\rrendering [{'#' * filled}{'.' * (30 - filled)}] {pct:3d}%")
            if done >= total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def run(args: argparse.Namespace) -> int:
    from drumtutor.core.audio.mixer import VoiceBank
    from drumtutor.core.audio.render import render_to_wav
    from drumtutor.core.audio.schedule import Score
    from drumtutor.core.song.files import load_song
    from drumtutor.core.song.model import TEMPO_RANGE
    from drumtutor.core.timeline.strokes import length_seconds

    outputs.check(args)
    song, kit = load_song(args.song)
    if args.tempo is not None and not TEMPO_RANGE[0] <= args.tempo <= TEMPO_RANGE[1]:
        raise SongError(f"tempo must be {TEMPO_RANGE[0]:g}..{TEMPO_RANGE[1]:g} BPM, "
                        f"not {args.tempo:g}", None, "--tempo")
    block = None
    if args.block is not None:
        if not 1 <= args.block <= len(song.blocks):
            raise SongError(f"--block must be 1..{len(song.blocks)}, not {args.block}",
                            args.song, "--block")
        block = args.block - 1
    if args.loops < 1:
        raise SongError("--loops must be at least 1", None, "--loops")
    t0 = time.perf_counter()
    bank = VoiceBank.from_kit(kit, song, args.rate, spread=0.5)
    for err in bank.errors:
        print(f"drumtutor: warning: {err}", file=sys.stderr)
    score = Score.from_song(kit, song)
    tempo = args.tempo or song.tempo
    loops = args.loops
    expect_s = length_seconds(song, tempo, block, loops)
    progress = _Bar() if sys.stderr.isatty() and expect_s > LONG_RENDER_S else None
    try:
        rendered = render_to_wav(args.output, bank, score, tempo, block, loops, args.metronome,
                                 args.count_in, progress)
    except OSError as exc:
        raise write_error(exc, args.output) from None
    nbytes = rendered.nbytes
    took = time.perf_counter() - t0
    print(f"{args.output}: {rendered.seconds:.2f} s of audio at {args.rate} Hz, "
          f"{nbytes / 1e6:.1f} MB, rendered in {took:.2f} s")
    return 0
