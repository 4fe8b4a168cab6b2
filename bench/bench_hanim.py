"""Load times of the humanoid reader: the default drummer and the shared test files.

Prints, per file: median / best of N loads (parse + Inline files + model building with
triangulation and normals), file size, and the one-line summary.
"""
from __future__ import annotations

import statistics
import time
from pathlib import Path

from drumtutor.core.hanim.check import summary
from drumtutor.core.hanim.drummer import DRUMMER_PATH
from drumtutor.core.hanim.loader import load_humanoid
from drumtutor.core.hanim.synthetic import write_full_humanoid
from drumtutor.core.hanim.vrml import load_vrml

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "testdata" / "hanim"
N = 15


def files(tmp: Path) -> list[Path]:
    out = [DRUMMER_PATH, write_full_humanoid(tmp)]
    if DATA.is_dir():
        out.extend(sorted(DATA.glob("*.wrl")))
    return out


def size_of(path: Path) -> int:
    total = path.stat().st_size
    if (path.parent / "segments").is_dir():
        total += sum(p.stat().st_size for p in (path.parent / "segments").glob("*.wrl"))
    return total


def timed(fn, n: int = N) -> tuple[float, float]:
    fn()  # warm-up (imports, caches)
    ts = []
    for _ in range(n):
        t = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t)
    return statistics.median(ts), min(ts)


def main() -> None:
    import tempfile

    print(f"humanoid load times, {N} runs each (median / best); full.wrl is the synthetic "
          "94-joint humanoid with 94 Inline bodies")
    with tempfile.TemporaryDirectory() as tmp:
        report(files(Path(tmp)))


def report(paths: list[Path]) -> None:
    for path in paths:
        parse_med, _ = timed(lambda p=path: load_vrml(p))
        med, best = timed(lambda p=path: load_humanoid(p))
        h = load_humanoid(path)
        print(f"  {path.name:22s} {size_of(path) / 1024:7.1f} KiB  parse {parse_med * 1e3:6.1f} ms"
              f"  full load {med * 1e3:6.1f} ms / {best * 1e3:6.1f} ms   {summary(h)}")
    if not DATA.is_dir():
        print(f"  ({DATA} absent: only the default drummer timed)")


if __name__ == "__main__":
    main()
