"""Which view protocols the app's ``G`` key cycles through: those the terminal offers
(as detected: ``Graphics.offered``), the one in use (chosen with ``--graphics`` or the
setting), then half-blocks, which every terminal shows, and none (no view: the editors
take the width, nothing is rendered)."""
from __future__ import annotations

from drumtutor.core.render.encode.detect import MODES, Graphics

NAMES = {"kitty": "kitty images", "sixel": "sixel images", "halfblock": "half-blocks",
         "none": "no view"}


def cycle(setup: Graphics | None, current: str) -> list[str]:
    """The modes in the order the key visits them (the best first)."""
    have = {*(setup.offered if setup is not None else ()), current, "halfblock", "none"}
    return [m for m in MODES if m in have]


def next_mode(setup: Graphics | None, current: str) -> str:
    modes = cycle(setup, current)
    return modes[(modes.index(current) + 1) % len(modes)]
