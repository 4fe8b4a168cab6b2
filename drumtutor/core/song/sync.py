"""Auto-update (SPEC §3): a song's rows are its kit's hitpoints. When the kit changes, the
rows are re-derived; notes on hitpoints that are gone are removed *and reported*."""
from __future__ import annotations

from dataclasses import dataclass

from drumtutor.core.kit.model import Kit
from drumtutor.core.song.model import Song


@dataclass(frozen=True)
class DroppedNotes:
    hitpoint: str
    count: int

    def __str__(self) -> str:
        s = "" if self.count == 1 else "s"
        return f"removed {self.count} note{s} on {self.hitpoint}: the kit no longer has it"


def rename_hitpoints(song: Song, mapping: dict[str, str]) -> None:
    """Moves notes and row settings to new hitpoint ids (a renamed part keeps its notes)."""
    if not mapping:
        return
    for block in song.blocks:
        block.notes = {(mapping.get(h, h), s): n for (h, s), n in block.notes.items()}
    song.rows = {mapping.get(h, h): r for h, r in song.rows.items()}


def part_rename_mapping(kit_hids: list[str], old_id: str, new_id: str) -> dict[str, str]:
    prefix = old_id + "/"
    return {h: new_id + "/" + h[len(prefix):] for h in kit_hids if h.startswith(prefix)}


def sync_rows(song: Song, kit: Kit) -> list[DroppedNotes]:
    """Drops notes and row settings of hitpoints the kit no longer has; returns what went."""
    live = set(kit.hitpoint_ids())
    counts: dict[str, int] = {}
    for block in song.blocks:
        for (h, s) in list(block.notes):
            if h not in live:
                del block.notes[(h, s)]
                counts[h] = counts.get(h, 0) + 1
    for h in list(song.rows):
        if h not in live:
            del song.rows[h]
    return [DroppedNotes(h, n) for h, n in sorted(counts.items())]
