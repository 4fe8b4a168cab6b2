"""Opening whatever the user names: a song (with its kit) or a kit (with an empty song)."""
from __future__ import annotations

from pathlib import Path

from core.errors import DrumtutorError
from core.kit.files import load_kit_report
from core.kit.model import Kit
from core.song.files import load_song_report
from core.song.model import Block, Song
from core.tomlio import load_toml


def file_kind(path: str | Path) -> str:
    """'kit', 'song' or 'humanoid', from the extension and the keys at the top."""
    path = Path(path)
    if path.suffix.lower() in (".wrl", ".wrz"):
        return "humanoid"
    data = load_toml(path, DrumtutorError)
    if "parts" in data or "throne" in data or ("name" in data and "kit" not in data):
        return "kit"
    return "song"


def empty_song(kit: Kit) -> Song:
    return Song(title="new song", blocks=[Block(length=32)])


def open_song_or_kit(path: str | Path, accept_outside: bool = False
                     ) -> tuple[Kit, Song, list[DrumtutorError]]:
    """A song with its kit, or a kit with a new one-bar song. ``accept_outside``: the user
    accepted paths outside where they may lie (docs/decisions/0011)."""
    if file_kind(path) == "kit":
        kl = load_kit_report(path, accept_outside)
        return kl.kit, empty_song(kl.kit), kl.warnings
    sl = load_song_report(path, accept_outside=accept_outside)
    return sl.kit, sl.song, sl.warnings
