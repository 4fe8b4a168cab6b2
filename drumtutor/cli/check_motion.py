"""``drumtutor check-motion SONG``: how well the drummer plays a song (per stroke and in
sum): stick on the hitpoint, stick angle, the hand above the surface, joint limits, arm
crossings, collisions with the kit and the body at every frame, tip and joint speeds,
thigh clearance, reachability; and at 240 fps the posture and between-frames rules
(drumtutor.core.motion.posture): elbows, the hand over the shoulder and its surface, joint
and tip speeds, snaps, each hand stroke clean or not. ``--strict`` exits 1 on any breach."""
from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser("check-motion", help="measure the drummer's motion on a song")
    p.add_argument("song", metavar="SONG")
    p.add_argument("--json", action="store_true", help="one JSON object (default: a table)")
    p.add_argument("--tempo", type=float, help="play at this tempo (BPM)")
    p.add_argument("--kit", help="play on this kit instead of the song's")
    p.add_argument("--planner", choices=["natural", "thesis"], help="hand planner")
    p.add_argument("--strict", action="store_true",
                   help="exit 1 on a breach: a collision deeper than 5 mm, a tip stroke's "
                        "hand not above its surface, an in-air tip speed over 15 m/s, a "
                        "joint-limit violation, an unreachable stroke, or a hand stroke that "
                        "breaches a posture rule (see drumtutor/core/motion/posture.py)")
    p.add_argument("--drummer", metavar="FILE.wrl",
                   help="an H-Anim humanoid to play instead of the default drummer")
    p.set_defaults(func=run)


def _mm(v, digits: int = 1) -> str:
    return "-" if v is None else f"{v * 1000:.{digits}f}"


