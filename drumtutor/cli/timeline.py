"""``drumtutor timeline SONG --json``: every stroke with its exact time."""
from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser("timeline", help="print every stroke of a song with its time")
    p.add_argument("song", metavar="SONG")
    p.add_argument("--json", action="store_true", help="one JSON object (default: a table)")
    p.add_argument("--tempo", type=float, help="play at this tempo (BPM: the song's; blocks with a tempo of their "
                        "own scale with it) instead")
    p.add_argument("--block", type=int, help="only this block (1-based), looped")
    p.add_argument("--loops", type=int, default=1, help="times to play (with --block: the block)")
    p.add_argument("--planner", choices=["natural", "thesis"],
                   help="hand planner (default: the song's, else natural)")
    p.set_defaults(func=run)


def run(args) -> int:
    from drumtutor.core.base.errors import SongError
    from drumtutor.core.motion.plan import planned_strokes
    from drumtutor.core.song.files import load_song
    from drumtutor.core.timeline.strokes import length_seconds

    song, kit = load_song(args.song)
    tempo = args.tempo or song.tempo
    if not 1 <= tempo <= 200:
        raise SongError("tempo must be 1..200 BPM", args.song, "--tempo")
    block = None if args.block is None else args.block - 1
    if block is not None and not 0 <= block < len(song.blocks):
        raise SongError(f"the song has {len(song.blocks)} blocks", args.song, "--block")
    ss = planned_strokes(kit, song, tempo, block, args.loops, args.planner)
    length = length_seconds(song, tempo, block, args.loops)
    if args.json:
        doc = {"tempo": tempo, "length": length,
               "strokes": [{"time": s.time, "hitpoint": s.hitpoint, "role": s.role,
                            "limb": s.limb, "velocity": s.velocity, "kind": s.kind,
                            "block": s.block + 1, "step": s.step, "offset": s.offset,
                            "set": s.set_hand is not None, "grace": s.grace,
                            "accent": s.accent}
                           for s in ss]}
        print(json.dumps(doc, indent=1))
        return 0
    print(f"{song.title}: {len(ss)} strokes, {length:.3f} s at {tempo:g} BPM"
          f"{song.block_changes_text()}")
    if any(s.set_hand or s.grace for s in ss):
        print("limb*: the hand set in the song; g: a grace note")
    print(f"{'time s':>9}  {'block':>5} {'step':>5}  {'hitpoint':<18} {'limb':<4} vel")
    for s in ss:
        mark = {1: "+", -1: "-"}.get(s.offset, "")
        limb = (s.limb or "-") + ("*" if s.set_hand else "")
        grace = "  g" if s.grace else ""
        print(f"{s.time:9.4f}  {s.block + 1:5d} {s.step:4d}{mark:1}  {s.hitpoint:<18} "
              f"{limb:<4} {s.velocity}{grace}")
    return 0
