"""Hand and foot assignment: which limb plays each stroke.

Two planners:

* ``thesis`` — the 2005 algorithm of SPEC §6, step by step, kept as the baseline.
* ``natural`` (the default) — looks ahead over the whole song: an exact dynamic programme
  over both hands' states (where each stick is and when it last struck), minimising a cost
  that encodes how drummers stick:

  - a hand cannot strike faster than it can (hard limit) and prefers not to (soft cost);
    time-keeping on a cymbal is comfortable one-handed at faster rates than a run on the
    drums, so the lead hand keeps time until it gets too fast, then the hands share it;
  - a hand cannot move its stick tip between drums faster than a maximum speed (hard) and
    prefers short moves (travel cost), so fills move around the kit in order;
  - drum priorities from the kit (-3 left .. +3 right) say which hand a drum prefers;
  - arms must not tangle: the right hand to the left of the left hand is fine only when
    one arm is clearly above the other (the right hand on the hi-hat over the left on the
    snare is the normal crossed position);
  - in runs, the lead hand takes the strong subdivisions (R on the beat, R L R L);
  - the lead hand itself comes from the kit (its priorities), so a mirrored kit for a
    left-handed player mirrors every choice.

Feet: a pedal goes to its foot; with a double pedal, fast runs on the kick split between
the feet while the left foot is not needed on the hi-hat.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from drumtutor.core.kit.catalog import STICK_KINDS
from drumtutor.core.kit.model import Kit
from drumtutor.core.song.model import PLANNERS
from drumtutor.core.timeline.strokes import Stroke

DEFAULT_PLANNER = "natural"
HANDS = ("RH", "LH")
OTHER = {"RH": "LH", "LH": "RH"}
CYMBAL_ROLES = ("hihat", "ride", "crash", "splash", "china")
INF = float("inf")


@dataclass(frozen=True)
class PlannerLimits:
    """Physical limits and comfort of a drummer's hands (seconds, metres, m/s)."""

    min_interval: float = 0.07  # fastest single-hand repeat (~14 strokes/s, a burst)
    # A double (two strokes of one hand on one drum, the second off the rebound: a ghost
    # note right after a backbeat) comes this close; not three in a row.
    min_double: float = 0.045
    w_double: float = 1.0
    comfort_cymbal: float = 0.15  # one-handed time-keeping is easy down to this
    comfort_drum: float = 0.30  # a run on drums alternates below this interval
    max_tip_speed: float = 6.0  # stick tip between drums
    comfort_tip_speed: float = 2.5
    rest_after: float = None  # idle this long (s) -> back at rest; default one bar

    # cost weights
    w_travel: float = 1.0
    w_fast: float = 6.0
    w_run: float = 12.0  # the same for two strokes in a row between drums: fills alternate
    w_speed: float = 0.4
    w_priority: float = 0.6
    run_priority: float = 0.5  # share of the priority cost inside a run on the drums
    w_tangle: float = 8.0
    w_passing: float = 0.6  # one arm passing the other in a run around the kit
    in_transit: float = 0.2  # s: a hand that struck this recently is on its way
    w_crossed: float = 0.05  # per instant: crossed over the other arm is normal, not free
    w_flat_cross: float = 0.6  # ... the lead arm over the other at nearly the same height
    w_lead: float = 0.8
    # The other hand taking a beat of the time the lead hand keeps on the hi-hat or ride
    # while the lead is free (a teacher's 8ths are all right-handed, or strictly
    # alternating when fast): costlier than a run's off-beat, cheaper than a rushed lead.
    w_time_beat: float = 2.0
    w_reach: float = 3.0
    w_unreachable: float = 1000.0
    cross_reach: float = 0.25  # reaching this far past the other shoulder costs nothing
    w_midline: float = 1.0  # per metre a hand reaches past the body's midline ...
    midline_free: float = 0.10  # ... beyond this
    # A stroke given another hand than the preferred plan's (the sticking planned at the
    # song's own tempo): above every comfort cost, below the hard limits, so a faster
    # tempo changes only what it makes unplayable.
    w_keep: float = 60.0