def run(args) -> int:
    from drumtutor.core.base.errors import SongError
    from drumtutor.core.kit.files import load_kit
    from drumtutor.core.motion import cached
    from drumtutor.core.motion.check import THRESHOLDS, check_performance, to_json
    from drumtutor.core.motion.figure import default_figure
    from drumtutor.core.motion.seat_advice import advise
    from drumtutor.core.song.files import load_song

    kit = load_kit(args.kit) if args.kit else None
    song, kit = load_song(args.song, kit)
    tempo = args.tempo or song.tempo
    if not 1 <= tempo <= 200:
        raise SongError("tempo must be 1..200 BPM", args.song, "--tempo")
    figure = None
    if args.drummer:
        from drumtutor.core.motion.figure import figure_or_error

        figure = figure_or_error(args.drummer)
    # Read back from the cache when this kit, song and tempo were played before.
    perf = cached.performance(kit, song, tempo, args.planner, figure=figure)
    checks, summary = check_performance(perf)
    # Where the legs cannot be seated clear of the kit: what collides and what to change.
    seat = advise(kit, figure or default_figure())
    summary["seating"] = {"clear": seat.clear, "depth_mm": round(seat.depth * 1000, 1),
                          "pair": seat.pair, "remedies": seat.remedies}
    failed = bool(summary["breaches"]) and args.strict
    if args.json:
        print(json.dumps(to_json(checks, summary), indent=1))
        return 1 if failed else 0
    print(f"{song.title} at {tempo:g} BPM on kit {kit.name!r}: {summary['strokes']} strokes, "
          f"{summary['frames']} frames at {summary['fps']:g} fps")
    print(f"{'time s':>8} {'hitpoint':<16} {'limb':<4} {'vel':>3} {'err mm':>6} {'angle°':>6} "
          f"{'hand mm':>7} {'tip m/s':>7} {'joint°/s':>8} {'limits':>6} {'cross':>5} "
          f"{'hit mm':>6} reach  clean  deepest pair [posture rules breached]")
    for c in checks:
        ang = "-" if c.stick_angle_deg is None else f"{c.stick_angle_deg:.1f}"
        tip = "-" if c.tip_speed_mps is None else f"{c.tip_speed_mps:.1f}"
        joint = "-" if c.joint_speed_dps is None else f"{c.joint_speed_dps:.0f}"
        hit = f"{c.collision_mm:.1f}" if c.collision_mm > 0 else "-"
        pair = c.collision_pair or ""
        clean = "-" if c.clean is None else ("ok" if c.clean else "NO")
        rules = f" [{', '.join(c.rules)}]" if c.rules else ""
        print(f"{c.time:8.3f} {c.hitpoint:<16} {c.limb or '-':<4} {c.velocity:3d} "
              f"{_mm(c.tip_error_m, 2):>6} {ang:>6} {_mm(c.hand_height_m, 0):>7} {tip:>7} "
              f"{joint:>8} {c.limit_violations:6d} {c.crossings:5d} {hit:>6} "
              f"{'NO' if c.unreachable else 'ok':<5}  {clean:<5}  {pair}{rules}")
    s = summary
    lo, hi = s["min_stick_angle_deg"], s["max_stick_angle_deg"]
    angles = "-" if lo is None else f"{lo:.1f}..{hi:.1f}°"
    print()
    print(f"max error {s['max_tip_error_m'] * 1000:.2f} mm at the stick tips, "
          f"{s['max_toe_error_m'] * 1000:.2f} mm at the toes; stick angles {angles}")
    if s["min_tip_hand_height_m"] is not None:
        t, hid, limb = s["min_tip_hand_height_at"]
        print(f"hand above the surface at tip strokes: lowest {s['min_tip_hand_height_m'] * 1000:.0f} mm"
              f" ({limb} on {hid} at {t:.3f} s); {s['tip_strokes_hand_below']} not above it")
    if s["max_tip_speed_mps"] is not None:
        t, hid, limb = s["max_tip_speed_into"]
        print(f"fastest tip in the air: {s['max_tip_speed_mps']:.1f} m/s ({limb} into {hid} at "
              f"{t:.3f} s); fastest joint: {s['max_joint_speed_dps']:.0f}°/s "
              f"({s['max_joint_speed_joint']})")
    if s["min_thigh_clearance_mm"] is not None:
        print(f"thigh clearance from the kit: {s['min_thigh_clearance_mm']:.1f} mm "
              f"({s['min_thigh_clearance_pair']}; negative: through it)")
    if not seat.clear:
        print(seat.line())
    if s.get("max_torso_yaw_deg") is not None:
        print(f"torso: turned up to {s['max_torso_yaw_deg']:.1f}°, leant up to "
              f"{s['max_torso_lean_deg']:.1f}° more than seated")
    cols = s["collisions"]
    deep = [c for c in cols if c["max_mm"] > THRESHOLDS["collision_mm"]]
    print(f"collisions: deepest {s['max_penetration_mm']:.1f} mm; {len(deep)} pairs deeper than "
          f"{THRESHOLDS['collision_mm']:g} mm, {len(cols) - len(deep)} more touch (> 1 mm)")
    for c in cols[:12]:
        span = "" if c["first_over"] is None else (
            f", {c['frames_over_threshold']} frames over {THRESHOLDS['collision_mm']:g} mm "
            f"from {c['first_over']:.2f} to {c['last_over']:.2f} s")
        print(f"  {c['max_mm']:7.1f} mm  {c['pair']:<36} at {c['time']:.3f} s{span}")
    if len(cols) > 12:
        print(f"  ... {len(cols) - 12} more pairs (--json lists them all)")
    print(f"{s['limit_violations']} limit violations, {s['crossings']} crossings, "
          f"{s['unreachable']} unreachable")
    post = s.get("posture")
    if post:
        print(f"posture at {post['fps']:g} fps: {post['clean']} of {post['hand_strokes']} hand "
              f"strokes clean ({post['clean_share'] * 100:.1f} %); elbow more than "
              f"{post['bounds']['elbow_behind_m'] * 100:g} cm behind the trunk's plane in "
              + ", ".join(f"{limb} {v * 100:.1f} %" for limb, v in
                          post["elbow_behind_frame_share"].items()) + " of frames")
        for rule, w in post["worst"].items():
            print(f"  {rule:<19} {post['by_rule'][rule]:4d} strokes; worst {w['value']:g} "
                  f"({w['limb']} on {w['hitpoint']} at {w['time']:.3f} s)")
    if s["breaches"]:
        print("breaches: " + "; ".join(s["breaches"]))
    else:
        print("no breaches")
    return 1 if failed else 0
