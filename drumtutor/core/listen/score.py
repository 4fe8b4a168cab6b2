"""A take graded against the written part: each hit matched to the note it played.

**Matching.** Hits and notes are matched per hitpoint (after ``translate``: a take on
another kit is matched by role, see ``padmap.translation``), one to one, in time order
(two hits never cross over two notes), within ``window`` seconds. Among all such matchings
the one with the most matched main notes wins, then the most matched grace notes (a
flam's grace never takes the hit its main note needs), then the smallest total |error|:
found exactly by dynamic programming, not by each hit taking its nearest note (a late hit
would steal the next note's, and both notes would score badly). The problem splits where
notes and hits are more than a window apart; a run with no such gap that would need more
than ``MAX_CELLS`` cells is cut at its widest gap (near-optimal there, said in ``notes``).

**Figures.** Per note: error in ms (negative early), the velocity played against the
written one; per hand (the stroke's limb: the planner's sticking when the caller passes
planned strokes, the foot by the hitpoint's kind, else "?"), per hitpoint and overall:
notes, matched, missed, extra, mean and median error, consistency as the standard
deviation and the median absolute deviation of the errors, and the share of notes played
within ``ON_TIME`` (25 ms).
"""
from __future__ import annotations

import math
import statistics
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np

from drumtutor.core.timeline.strokes import Stroke

DEFAULT_WINDOW = 0.100  # s either side
ON_TIME = 0.025  # s: "on time" within this; the tempo trainer's usual threshold
MAX_CELLS = 4_000_000  # per matched run (8 bytes each: 32 MB)
FOOT_LIMBS = {"right-foot": "RF", "left-foot": "LF"}
HANDS_ORDER = ("RH", "LH", "RF", "LF", "?")


@dataclass(frozen=True)
class Hit:
    time: float  # seconds on the song's clock (0: the song's first beat)
    hitpoint: str
    velocity: int
    pitch: int = -1  # the note the pad sent (-1: not from MIDI)


@dataclass(frozen=True)
class Graded:
    note: Stroke
    hit: Hit | None

    @property
    def error(self) -> float | None:
        return None if self.hit is None else self.hit.time - self.note.time

    @property
    def verdict(self) -> str:
        e = self.error
        if e is None:
            return "missed"
        return "on time" if abs(e) <= ON_TIME else ("early" if e < 0 else "late")


def limb_of(s: Stroke) -> str:
    return s.limb or FOOT_LIMBS.get(s.kind) or "?"


@dataclass
class Stats:
    notes: int = 0
    matched: int = 0
    extra: int = 0
    errors_ms: list[float] = field(default_factory=list)
    velocity_diffs: list[int] = field(default_factory=list)

    @property
    def missed(self) -> int:
        return self.notes - self.matched

    def to_json(self) -> dict:
        e = self.errors_ms
        med = statistics.median(e) if e else None
        within = sum(1 for x in e if abs(x) <= ON_TIME * 1000 + 1e-9)
        return {
            "notes": self.notes, "matched": self.matched, "missed": self.missed,
            "extra": self.extra,
            "mean_ms": _r(statistics.fmean(e)) if e else None,
            "median_ms": _r(med),
            "sd_ms": _r(statistics.pstdev(e)) if e else None,
            "mad_ms": _r(statistics.median(abs(x - med) for x in e)) if e else None,
            "within_25ms": _r(within / self.notes, 4) if self.notes else None,
            "velocity_diff_mean": _r(statistics.fmean(self.velocity_diffs))
            if self.velocity_diffs else None,
        }


def _r(x, digits: int = 3):
    return None if x is None else round(float(x), digits)


@dataclass
class Result:
    graded: list[Graded]
    extra: list[Hit]
    window: float
    notes: list[str] = field(default_factory=list)

    def _stats(self, key) -> dict[str, Stats]:
        out: dict[str, Stats] = {}
        for g in self.graded:
            st = out.setdefault(key(g.note, None), Stats())
            st.notes += 1
            if g.hit is not None:
                st.matched += 1
                st.errors_ms.append(g.error * 1000.0)
                st.velocity_diffs.append(g.hit.velocity - g.note.velocity)
        for h in self.extra:
            out.setdefault(key(None, h), Stats()).extra += 1
        return out

    def overall(self) -> Stats:
        return self._stats(lambda s, h: "all").get("all", Stats())

    def by_hand(self) -> dict[str, Stats]:
        # An extra hit has no written note, so no hand: it is counted under "?".
        st = self._stats(lambda s, h: limb_of(s) if s is not None else "?")
        return {k: st[k] for k in HANDS_ORDER if k in st}

    def by_hitpoint(self) -> dict[str, Stats]:
        st = self._stats(lambda s, h: s.hitpoint if s is not None else h.hitpoint)
        return dict(sorted(st.items()))

    def to_json(self) -> dict:
        return {
            "window_ms": _r(self.window * 1000),
            "summary": self.overall().to_json(),
            "hands": {k: v.to_json() for k, v in self.by_hand().items()},
            "hitpoints": {k: v.to_json() for k, v in self.by_hitpoint().items()},
            "notes": [_note_json(g) for g in self.graded],
            "extra": [{"time": _r(h.time, 6), "hitpoint": h.hitpoint, "velocity": h.velocity,
                       "pitch": h.pitch} for h in self.extra],
            "remarks": list(self.notes),
        }


