"""How long the kit editor's placement search takes when a part's mount point is taken:
a third rack tom in a snare-basket stand, a fourth on a clamp on the ride's stand, and a
refused fifth on the crash's boom stand, each added to the default kit (best of 3).

    .venv/bin/python bench/bench_placement.py
"""
from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from drumtutor.core.kit import ops
from drumtutor.core.kit.files import load_kit


def run() -> dict[str, float]:
    kit = load_kit(ROOT / "kits" / "default.toml")
    out = {}
    stand = ops.add_part(kit, "root", "snare-stand", place=True)
    t = time.perf_counter()
    ops.add_part(kit, stand.id, "rack-tom", place=True)
    out["third tom (basket stand)"] = time.perf_counter() - t
    clamp = ops.add_part(kit, "cymbalstand1", "tom-clamp", place=True)
    t = time.perf_counter()
    ops.add_part(kit, clamp.id, "rack-tom", place=True)
    out["fourth tom (clamp on the ride stand)"] = time.perf_counter() - t
    clamp2 = ops.add_part(kit, "boomstand1", "tom-clamp", place=True)
    t = time.perf_counter()
    try:
        ops.add_part(kit, clamp2.id, "rack-tom", place=True)
    except ops.KitEditError:
        pass
    out["fifth tom (refused: no room)"] = time.perf_counter() - t
    return out


def main() -> None:
    best: dict[str, float] = {}
    for _ in range(3):
        for k, v in run().items():
            best[k] = min(best.get(k, v), v)
    for k, v in best.items():
        print(f"{k:40s} {v * 1000:7.0f} ms")


if __name__ == "__main__":
    main()
