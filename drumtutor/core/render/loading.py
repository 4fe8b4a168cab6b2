"""Opening what the snapshot and video commands draw: a kit file or a song file (which
names its kit), and the default drummer when the humanoid package provides one."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from drumtutor.core.base.errors import DrumtutorError


@dataclass
class Subject:
    kit: Any
    song: Any | None = None


def load_subject(path: str | Path) -> Subject:
    """A song (with the kit it names) or a kit file; bad files raise the loaders' errors."""
    from drumtutor.core.edit.loading import file_kind

    p = Path(path)
    if not p.is_file():
        raise DrumtutorError("no such file", str(p))
    kind = file_kind(p)
    if kind == "song":
        from drumtutor.core.song.files import load_song

        song, kit = load_song(p)
        return Subject(kit, song)
    if kind == "kit":
        from drumtutor.core.kit.files import load_kit

        return Subject(load_kit(p))
    raise DrumtutorError("expected a song or kit file (.toml)", str(p))


def load_drummer(warn=None) -> Any | None:
    """The default drummer, or None (with a warning through ``warn``) when the humanoid
    package has none or it cannot be read: the kit is still worth drawing."""
    try:
        from drumtutor.core.hanim.drummer import load_default_drummer
    except ImportError:
        return None
    try:
        return load_default_drummer()
    except (DrumtutorError, OSError) as exc:
        if warn is not None:
            warn(f"drawing the kit without the drummer: {exc}")
        return None


def parse_size(text: str) -> tuple[int, int]:
    """``"640x360"`` -> (640, 360)."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise DrumtutorError(f"size {text!r} must look like 640x360") from None
    if not (8 <= w <= 7680 and 8 <= h <= 4320):
        raise DrumtutorError(f"size {text!r} out of range (8x8 .. 7680x4320)")
    return w, h