@dataclass(frozen=True)
class KitGeometry:
    """What the planner needs of the kit: where each hitpoint is and who prefers it."""

    positions: dict[str, np.ndarray]
    priority: dict[str, int]
    kind: dict[str, str]
    role: dict[str, str]
    part: dict[str, str]
    rest: dict[str, np.ndarray]  # stick tip at rest, per hand
    shoulder: dict[str, np.ndarray]
    lead: str  # "RH" or "LH"
    midline_x: float  # the drummer's midline (X of the throne)
    reach: dict[tuple[str, str], bool] | None = None  # (hand, hitpoint) -> reachable

    @classmethod
    def of(cls, kit: Kit) -> KitGeometry:
        m = kit.world_matrices()
        refs = kit.hitpoints()
        pos = {r.id: kit.hitpoint_world(r.id, m) for r in refs}
        tx, _, tz = kit.throne_position
        seat = kit.throne_height
        # Stick tips at rest (SPEC §7: elbows at the body, forearms level, sticks slightly up)
        # and shoulders of a seated adult; the body is never mirrored, only the kit.
        rest = {"RH": np.array([tx - 0.12, seat + 0.32, tz + 0.55]),
                "LH": np.array([tx + 0.12, seat + 0.32, tz + 0.55])}
        shoulder = {"RH": np.array([tx - 0.18, seat + 0.58, tz + 0.02]),
                    "LH": np.array([tx + 0.18, seat + 0.58, tz + 0.02])}
        # Handedness from the kit: time-keeping cymbals and the like lean to the lead hand.
        lean = sum(p.priority for p in kit.parts() if p.hitpoints)
        return cls(pos, {r.id: r.part.priority for r in refs},
                   {r.id: r.hitpoint.kind for r in refs}, {r.id: r.part.role for r in refs},
                   {r.id: r.part.id for r in refs}, rest, shoulder, "RH" if lean >= 0 else "LH",
                   float(tx))


def plan(kit: Kit, strokes: list[Stroke], planner: str = DEFAULT_PLANNER,
         bar_seconds: float = 2.0, limits: PlannerLimits | None = None,
         reach: dict[tuple[str, str], bool] | None = None,
         prefer: dict[int, str] | None = None) -> list[Stroke]:
    """The same strokes with ``limb`` set (RH, LH, RF, LF). ``reach[(hand, hitpoint)]``
    False marks a hitpoint that hand's arm cannot reach (from the drummer's IK); the
    natural planner never gives it that hand when the other can take it. ``prefer``
    (stroke index -> limb): a sticking to keep wherever it stays playable."""
    if planner not in PLANNERS:
        raise ValueError(f"unknown planner {planner!r} (choose from {', '.join(PLANNERS)})")
    geo = KitGeometry.of(kit)
    limits = limits or PlannerLimits()
    if limits.rest_after is None:
        limits = replace(limits, rest_after=bar_seconds)
    if reach:
        geo = replace(geo, reach=dict(reach))
    feet = _plan_feet(geo, strokes, limits, prefer)
    if planner == "thesis":  # counts steps, not seconds: the same at any tempo
        hands = _plan_thesis(geo, strokes, limits)
    else:
        hands = _natural(geo, strokes, limits, None, prefer)[0]
    limbs = {**feet, **hands}
    return [replace(s, limb=limbs.get(i)) for i, s in enumerate(strokes)]


# ---- instants ------------------------------------------------------------------------------


def _instants(strokes: list[Stroke], geo: KitGeometry, graces: bool = True
              ) -> list[tuple[int, float, list[int]]]:
    """Stick strokes grouped by instant: (tick, time, stroke indices). A grace note is an
    instant of its own (its main note's tick, an earlier time); ``graces=False`` leaves
    them out."""
    out: list[tuple[int, float, list[int]]] = []
    last = None
    for i, s in enumerate(strokes):
        if geo.kind.get(s.hitpoint) not in STICK_KINDS or (s.grace and not graces):
            continue
        if out and last == (s.tick, s.grace):
            out[-1][2].append(i)
        else:
            out.append((s.tick, s.time, [i]))
            last = (s.tick, s.grace)
    return out


def _set_hands(strokes: list[Stroke]) -> dict[int, str]:
    """The hands the user set (index -> hand): every planner keeps them."""
    return {i: s.set_hand for i, s in enumerate(strokes) if s.grace == 0 and s.set_hand in HANDS}


