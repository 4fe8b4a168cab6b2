"""The fallback view when there is no OpenGL: a top view of the kit in text.

Seen from above with the drummer at the bottom facing up the screen, so the drummer's
left (+X) is on the screen's left and the far side of the kit (+Z) at the top — the same
orientation as the ``top`` camera. Drums and cymbals are rings of characters at their
real size, labelled with their ids; stick tips are marked ``L`` and ``R``.
"""
from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

import numpy as np

RING = {"drum": "o", "cymbal": "*", "percussion": "#"}
THRONE = "T"


def _kit_items(kit) -> list[tuple[str, str, np.ndarray, float]]:
    world = kit.world_matrices()
    out = []
    for part in kit.parts():
        fam = part.spec.family
        if fam not in RING:
            continue
        m = world[part.id]
        centre = m[:3, 3].copy()
        if part.spec.shape == "kick-shell":  # origin at the batter head: centre the shell
            centre = (m @ np.array([0.0, part.diameter / 2, part.depth / 2, 1.0]))[:3]
        out.append((part.id, RING[fam], centre, part.diameter / 2))
    return out


def schematic(kit, width: int = 60, height: int = 24,
              stick_tips: Mapping[str, Sequence[float]] | None = None) -> list[str]:
    """``height`` strings of exactly ``width`` characters: the kit from above."""
    if width < 8 or height < 4:
        raise ValueError("the schematic needs at least 8x4 characters")
    items = _kit_items(kit)
    tips = {k: np.asarray(v, dtype=float) for k, v in (stick_tips or {}).items()}
    throne = np.array([kit.throne_position[0], 0.0, kit.throne_position[2]])
    xs = [c[0] for _, _, c, _ in items] + [throne[0]] + [t[0] for t in tips.values()]
    zs = [c[2] for _, _, c, _ in items] + [throne[2]] + [t[2] for t in tips.values()]
    rs = [r for *_, r in items] + [0.2]
    pad = max(rs)
    x0, x1 = min(xs) - pad, max(xs) + pad
    z0, z1 = min(zs) - pad, max(zs) + pad
    # Terminal cells are about twice as tall as wide: one row spans two columns' metres.
    scale = min((width - 1) / (x1 - x0), 2.0 * (height - 2) / (z1 - z0))
    cx, cz = (x0 + x1) / 2, (z0 + z1) / 2
    grid = [[" "] * width for _ in range(height)]

    def cell(x: float, z: float) -> tuple[int, int]:
        col = round((width - 1) / 2 - (x - cx) * scale)     # +X (drummer's left) to the left
        row = round((height - 1) / 2 - (z - cz) * scale / 2)  # +Z (away) to the top
        return col, row

    def put(col: int, row: int, ch: str) -> None:
        if 0 <= row < height and 0 <= col < width:
            grid[row][col] = ch

    # Biggest first so small drums in front stay readable.
    for _pid, ch, c, r in sorted(items, key=lambda it: -it[3]):
        steps = max(12, int(2 * math.pi * r * scale))
        for k in range(steps):
            a = 2 * math.pi * k / steps
            put(*cell(c[0] + r * math.cos(a), c[2] + r * math.sin(a)), ch)
    for pid, _ch, c, r in items:
        col, row = cell(c[0], c[2])
        room = int(2 * r * scale) + 2  # a label may spill a column past either side
        label = pid if len(pid) <= room else pid[: max(1, room - 2)]
        start = col - len(label) // 2
        for i, chr_ in enumerate(label):
            put(start + i, row, chr_)
    put(*cell(throne[0], throne[2]), THRONE)
    for name, t in tips.items():
        put(*cell(t[0], t[2]), "L" if name.lower().startswith("l") else "R")
    lines = ["".join(r) for r in grid]
    lines[-1] = "drummer's view from above: T throne, L/R stick tips".ljust(width)[:width]
    return lines
