"""``drumtutor score SONG TAKE.mid``: grade a recorded take against the song, offline."""
from __future__ import annotations

import json
import sys
from pathlib import Path

from drumtutor.core.base.errors import SongError

# The engine is imported in ``run`` and the helpers, as in every command here: the parser
# imports every command module, and numpy, the kit model and the planner would add most of
# a second to each ``drumtutor`` call, ``--help`` included.
DEFAULT_WINDOW_MS = 100.0  # drumtutor.core.listen.score.DEFAULT_WINDOW (tests check they agree)

ALIGNMENT = (
    "Alignment: the take's own tempo map gives each hit's time; the song's first beat is "
    "the file's start (or, in a take drumtutor recorded, after the count-in it states), and "
    "the song is played at the file's first tempo (120 BPM when it has none): a take "
    "played slower than the song is graded at the tempo it was played. Hits are not shifted "
    "to the first note: a take that starts late shows as late.")


def register(sub) -> None:
    p = sub.add_parser(
        "score", help="grade a recorded take (MIDI) against the song",
        description="Match each hit of TAKE.mid to the note it played (same hitpoint, or "
                    "the same role on the take's kit) and report early/late, missed and "
                    "extra hits, per hand and per hitpoint. " + ALIGNMENT)
    p.add_argument("song", type=Path, metavar="SONG", help="song file (.toml)")
    p.add_argument("take", type=Path, metavar="TAKE.mid", help="the take, a MIDI file")
    add_grading_options(p)
    p.add_argument("--map", choices=("auto", "gm", "td11"), default="auto",
                   help="the take's pitch map (default: TD-11 when it holds the TD-11's "
                        "hi-hat edge notes, else General MIDI)")
    p.add_argument("--tempo", type=float, metavar="BPM", default=None,
                   help="the tempo the take was played at, when its file says another")
    p.add_argument("--block", type=int, metavar="N", default=None,
                   help="the take plays only block N (from 1), --loops times (default: as "
                        "a drumtutor take says, else the whole song)")
    p.add_argument("--loops", type=int, metavar="K", default=None,
                   help="times the take plays the song or --block (default: as a drumtutor "
                        "take says, else 1)")
    p.set_defaults(func=run)


def add_grading_options(p) -> None:
    p.add_argument("--kit", metavar="KIT", default=None,
                   help="the kit the take was played on (default: the song's): notes are "
                        "matched by role")
    p.add_argument("--window", type=float, metavar="MS", default=DEFAULT_WINDOW_MS,
                   help=f"a hit counts for a note within ±MS (default {DEFAULT_WINDOW_MS:g})")
    p.add_argument("--json", action="store_true", help="one JSON object (default: tables)")


def check_window(ms: float) -> float:
    if not 1 <= ms <= 1000:
        raise SongError(f"--window must be 1..1000 ms, not {ms:g}", None, "--window")
    return ms / 1000.0


def check_tempo(tempo: float, song_path) -> float:
    from drumtutor.core.song.model import TEMPO_RANGE

    if not TEMPO_RANGE[0] <= tempo <= TEMPO_RANGE[1]:
        raise SongError(f"tempo must be {TEMPO_RANGE[0]:g}..{TEMPO_RANGE[1]:g} BPM, "
                        f"not {tempo:g}", song_path, "--tempo")
    return tempo


def check_block(song, block: int | None, loops: int, song_path) -> int | None:
    if loops < 1:
        raise SongError("--loops must be at least 1", None, "--loops")
    if block is None:
        return None
    if not 1 <= block <= len(song.blocks):
        raise SongError(f"--block must be 1..{len(song.blocks)}, not {block}", song_path,
                        "--block")
    return block - 1


def load_kits(song_path: Path, kit_path: str | None):
    """(song, the song's kit, the kit played on)."""
    from drumtutor.core.kit.files import load_kit
    from drumtutor.core.song.files import load_song

    song, song_kit = load_song(song_path)
    play_kit = load_kit(kit_path) if kit_path else song_kit
    return song, song_kit, play_kit


def grade(song, song_kit, play_kit, tempo: float, block: int | None, loops: int,
          hits: list, window: float):
    """(the score, the planned strokes): the same grading for ``score`` and ``record``."""
    from drumtutor.core.listen.padmap import translation
    from drumtutor.core.listen.score import score
    from drumtutor.core.motion.plan import planned_strokes

    strokes = planned_strokes(song_kit, song, tempo, block, loops)
    tr = None if play_kit is song_kit else translation(song_kit, play_kit)
    return score(strokes, hits, window, tr), strokes


def run(args) -> int:
    from drumtutor.core.listen.score import Hit
    from drumtutor.core.listen.take import read_take

    window = check_window(args.window)
    song, song_kit, play_kit = load_kits(args.song, args.kit)
    take = read_take(args.take, play_kit, args.map)
    tempo = check_tempo(args.tempo if args.tempo is not None else take.tempo, args.take)
    loops = args.loops if args.loops is not None else (take.loops or 1)
    block_in = args.block if args.block is not None else take.block
    block = check_block(song, block_in, loops, args.song)
    hits = take.hits
    if args.tempo is not None and abs(args.tempo - take.tempo) > 1e-9:
        # The file's clock ran at its own tempo: its hits are stretched to --tempo.
        k = take.tempo / args.tempo
        hits = [Hit(h.time * k, h.hitpoint, h.velocity, h.pitch) for h in hits]
    result, _ = grade(song, song_kit, play_kit, tempo, block, loops, hits, window)
    result.notes[:0] = take.remarks
    doc = {"song": str(args.song), "take": str(args.take), "kit": play_kit.name,
           "tempo": tempo, "song_tempo": song.tempo, "block": block_in, "loops": loops,
           "pitch_map": take.map_name, "lead_in_s": round(take.lead_in_s, 6),
           **result.to_json()}
    if args.json:
        print(json.dumps(doc, indent=1))
        return 0
    print_report(f"{song.title} at {tempo:g} BPM, take {args.take}", result,
                 sys.stdout.isatty())
    return 0


def _row(name: str, st, w: int) -> str:
    j = st.to_json()

    def f(x, spec):
        return "-" if x is None else format(x, spec)

    within = None if j["within_25ms"] is None else j["within_25ms"] * 100
    return (f"{name:<{w}} {st.notes:>5} {st.matched:>6} {st.missed:>6} {st.extra:>5} "
            f"{f(j['mean_ms'], '+8.1f'):>8} {f(j['sd_ms'], '6.1f'):>6} "
            f"{f(j['mad_ms'], '6.1f'):>6} {f(within, '5.0f'):>5}% "
            f"{f(j['velocity_diff_mean'], '+6.1f'):>6}")


def print_report(title: str, result, unicode: bool) -> None:
    from drumtutor.core.listen.score import histogram_lines, summary_line

    print(f"{title}: {summary_line(result.overall())}")
    for r in result.notes:
        print(f"note: {r}")
    for label, groups in (("hand", result.by_hand()), ("hitpoint", result.by_hitpoint())):
        w = max([len(k) for k in groups] + [len(label)])
        print()
        print(f"{label:<{w}} notes played missed extra  mean ms  SD ms MAD ms ±25ms  vel±")
        for k, st in groups.items():
            print(_row(k, st, w))
    print()
    print("timing per hand (early left, late right):")
    for line in histogram_lines(result, ascii_only=not unicode):
        print(line)