def _main_of_graces(strokes: list[Stroke]) -> dict[int, int]:
    """Grace stroke index -> the index of its main note."""
    mains = {(s.tick, s.hitpoint): i for i, s in enumerate(strokes) if s.grace == 0}
    return {i: mains[(s.tick, s.hitpoint)] for i, s in enumerate(strokes)
            if s.grace and (s.tick, s.hitpoint) in mains}


# ---- feet ----------------------------------------------------------------------------------


FOOT_OF_KIND = {"right-foot": "RF", "left-foot": "LF"}


def pedal_feet(geo: KitGeometry, role: str) -> set[str]:
    """The feet that have a pedal of ``role`` (kick, hihat) under them, by the pedals'
    hitpoint kinds: a mirrored kit's single kick pedal is the left foot's, not a double."""
    return {FOOT_OF_KIND[k] for h, k in geo.kind.items()
            if k in FOOT_OF_KIND and geo.role[h] == role}


def _plan_feet(geo: KitGeometry, strokes: list[Stroke], limits: PlannerLimits,
               prefer: dict[int, str] | None = None) -> dict[int, str]:
    out: dict[int, str] = {}
    # A double pedal: kick pedals under both feet.
    double = len(pedal_feet(geo, "kick")) == 2
    hihat_feet = pedal_feet(geo, "hihat")
    last_hihat = -INF
    last = {"RF": -INF, "LF": -INF}
    hihat_pedal_times = sorted(s.time for s in strokes
                               if geo.kind.get(s.hitpoint) in FOOT_OF_KIND
                               and geo.role.get(s.hitpoint) == "hihat")
    for i, s in enumerate(strokes):
        kind = geo.kind.get(s.hitpoint)
        if kind not in FOOT_OF_KIND:
            continue
        foot = FOOT_OF_KIND[kind]
        if geo.role.get(s.hitpoint) == "hihat":
            last_hihat = s.time
        elif double and geo.role.get(s.hitpoint) == "kick":
            other = "LF" if foot == "RF" else "RF"
            want = (prefer or {}).get(i)
            if want in last and s.time - last[want] >= limits.min_interval - 1e-9:
                foot = want  # the sticking planned at the song's tempo still works
            else:
                # The other foot takes a kick stroke when its own foot has only just
                # struck, if that foot is not busy on the hi-hat around this time.
                near_hihat = any(abs(t - s.time) < 0.25 for t in hihat_pedal_times) or (
                    s.time - last_hihat < 0.25)
                if (s.time - last[foot] < limits.comfort_drum and last[other] < last[foot]
                        and not (other in hihat_feet and near_hihat)):
                    foot = other
        last[foot] = s.time
        out[i] = foot
    return out


# ---- the thesis planner (SPEC §6) ------------------------------------------------------------


def _plan_thesis(geo: KitGeometry, strokes: list[Stroke], limits: PlannerLimits) -> dict[int, str]:
    out: dict[int, str] = {}
    last_hihat_hand: str | None = None
    last_step = {"RH": None, "LH": None}  # absolute 1/32 step of each hand's last stroke
    pinned = _set_hands(strokes)
    for tick, _time, idx in _instants(strokes, geo, graces=False):
        step_now = tick / 3.0

        def still(hand: str, now: float = step_now) -> float:
            ls = last_step[hand]
            return INF if ls is None else now - ls

        targets = [strokes[i].hitpoint for i in idx][:2]
        hit_r = hit_l = None
        if len(targets) == 1:
            hit1 = targets[0]
            pri1 = geo.priority[hit1]
            hit_r = hit1
            if geo.role[hit1] == "hihat":  # hands alternate on the hi-hat
                to_left = last_hihat_hand == "RH"
            elif -2 < pri1 < 2:  # neutral: by how long each hand rested
                to_left = still("RH") < 2
            elif pri1 < -1:
                to_left = still("LH") > 1
            else:  # pri1 > 1
                to_left = still("RH") < 2
            if to_left:
                hit_r, hit_l = None, hit1
        else:
            hit1, hit2 = targets
            pri1, pri2 = geo.priority[hit1], geo.priority[hit2]
            hit_r, hit_l = hit1, hit2
            p1, p2 = geo.positions[hit1], geo.positions[hit2]
            if pri1 < pri2 or pri1 == pri2 and p1[0] > p2[0]:
                hit_l, hit_r = hit1, hit2
            pl, pr = geo.positions[hit_l], geo.positions[hit_r]
            if pl[0] < pr[0] and pl[1] > pr[1]:  # hitL right of and above hitR
                hit_l, hit_r = hit_r, hit_l
        chosen = {}
        for i in idx:
            h = strokes[i].hitpoint
            hand = "RH" if h == hit_r else ("LH" if h == hit_l else None)
            if hand is not None:
                chosen[i] = hand
        # A hand the user set wins; the other stroke of the instant takes the other hand.
        for i, hand in pinned.items():
            if i in idx:
                for j in list(chosen):
                    if j != i and chosen[j] == hand and j not in pinned:
                        chosen[j] = OTHER[hand]
                chosen[i] = hand
        for i, hand in chosen.items():
            out[i] = hand
            last_step[hand] = step_now
            if geo.role[strokes[i].hitpoint] == "hihat":
                last_hihat_hand = hand
    # A grace note is played by the hand its main note leaves free.
    for g, m in _main_of_graces(strokes).items():
        if m in out:
            out[g] = OTHER[out[m]]
    return out


