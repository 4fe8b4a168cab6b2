"""Plain-text views of the model: the kit as a tree, a block as a tracker grid.

Pure functions of the model (no terminal needed): the command-line fallback prints them and
the TUI reuses the same layout rules.
"""
from __future__ import annotations

import math

from drumtutor.core.kit.model import Kit, Part
from drumtutor.core.song.model import Block, Song

# Velocity shown as the cell's character: the brighter the light, the harder the stroke.
_VELOCITY_CHARS = ".:oO@"


def kit_tree_lines(kit: Kit) -> list[str]:
    lines = [f"{kit.name} (throne {kit.throne_height * 100:.0f} cm)"]

    def visit(part: Part, prefix: str, last: bool) -> None:
        branch = "└─ " if last else "├─ "
        size = ""
        if part.size:
            size = f' {part.size[0]:g}"' + (f'x{part.size[1]:g}"' if part.size[1] else "")
        pos = ", ".join(f"{c * 100:+.0f}" for c in part.position)
        rot = ", ".join(f"{math.degrees(a):+.0f}°" for a in part.rotation)
        pri = f" pri {part.priority:+d}" if part.hitpoints else ""
        lines.append(f"{prefix}{branch}{part.id}: {part.spec.label}{size} "
                     f"[pos {pos} cm, rot {rot}]{pri}")
        child_prefix = prefix + ("   " if last else "│  ")
        for h in part.hitpoints:
            lines.append(f"{child_prefix}  · {part.id}/{h.name} ({h.kind}, "
                         f"{len(h.levels)} level{'s' if len(h.levels) != 1 else ''})")
        for i, c in enumerate(part.children):
            visit(c, child_prefix, i == len(part.children) - 1)

    for i, p in enumerate(kit.root.children):
        visit(p, "", i == len(kit.root.children) - 1)
    return lines


def velocity_char(velocity: int) -> str:
    return _VELOCITY_CHARS[min(len(_VELOCITY_CHARS) - 1, (velocity - 1) * len(_VELOCITY_CHARS) // 128)]


def block_grid_lines(kit: Kit, song: Song, index: int, sticking: dict | None = None) -> list[str]:
    """One line per hitpoint; a column per 1/32 step, beats separated by '|'. A note shows
    its velocity as . : o O @ (soft to hard) and its offset as < or > after it.
    ``sticking``: {(hid, step): "R"|"L"|...} shown in a line under the grid."""
    block: Block = song.blocks[index]
    meter = song.meter_of(index)  # the block's own, else the song's
    beats = {b: i + 1 for i, b in enumerate(meter.beats)}
    hids = kit.hitpoint_ids()
    width = max((len(h) for h in hids), default=8)

    def cells(render) -> str:
        out = []
        for s in range(block.length):
            if s and s in beats:
                out.append("|")
            out.append(render(s))
        return "".join(out)

    header = " " * width + "  " + cells(lambda s: str(beats[s]) if s in beats else " ")
    lines = [f"block {index + 1}/{len(song.blocks)}: {block.name or ''} "
             f"({block.length} × 1/32, {meter}, {song.tempo_of(index):g} BPM)"
             .replace(":  (", ": ("),
             header]
    for hid in hids:
        row = song.row(hid)
        flag = "M" if row.mute else ("S" if row.solo else " ")

        def render(s, hid=hid):
            n = block.note(hid, s)
            if n is None:
                return "-"
            return velocity_char(n.velocity) if not n.offset else ("<" if n.offset < 0 else ">")

        lines.append(f"{hid:<{width}} {flag}{cells(render)}")
    if sticking:
        def stick(s):
            limbs = sorted({v for (h, st), v in sticking.items() if st == s})
            return "".join(x[0] for x in limbs)[:1] if limbs else " "

        lines.append(f"{'sticking':<{width}}  {cells(stick)}")
    return lines
