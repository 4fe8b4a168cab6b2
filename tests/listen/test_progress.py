"""Progress: saved take scores, day by day, drawn as bars."""
from __future__ import annotations

import time
from pathlib import Path

from drumtutor.core.listen.progress import by_day, plot_lines


def doc(song: str, when: str, acc: float, tempo: float) -> tuple[Path, dict]:
    return Path(f"/x/{when}.json"), {"song": song, "title": Path(song).stem,
                                     "recorded": when, "tempo": tempo,
                                     "score": {"summary": {"within_25ms": acc}}}


def test_days_best_mean_and_fastest_tempo(monkeypatch):
    # A take's day is its local day: fixed here so the test reads the same everywhere.
    monkeypatch.setenv("TZ", "UTC")
    time.tzset()
    a, b = str(Path("/songs/a.toml").resolve()), str(Path("/songs/b.toml").resolve())
    scores = [doc(a, "2026-12-20T10:00:00+00:00", 0.5, 80),
              doc(a, "2026-12-20T18:00:00+00:00", 0.7, 90),
              doc(b, "2026-12-20T19:00:00+00:00", 0.9, 120),
              doc(a, "2026-12-22T09:00:00+00:00", 0.875, 100),
              (Path("/x/bad.json"), {"song": a, "recorded": "yesterday",
                                     "score": {"summary": {"within_25ms": 1.0}}})]
    days = by_day(scores, Path("/songs/a.toml"))
    assert [(d.day, d.takes, d.best, d.tempo) for d in days] == [
        ("2026-12-20", 2, 0.7, 90.0), ("2026-12-22", 1, 0.875, 100.0)]
    assert abs(days[0].mean - 0.6) < 1e-12
    assert len(by_day(scores)) == 2 and by_day(scores)[0].takes == 3
    lines = plot_lines(days, width=8)
    assert lines[1].startswith("2026-12-20  ") and " 70%  " in lines[1]
    assert "90 BPM  (2 takes, mean 60%)" in lines[1]
    # 0.875 of 8 cells: 7 full cells; 100 BPM is the fastest: a full tempo bar
    assert lines[2].split()[1] == "█" * 7 and "████ 100 BPM" in lines[2]
    plain = plot_lines(days, width=8, unicode=False)
    assert plain[2].split()[1] == "#" * 7 and all(ord(c) < 128 for c in "".join(plain[1:]))


def teardown_module():
    time.tzset()  # back to the process's own zone (monkeypatch restored TZ)