# ---- the natural planner -------------------------------------------------------------------


@dataclass(frozen=True)
class HandState:
    hit: str | None  # hitpoint the stick tip is at (None: at rest)
    time: float  # when it last struck (-inf: never)
    double: bool = False  # that stroke was the second of a double (no third so soon)


def is_double(geo: KitGeometry, lim: PlannerLimits, prev_hit: str | None, prev_double: bool,
              hid: str, dt: float) -> bool:
    """A stroke closer than a hand's single-stroke limit that is still playable: the
    second stroke of a double on the same drum, off the rebound of the first."""
    return (prev_hit is not None and not prev_double and lim.min_double - 1e-9 <= dt
            < lim.min_interval - 1e-9 and geo.part[prev_hit] == geo.part[hid])


def _subdivision_strong(ticks: list[int], k: int,
                        beats: list[tuple[int, int]] | None = None) -> bool | None:
    """Is the instant at ``ticks[k]`` (the ticks of the grid's notes, graces left out) on
    the strong half of its local subdivision (R of R L R L)? None when the spacing is not a
    grid of whole steps (triplets) or not a run. ``beats[k]``: (first tick, length) of the
    beat it falls in, from its block's meter (the timeline's); a run finer than the beat
    counts from the beat's start, so each beat of 6/8 or of 7/8's 2+2+3 starts strong; a
    coarser one (or a stroke of unknown beat) counts from the song's first tick."""
    tick = ticks[k]
    gaps = []
    if k > 0:
        gaps.append(tick - ticks[k - 1])
    if k + 1 < len(ticks):
        gaps.append(ticks[k + 1] - tick)
    if not gaps:
        return None
    g = min(gaps)
    if g % 3 or g == 0:
        return None
    if beats is not None and beats[k][1] > 0:
        b0, blen = beats[k]
        return ((tick - b0) // g) % 2 == 0 if g < blen else (tick // g) % 2 == 0
    return (tick // g) % 2 == 0


def natural_cost(kit: Kit, strokes: list[Stroke], bar_seconds: float = 2.0,
                 limits: PlannerLimits | None = None) -> float:
    """The natural planner's cost of the sticking the strokes already carry (their
    ``limb``s): lower is better; comparable between stickings of the same strokes."""
    lim = limits or PlannerLimits()
    if lim.rest_after is None:
        lim = replace(lim, rest_after=bar_seconds)
    force = {i: s.limb for i, s in enumerate(strokes) if s.limb in HANDS}
    return _natural(KitGeometry.of(kit), strokes, lim, force)[1]


def _natural(geo: KitGeometry, strokes: list[Stroke], lim: PlannerLimits,
             force: dict[int, str] | None, prefer: dict[int, str] | None = None
             ) -> tuple[dict[int, str], float]:
    """The cheapest assignment; ``force`` (stroke index -> hand) pins some strokes (which
    ``natural_cost`` uses to price a given sticking), ``prefer`` makes others cost
    ``w_keep`` each where they leave it."""
    inst = _instants(strokes, geo)
    if not inst:
        return {}, 0.0
    lead = geo.lead
    other = {"RH": "LH", "LH": "RH"}

    def position(hs: HandState, hand: str, now: float) -> np.ndarray:
        if hs.hit is None or now - hs.time > lim.rest_after:
            return geo.rest[hand]
        return geo.positions[hs.hit]

    def stroke_cost(hand: str, hs: HandState, hid: str, now: float, is_cymbal_time: bool,
                    in_run: bool = False, tied: bool = False):
        """Cost for ``hand`` to strike ``hid`` at ``now`` coming from ``hs``; whether it
        is physically impossible; whether it is the second stroke of a double. ``tied``:
        the second grace note of a drag, a buzz off the first (no interval limits)."""
        cost = 0.0
        bad = False
        dt = now - hs.time
        p0 = position(hs, hand, now)
        p1 = geo.positions[hid]
        d = float(np.linalg.norm(p1 - p0))
        cost += lim.w_travel * d
        double = False
        if dt < INF and not tied:
            if dt < lim.min_interval - 1e-9:
                double = is_double(geo, lim, hs.hit, hs.double, hid, dt)
                bad = not double
            # Runs on the drums want alternation earlier than time-keeping on a cymbal,
            # or than a hand going between a cymbal and a drum.
            on_drums = not is_cymbal_time and hs.hit is not None and not _time_keeping(
                geo, hs.hit)
            comfort = lim.comfort_drum if on_drums else lim.comfort_cymbal
            if double:
                cost += lim.w_double
            elif dt < comfort:  # grows to w_fast (w_run on the drums) at the hand's limit
                u = (comfort - dt) / (comfort - lim.min_interval)
                cost += (lim.w_run if on_drums else lim.w_fast) * u * u
            if d > 1e-6 and dt > 0:
                v = d / dt
                if v > lim.max_tip_speed:
                    bad = True
                elif v > lim.comfort_tip_speed:
                    cost += lim.w_speed * (v - lim.comfort_tip_speed) ** 2
        if geo.reach is not None and not geo.reach.get((hand, hid), True):
            bad = True
        pri = geo.priority[hid]
        if (pri > 0 and hand == "LH") or (pri < 0 and hand == "RH"):
            # Inside a fill the hands alternate whatever the drum prefers.
            cost += lim.w_priority * abs(pri) * (lim.run_priority if in_run else 1.0)
        # Reaching across the body beyond the other shoulder.
        # (the hi-hat just past the other shoulder is the normal crossed position)
        side = 1.0 if hand == "RH" else -1.0  # RH reaching to +X is across the body
        across = side * (p1[0] - geo.shoulder[other[hand]][0]) - lim.cross_reach
        if across > 0:
            cost += lim.w_reach * across
        # Any stroke across the body's midline takes the arm in front of the other one.
        midline = side * (p1[0] - geo.midline_x) - lim.midline_free
        if midline > 0:
            cost += lim.w_midline * midline
        if bad:
            cost += lim.w_unreachable
        return cost, bad, double

    def crossing_cost(rs: HandState, ls: HandState, now: float) -> float:
        """Arms tangle only between two sticks in play; a hand at rest is out of the way."""
        if _at_rest(rs, now, lim) or _at_rest(ls, now, lim):
            return 0.0
        pr, pl = geo.positions[rs.hit], geo.positions[ls.hit]
        if pr[0] <= pl[0] + 0.05:  # right hand to the right of the left: open
            return 0.0
        if abs(pr[1] - pl[1]) >= 0.12:  # one arm clearly over the other
            return lim.w_crossed
        cost = lim.w_tangle
        # The lead hand keeping time over the other on a drum, as on a hi-hat set low:
        # the drummer keeps the lead hand crossed over the other and lifts it (its stick
        # comes down onto the cymbal from above), so it is the normal crossed position.
        # Only an instant where both sticks come down together (the backbeat under the
        # hat) is cramped: charging the cramp at every instant of a groove made swapping
        # the hands' roles on each backbeat cheaper than staying crossed.
        over = (pr[1] - pl[1]) * (1.0 if lead == "RH" else -1.0)
        lead_hit, other_hit = (rs.hit, ls.hit) if lead == "RH" else (ls.hit, rs.hit)
        if over > -0.02 and geo.role[lead_hit] in ("hihat", "ride") and geo.role[
                other_hit] not in CYMBAL_ROLES:
            cost = lim.w_crossed
            if rs.time == now and ls.time == now:
                cost += lim.w_flat_cross * (0.12 - over) / 0.12
        # The other hand struck a moment ago and is already on its way (a run moving
        # around the kit): the arms pass, they do not stay tangled.
        idle = ls if rs.time >= ls.time else rs
        if now - idle.time < lim.in_transit and idle.time < now:
            cost = min(cost, lim.w_passing)
        return cost

    # Grace notes: the first grace of a note (the earliest) by either hand, the next ones
    # by the same hand, the main note by the other.
    grace_of = _main_of_graces(strokes)
    grace_time = {(m, strokes[g].grace): strokes[g].time for g, m in grace_of.items()}
    first_grace = {m: t for (m, n), t in grace_time.items() if n == 1}  # main -> its grace
    earlier_grace = {g: grace_time[(m, strokes[g].grace + 1)] for g, m in grace_of.items()
                     if (m, strokes[g].grace + 1) in grace_time}  # a drag's second grace
    pins = {**_set_hands(strokes), **(force or {})}
    main_ticks = [t for t, _, idx in inst if strokes[idx[0]].grace == 0]
    main_beats = [(getattr(strokes[idx[0]], "beat_tick", 0),
                   getattr(strokes[idx[0]], "beat_ticks", 0))
                  for _, _, idx in inst if strokes[idx[0]].grace == 0]
    main_times = [strokes[idx[0]].time for _, _, idx in inst if strokes[idx[0]].grace == 0]

    def admissible(opt: dict, idx: list[int], rs: HandState, ls: HandState) -> bool:
        """The grace rules on one state: the main note not by the hand that just played
        its grace, a drag's second grace by the hand of its first."""
        for hand, hid in opt.items():
            hs = rs if hand == "RH" else ls
            for i in idx:
                if strokes[i].hitpoint != hid:
                    continue
                if i in first_grace and hs.hit == hid and hs.time == first_grace[i]:
                    return False
                if i in earlier_grace and not (hs.hit == hid and hs.time == earlier_grace[i]):
                    return False
        return True

    # DP over instants. State: (RH state, LH state) -> (cost, back-pointer).
    start = (HandState(None, -INF), HandState(None, -INF))
    layers: list[dict] = []
    frontier = {start: (0.0, None, None)}
    beam = 600
    m = -1  # index among the grid's instants (graces left out)
    for tick, now, idx in inst:
        grace = strokes[idx[0]].grace > 0
        if not grace:
            m += 1
        hids = [strokes[i].hitpoint for i in idx][:2]
        strong = None if grace else _subdivision_strong(main_ticks, m, main_beats)
        gap = INF
        if not grace:
            if m > 0:
                gap = now - main_times[m - 1]
            if m + 1 < len(main_times):
                gap = min(gap, main_times[m + 1] - now)
        if len(hids) == 1:
            options = [{"RH": hids[0]}, {"LH": hids[0]}]
        else:
            options = [{"RH": hids[0], "LH": hids[1]}, {"RH": hids[1], "LH": hids[0]}]
        pinned = {strokes[i].hitpoint: pins[i] for i in idx if i in pins}
        if pinned:
            options = [o for o in options
                       if all(o.get(hand) == h for h, hand in pinned.items())] or options
        tied = {strokes[i].hitpoint for i in idx if i in earlier_grace}
        keep = {}
        if prefer:
            keep = {strokes[i].hitpoint: prefer[i] for i in idx if prefer.get(i) in HANDS}
        nxt: dict = {}
        for strict in (True, False):  # the grace rules, unless no state can keep them
            for state, (c0, _, _) in frontier.items():
                rs, ls = state
                for opt in options:
                    if strict and not admissible(opt, idx, rs, ls):
                        continue
                    c = c0
                    new = {"RH": rs, "LH": ls}
                    for hand, hid in opt.items():
                        hs = rs if hand == "RH" else ls
                        cym = _time_keeping(geo, hid)
                        sc, _, dbl = stroke_cost(hand, hs, hid, now, cym,
                                                 not cym and gap < lim.comfort_drum,
                                                 hid in tied)
                        c += sc
                        if hid in keep and keep[hid] != hand:
                            c += lim.w_keep
                        new[hand] = HandState(hid, now, dbl)
                        # In a run (strokes too close for one hand's comfort) the lead
                        # hand takes the strong subdivision.
                        in_run = len(opt) == 1 and strong is not None and gap < (
                            lim.comfort_cymbal if cym else lim.comfort_drum)
                        if in_run and strong and hand != lead:  # the other hand on the beat
                            c += lim.w_lead
                        if len(opt) == 1 and hand != lead and not grace \
                                and _keeps_time(geo, hid) \
                                and max(strokes[i].accent for i in idx) > 0:
                            c += lim.w_time_beat
                    c += crossing_cost(new["RH"], new["LH"], now)
                    key = _state_key(new["RH"], new["LH"], now, lim)
                    if key not in nxt or c < nxt[key][0]:
                        nxt[key] = (c, state, opt)
            if nxt:
                break
        if len(nxt) > beam:
            nxt = dict(sorted(nxt.items(), key=lambda kv: kv[1][0])[:beam])
        layers.append(nxt)
        frontier = nxt
    # Back-track the cheapest path.
    state = min(frontier, key=lambda s: frontier[s][0])
    total = frontier[state][0]
    out: dict[int, str] = {}
    for k in range(len(inst) - 1, -1, -1):
        _, prev, opt = layers[k][state]
        idx = inst[k][2]
        for hand, hid in opt.items():
            for i in idx:
                if strokes[i].hitpoint == hid:
                    out[i] = hand
        state = prev
    return out, total


def _time_keeping(geo: KitGeometry, hid: str) -> bool:
    """A tip stroke on a hi-hat or ride: where one hand keeps time."""
    return geo.role[hid] in ("hihat", "ride") and geo.kind[hid] == "tip"


def _keeps_time(geo: KitGeometry, hid: str) -> bool:
    """Any stick stroke on a hi-hat or ride (tip on the bow, shoulder on the edge, the
    bell): the strokes a groove keeps time with, which the lead hand plays on the beat."""
    return geo.role[hid] in ("hihat", "ride") and geo.kind[hid] in STICK_KINDS


def _at_rest(hs: HandState, now: float, lim: PlannerLimits) -> bool:
    return hs.hit is None or now - hs.time > lim.rest_after


def _state_key(rs: HandState, ls: HandState, now: float, lim: PlannerLimits):
    """States that cost the same from here on are merged: a hand idle past the rest time
    is simply at rest."""

    def norm(hs: HandState) -> HandState:
        if _at_rest(hs, now, lim):
            return HandState(None, -INF)
        return hs

    return (norm(rs), norm(ls))


def unreachable_strokes(kit: Kit, strokes: list[Stroke],
                        limits: PlannerLimits | None = None) -> list[int]:
    """Indices of hand strokes whose hand cannot get there in time (too soon after its
    previous stroke, or too far to travel at the maximum tip speed)."""
    lim = limits or PlannerLimits()
    geo = KitGeometry.of(kit)
    last: dict[str, tuple[float, str, bool, Stroke]] = {}
    bad = []
    for i, s in enumerate(strokes):
        if s.limb not in HANDS:
            continue
        double = False
        if s.limb in last:
            t0, h0, d0, s0 = last[s.limb]
            dt = s.time - t0
            d = float(np.linalg.norm(geo.positions[s.hitpoint] - geo.positions[h0]))
            double = is_double(geo, lim, h0, d0, s.hitpoint, dt)
            # A drag's two grace notes are one motion (a buzz off the first).
            tied = (s.grace and s0.grace == s.grace + 1 and s0.tick == s.tick
                    and s0.hitpoint == s.hitpoint)
            if not tied and ((dt < lim.min_interval - 1e-9 and not double) or (
                    dt > 0 and d / dt > lim.max_tip_speed)):
                bad.append(i)
        last[s.limb] = (s.time, s.hitpoint, double, s)
    return bad