def _note_json(g: Graded) -> dict:
    s, h = g.note, g.hit
    return {"time": _r(s.time, 6), "hitpoint": s.hitpoint, "hand": limb_of(s),
            "velocity": s.velocity, "block": s.block + 1, "step": s.step, "grace": s.grace,
            "verdict": g.verdict,
            "hit_time": None if h is None else _r(h.time, 6),
            "hit_hitpoint": None if h is None else h.hitpoint,
            "error_ms": None if h is None else _r(g.error * 1000),
            "hit_velocity": None if h is None else h.velocity,
            "velocity_diff": None if h is None else h.velocity - s.velocity}


def score(strokes: Sequence[Stroke], hits: Iterable[Hit], window: float = DEFAULT_WINDOW,
          translate: dict[str, str] | None = None) -> Result:
    """Grades ``hits`` against ``strokes``. ``translate``: the song kit's hitpoint -> the
    hitpoint a hit on the played kit has for it (None: the same kit, ids compared)."""
    if not window > 0 or not math.isfinite(window):
        raise ValueError(f"the window must be a positive number of seconds, not {window!r}")
    hits = list(hits)
    remarks: list[str] = []
    by_key_notes: dict[str, list[int]] = {}
    unplayable = 0
    for i, s in enumerate(strokes):
        key = s.hitpoint if translate is None else translate.get(s.hitpoint)
        if key is None:
            unplayable += 1
            continue
        by_key_notes.setdefault(key, []).append(i)
    if unplayable:
        remarks.append(f"{unplayable} note(s) have nothing to be played on in the take's kit: "
                       "counted as missed")
    by_key_hits: dict[str, list[int]] = {}
    for j, h in enumerate(hits):
        by_key_hits.setdefault(h.hitpoint, []).append(j)
    match: dict[int, int] = {}
    for key in sorted(set(by_key_notes) | set(by_key_hits)):
        ni = sorted(by_key_notes.get(key, []), key=lambda i: strokes[i].time)
        hj = sorted(by_key_hits.get(key, []), key=lambda j: hits[j].time)
        e = np.array([strokes[i].time for i in ni], dtype=np.float64)
        h = np.array([hits[j].time for j in hj], dtype=np.float64)
        grace = np.array([strokes[i].grace > 0 for i in ni], dtype=bool)
        for a, b in _match_sorted(e, h, window, remarks, grace):
            match[ni[a]] = hj[b]
    graded = [Graded(s, hits[match[i]] if i in match else None) for i, s in enumerate(strokes)]
    used = set(match.values())
    extra = sorted((h for j, h in enumerate(hits) if j not in used), key=lambda h: h.time)
    return Result(graded, extra, window, remarks)


def _match_sorted(e: np.ndarray, h: np.ndarray, window: float, remarks: list[str],
                  grace: np.ndarray | None = None) -> list[tuple[int, int]]:
    """Pairs (note index, hit index) of the best one-to-one, order-keeping matching of the
    sorted times ``e`` and ``h`` within ``window`` (``grace``: which notes are grace notes,
    matched only where no main note is left without a hit for it)."""
    if grace is None:
        grace = np.zeros(len(e), dtype=bool)
    out: list[tuple[int, int]] = []
    for (n0, n1), (h0, h1) in _runs(e, h, window):
        for (a0, a1), (b0, b1) in _split(e, h, n0, n1, h0, h1, remarks):
            out.extend((a0 + a, b0 + b)
                       for a, b in _dp(e[a0:a1], h[b0:b1], window, grace[a0:a1]))
    return out


def _runs(e: np.ndarray, h: np.ndarray, window: float):
    """Index ranges of notes and hits with no gap wider than ``window`` inside: no pair
    across two runs can be within the window of each other."""
    ev = sorted([(t, 0, i) for i, t in enumerate(e)] + [(t, 1, j) for j, t in enumerate(h)])
    run: list = []
    last = None
    for item in ev:
        if last is not None and item[0] - last > window:
            yield _ranges(run)
            run = []
        run.append(item)
        last = item[0]
    if run:
        yield _ranges(run)


def _ranges(run) -> tuple[tuple[int, int], tuple[int, int]]:
    ns = [i for _, k, i in run if k == 0]
    hs = [i for _, k, i in run if k == 1]
    return ((ns[0], ns[-1] + 1) if ns else (0, 0)), ((hs[0], hs[-1] + 1) if hs else (0, 0))


