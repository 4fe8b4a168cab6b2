"""One-line summary of a humanoid file, for ``drumtutor check FILE.wrl``."""
from __future__ import annotations

from pathlib import Path

from drumtutor.core.hanim.loader import load_humanoid
from drumtutor.core.hanim.model import Humanoid


def summary(h: Humanoid) -> str:
    """``name: H-Anim 1.1, 17 joints, 16 segments, 2 sites, 1796 triangles``."""

    def n(count: int, word: str) -> str:
        return f"{count} {word}{'' if count == 1 else 's'}"

    version = h.version or "version unknown"
    return (f"{h.name or 'unnamed'}: H-Anim {version}, {n(len(h.joints), 'joint')}, "
            f"{n(len(h.segments), 'segment')}, {n(len(h.sites), 'site')}, "
            f"{n(h.triangle_count, 'triangle')}")


def describe(path: str | Path) -> str:
    """Load ``path`` with its Inline bodies and summarise it in one line.

    Raises ``drumtutor.core.base.errors.HanimError`` (file, ``where="line L, column C"``) on malformed input
    or a missing Inline file.
    """
    return summary(load_humanoid(path))


def check(path: str | Path) -> tuple[str, list[str]]:
    """(summary line, warnings): like ``describe`` plus the non-fatal problems found
    (unknown node types skipped, faces flipped outward, geometry not drawn), each a
    one-line ``FILE: line L, column C: message`` string."""
    h = load_humanoid(path)
    return summary(h), list(h.warnings)
