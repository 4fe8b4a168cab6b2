"""``drumtutor progress [SONG]``: accuracy and tempo per day, from the saved take scores."""
from __future__ import annotations

import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser(
        "progress", help="accuracy and tempo per day, from your recorded takes",
        description="One row a day from the scores `drumtutor record` saved: the best "
                    "take's share of notes within ±25 ms as a bar, the fastest tempo "
                    "played, and how many takes. Plain text (# bars) when not a terminal.")
    p.add_argument("song", type=Path, nargs="?", metavar="SONG",
                   help="only this song's takes (default: every song's)")
    p.set_defaults(func=run)


def run(args) -> int:
    from drumtutor.core.base.errors import SongError
    from drumtutor.core.listen.progress import by_day, plot_lines
    from drumtutor.core.listen.take import load_scores, takes_dir

    if args.song is not None and not args.song.is_file():
        raise SongError("file not found", args.song)
    scores, skipped = load_scores()
    for line in skipped:
        print(f"drumtutor: warning: {line}", file=sys.stderr)
    days = by_day(scores, args.song)
    if not days:
        which = f" of {args.song}" if args.song is not None else ""
        print(f"no takes{which} yet (looked in {takes_dir()}): record one with "
              "`drumtutor record SONG --midi-in PORT`")
        return 0
    for line in plot_lines(days, unicode=sys.stdout.isatty()):
        print(line)
    return 0