def _split(e, h, n0, n1, h0, h1, remarks):
    """The run, cut at its widest gaps until each piece's table fits ``MAX_CELLS``."""
    if (n1 - n0 + 1) * (h1 - h0 + 1) <= MAX_CELLS or n1 - n0 < 2 or h1 - h0 < 2:
        return [((n0, n1), (h0, h1))]
    # the widest gap between consecutive notes in the middle half of the run: each piece
    # keeps at least a quarter, so the cuts nest only log(n) deep
    gaps = np.diff(e[n0:n1])
    lo = len(gaps) // 4
    hi = max(lo + 1, (3 * len(gaps) + 3) // 4)
    k = n0 + 1 + lo + int(np.argmax(gaps[lo:hi]))
    cut = (e[k - 1] + e[k]) / 2
    hk = h0 + int(np.searchsorted(h[h0:h1], cut))
    if not remarks or not remarks[-1].startswith("a dense run"):
        remarks.append("a dense run of notes was matched in pieces (near-optimal there)")
    return (_split(e, h, n0, k, h0, hk, remarks) + _split(e, h, k, n1, hk, h1, remarks))


def _dp(e: np.ndarray, h: np.ndarray, window: float, grace: np.ndarray
        ) -> list[tuple[int, int]]:
    n, m = len(e), len(h)
    if n == 0 or m == 0:
        return []
    # One more match must outweigh any saving in total error: each match is worth BIG
    # less its |error|, and BIG exceeds the largest possible sum of errors. A main note's
    # match is worth more than all grace notes' together: a flam's grace never takes the
    # hit its main note needs (a drummer's flam played as one stroke is a missed grace).
    big = (min(n, m) + 1) * window * 2 + 1.0
    main = big * (n + 1)
    v = np.zeros((n + 1, m + 1), dtype=np.float64)
    for i in range(n):
        err = np.abs(h - e[i])
        w = np.where(err <= window + 1e-12, (big if grace[i] else main) - err, -np.inf)
        cand = np.empty(m + 1)
        cand[0] = v[i, 0]
        cand[1:] = np.maximum(v[i, 1:], v[i, :-1] + w)
        v[i + 1] = np.maximum.accumulate(cand)  # skipping hits keeps the best so far
    pairs = []
    i, j = n, m
    while i > 0 and j > 0:
        if v[i, j] == v[i, j - 1]:
            j -= 1  # hit j-1 is extra
        elif v[i, j] == v[i - 1, j]:
            i -= 1  # note i-1 missed
        else:
            pairs.append((i - 1, j - 1))
            i, j = i - 1, j - 1
    pairs.reverse()
    return pairs


# ---- text ----------------------------------------------------------------------------------

BARS = " ▁▂▃▄▅▆▇█"
ASCII_BARS = " .:-=+*#@"


def histogram_lines(result: Result, bin_ms: float = 5.0, ascii_only: bool = False,
                    by: str = "hand") -> list[str]:
    """A timing histogram per hand (or per hitpoint): one row each, early on the left,
    each column ``bin_ms`` wide, its height the share of that row's most crowded column."""
    w_ms = result.window * 1000.0
    nbins = max(1, math.ceil(2 * w_ms / bin_ms))
    bars = ASCII_BARS if ascii_only else BARS
    groups = result.by_hand() if by == "hand" else result.by_hitpoint()
    label_w = max([len(k) for k in groups] + [4])
    axis = f"{'':<{label_w}}  -{w_ms:g} ms" 
    axis = axis + " " * max(1, label_w + 2 + nbins - len(axis) - len(f"+{w_ms:g} ms")) \
        + f"+{w_ms:g} ms"
    lines = [axis]
    mid = nbins // 2
    for k, st in groups.items():
        counts = [0] * nbins
        for x in st.errors_ms:
            # (a hair over, so an error exactly on a bin's edge lands in one bin)
            b = math.floor((x + w_ms) / bin_ms + 1e-6)
            counts[min(max(b, 0), nbins - 1)] += 1
        top = max(counts) or 1
        row = "".join(bars[math.ceil(c * (len(bars) - 1) / top)] if c else
                      ("|" if i == mid else bars[0]) for i, c in enumerate(counts))
        lines.append(f"{k:<{label_w}}  {row}  n={len(st.errors_ms)}")
    return lines


def summary_line(st: Stats) -> str:
    j = st.to_json()
    if not st.notes:
        return f"no notes to play; {st.extra} extra hit(s)"
    parts = [f"{st.matched}/{st.notes} notes played", f"{st.missed} missed",
             f"{st.extra} extra"]
    if st.errors_ms:
        parts.append(f"{j['within_25ms'] * 100:.0f}% within ±25 ms")
        parts.append(f"mean {j['mean_ms']:+.1f} ms")
        parts.append(f"spread (SD) {j['sd_ms']:.1f} ms, MAD {j['mad_ms']:.1f} ms")
    return ", ".join(parts)
