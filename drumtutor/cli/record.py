"""``drumtutor record SONG --midi-in PORT``: play the song on a kit, keep the take, score it."""
from __future__ import annotations

import json
import signal
import stat
import sys
from pathlib import Path

from drumtutor.cli.score import add_grading_options, check_block, check_tempo, check_window


def register(sub) -> None:
    p = sub.add_parser(
        "record", help="record a take from a MIDI kit and score it",
        description="Count in one bar (printed), record the kit's hits while you play the "
                    "song (or one block) from the written part, then save the take (a MIDI "
                    "file and its score, in your data folder: never beside the song) and "
                    "print its score. Ctrl-C or an unplugged kit ends the take early; what "
                    "was played is kept.")
    p.add_argument("song", type=Path, metavar="SONG", help="song file (.toml)")
    p.add_argument("--midi-in", required=True, metavar="PORT",
                   help="a raw MIDI device (/dev/snd/midiC1D0, or a FIFO standing in for "
                        "one) or a sequencer port as `drumtutor midi-ports` lists it")
    p.add_argument("--loops", type=int, default=1, metavar="N",
                   help="times to play the song (or --block)")
    p.add_argument("--block", type=int, default=None, metavar="N",
                   help="play only block N (from 1), --loops times")
    p.add_argument("--tempo", type=float, default=None, metavar="BPM",
                   help="tempo (default: the song's); blocks with a tempo of their own scale")
    p.add_argument("--map", choices=("gm", "td11"), default="gm",
                   help="the kit's pitch map (default General MIDI); pads you taught in "
                        "learn mode win over it")
    add_grading_options(p)
    p.set_defaults(func=run)


def _count_in(song, tempo: float, block: int | None) -> tuple[list[float], float]:
    """(each count-in beat's time, the bar's length): a bar of the first block played, in
    its meter at its tempo, as the metronome's count-in."""
    from drumtutor.core.song.model import TICKS_PER_STEP
    from drumtutor.core.timeline.tempomap import played_tempos, tick_seconds

    first = 0 if block is None else block
    meter = song.meter_of(first)
    step_s = TICKS_PER_STEP * tick_seconds(played_tempos(song, tempo)[first])
    return [b * step_s for b in meter.beats], meter.bar_steps * step_s


def run(args) -> int:
    from drumtutor.cli.score import grade, load_kits, print_report
    from drumtutor.core.listen.padmap import PadMap, load_learned
    from drumtutor.core.listen.ports import is_raw, open_input
    from drumtutor.core.listen.recorder import record
    from drumtutor.core.listen.take import Take, save_take
    from drumtutor.core.timeline.strokes import length_seconds

    window = check_window(args.window)
    song, song_kit, play_kit = load_kits(args.song, args.kit)
    tempo = check_tempo(args.tempo if args.tempo is not None else song.tempo, args.song)
    block = check_block(song, args.block, args.loops, args.song)
    length = length_seconds(song, tempo, block, args.loops)
    count_in, lead_in = _count_in(song, tempo, block)
    learned, warnings = load_learned(play_kit)
    for w in warnings:
        print(f"drumtutor: warning: {w}", file=sys.stderr)
    pads = PadMap(play_kit, args.map, learned)

    if is_raw(args.midi_in) and _is_fifo(args.midi_in):
        print(f"waiting for a writer on {args.midi_in} ...", file=sys.stderr, flush=True)
    inp = open_input(args.midi_in)
    # With --json, stdout is the JSON alone: the count-in goes to stderr.
    out = sys.stderr if args.json else sys.stdout
    what = f"block {args.block}" if args.block is not None else "the song"
    loops = f", {args.loops} times" if args.loops > 1 else ""
    print(f"{song.title}: playing {what}{loops} at {tempo:g} BPM, {length:.1f} s, from "
          f"{args.midi_in}", file=out, flush=True)
    print("count-in:", end="", file=out, flush=True)

    def beat(k: int) -> None:
        print(f" {k}" if k else "  go", end="" if k else "\n", file=out, flush=True)

    stopped = []
    old = signal.signal(signal.SIGINT, lambda *_: stopped.append(True))
    try:
        rec = record(inp, pads, length, count_in, lead_in, window, on_beat=beat,
                     stop=lambda: bool(stopped))
    finally:
        signal.signal(signal.SIGINT, old)
        inp.close()
    problems = inp.parser.problems.lines() if hasattr(inp, "parser") else []
    for line in [*rec.events, *problems]:
        print(f"drumtutor: warning: {args.midi_in}: {line}", file=sys.stderr)
    if rec.unmapped:
        notes = ", ".join(f"{p} ×{n}" for p, n in sorted(rec.unmapped.items()))
        print(f"drumtutor: warning: {args.midi_in}: notes the {args.map} map does not place "
              f"on this kit, ignored: {notes}", file=sys.stderr)

    result, _ = grade(song, song_kit, play_kit, tempo, block, args.loops, rec.hits, window)
    take = Take(Path(args.song).resolve(), song.title, play_kit.name, tempo, song.tempo,
                rec.hits, lead_in * tempo / 60.0, args.loops, args.block, args.midi_in,
                events=list(rec.events))
    score_doc = result.to_json()
    mid, js = save_take(take, play_kit, score_doc)
    if args.json:
        print(json.dumps({"take": str(mid), "score_file": str(js), "tempo": tempo,
                          "ended": rec.ended, "events": rec.events, **score_doc}, indent=1))
        return 0
    print_report(f"{song.title} at {tempo:g} BPM", result, sys.stdout.isatty())
    print(f"\ntake saved: {mid}\nscore saved: {js}")
    return 0


def _is_fifo(path: str) -> bool:
    try:
        return stat.S_ISFIFO(Path(path).stat().st_mode)
    except OSError:
        return False
