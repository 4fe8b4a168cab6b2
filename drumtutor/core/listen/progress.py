"""Progress: the saved take scores, day by day (the day of the take, in local time).

Per day: how many takes, the best and the mean accuracy (share of notes played within
±25 ms, ``score.ON_TIME``) and the fastest tempo played. ``plot_lines`` draws them as a
few rows of bars; without ``unicode`` the same rows with ``#`` (a pipe, a log).
"""
from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime
from pathlib import Path


@dataclass
class Day:
    day: str  # YYYY-MM-DD
    takes: int
    best: float  # 0..1
    mean: float
    tempo: float  # fastest played that day
    songs: set[str]


def by_day(scores: list[tuple[Path, dict]], song: Path | None = None) -> list[Day]:
    """The days of the scores (of ``song`` only when given, by its resolved path)."""
    want = str(song.resolve()) if song is not None else None
    days: dict[str, list[dict]] = {}
    for _, doc in scores:
        if want is not None and doc.get("song") != want:
            continue
        acc = (doc.get("score") or {}).get("summary", {}).get("within_25ms")
        when = doc.get("recorded")
        if not isinstance(acc, (int, float)) or not isinstance(when, str):
            continue
        try:
            day = datetime.fromisoformat(when).astimezone().date().isoformat()
        except ValueError:
            continue
        days.setdefault(day, []).append(doc)
    out = []
    for day in sorted(days):
        docs = days[day]
        accs = [float(d["score"]["summary"]["within_25ms"]) for d in docs]
        tempos = [float(d.get("tempo") or 0) for d in docs]
        out.append(Day(day, len(docs), max(accs), sum(accs) / len(accs), max(tempos),
                       {str(d.get("title", "")) for d in docs}))
    return out


EIGHTHS = " ▏▎▍▌▋▊▉█"


def _bar(frac: float, width: int, unicode: bool) -> str:
    frac = min(max(frac, 0.0), 1.0)
    if not unicode:
        return "#" * round(frac * width)
    units = round(frac * width * 8)
    full, part = divmod(units, 8)
    return "█" * full + (EIGHTHS[part] if part else "")


def plot_lines(days: list[Day], width: int = 30, unicode: bool = True) -> list[str]:
    """One row a day: the day's best accuracy as a bar, its figures beside it, and the
    fastest tempo as a second, thinner bar scaled to the fastest of all days."""
    if not days:
        return []
    top_tempo = max(d.tempo for d in days) or 1.0
    lines = [f"{'day':<10}  {'accuracy (best take, within ±25 ms)':<{width + 6}}  tempo"]
    for d in days:
        acc = _bar(d.best, width, unicode)
        tmp = _bar(d.tempo / top_tempo, width // 2, unicode)
        lines.append(f"{d.day:<10}  {acc:<{width}} {d.best * 100:4.0f}%  "
                     f"{tmp:<{width // 2}} {d.tempo:g} BPM  "
                     f"({d.takes} take{'s' if d.takes != 1 else ''}, "
                     f"mean {d.mean * 100:.0f}%)")
    return lines
