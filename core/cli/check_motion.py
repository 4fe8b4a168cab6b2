"""``drumtutor check-motion SONG``: how well the drummer plays a song (per stroke and in
sum): stick on the hitpoint, stick angle, joint limits, arm crossings, reachability."""
from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser("check-motion", help="measure the drummer's motion on a song")
    p.add_argument("song", metavar="SONG")
    p.add_argument("--json", action="store_true", help="one JSON object (default: a table)")
    p.add_argument("--tempo", type=float, help="play at this tempo (BPM)")
    p.add_argument("--kit", help="play on this kit instead of the song's")
    p.add_argument("--planner", choices=["natural", "thesis"], help="hand planner")
    p.add_argument("--drummer", metavar="FILE.wrl",
                   help="an H-Anim humanoid to play instead of the default drummer")
    p.set_defaults(func=run)


def run(args) -> int:
    from core.errors import SongError
    from core.kit.files import load_kit
    from core.motion.check import check_performance, to_json
    from core.motion.performance import Performance
    from core.song.files import load_song

    kit = load_kit(args.kit) if args.kit else None
    song, kit = load_song(args.song, kit)
    tempo = args.tempo or song.tempo
    if not 1 <= tempo <= 200:
        raise SongError("tempo must be 1..200 BPM", args.song, "--tempo")
    figure = None
    if args.drummer:
        from core.motion.figure import figure_or_error

        figure = figure_or_error(args.drummer)
    perf = Performance.build(kit, song, tempo, args.planner, figure=figure)
    checks, summary = check_performance(perf)
    if args.json:
        print(json.dumps(to_json(checks, summary), indent=1))
        return 0
    print(f"{song.title} at {tempo:g} BPM on kit {kit.name!r}: {summary['strokes']} strokes")
    print(f"{'time s':>8} {'hitpoint':<16} {'limb':<4} {'vel':>3} {'error mm':>8} {'angle°':>7} "
          f"{'limits':>6} {'cross':>5} reach")
    for c in checks:
        err = "-" if c.tip_error_m is None else f"{c.tip_error_m * 1000:.2f}"
        ang = "-" if c.stick_angle_deg is None else f"{c.stick_angle_deg:.1f}"
        print(f"{c.time:8.3f} {c.hitpoint:<16} {c.limb or '-':<4} {c.velocity:3d} {err:>8} "
              f"{ang:>7} {c.limit_violations:6d} {c.crossings:5d} "
              f"{'NO' if c.unreachable else 'ok'}")
    s = summary
    print(f"max error {s['max_tip_error_m'] * 1000:.2f} mm; stick angles "
          f"{s['min_stick_angle_deg']:.1f}..{s['max_stick_angle_deg']:.1f}°; "
          f"{s['limit_violations']} limit violations, {s['crossings']} crossings, "
          f"{s['unreachable']} unreachable")
    return 0
