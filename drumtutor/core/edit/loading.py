"""Opening whatever the user names: a song (with its kit) or a kit (with an empty song)."""
from __future__ import annotations

from pathlib import Path

from drumtutor.core.base import paths
from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.base.tomlio import load_toml
from drumtutor.core.kit.files import load_kit_report
from drumtutor.core.kit.model import Kit
from drumtutor.core.song.files import load_song_report
from drumtutor.core.song.model import Block, Song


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


def open_song_or_kit(path: str | Path, kit_path: str | Path | None = None,
                     accept_outside: bool = False) -> tuple[Kit, Song, list[DrumtutorError]]:
    """A song with its kit (or with ``kit_path`` instead), or a kit with a new one-bar
    song. ``accept_outside``: the user accepted paths outside where they may lie
    (docs/decisions/0011)."""
    if file_kind(path) == "kit":
        kl = load_kit_report(path, accept_outside)
        return kl.kit, empty_song(kl.kit), kl.warnings
    if kit_path is not None:
        kl = load_kit_report(kit_path, accept_outside)
        sl = load_song_report(path, kl.kit)
        return sl.kit, sl.song, [*kl.warnings, *sl.warnings]
    sl = load_song_report(path, accept_outside=accept_outside)
    return sl.kit, sl.song, sl.warnings


def new_song_at(path: str | Path, kit_path: str | Path | None = None
                ) -> tuple[Kit, Song, list[DrumtutorError]]:
    """A new one-bar song meant for ``path`` (which does not exist yet) on ``kit_path``
    (default: the default kit). Its folder must exist: nothing is created before the user
    saves, and a save never creates folders unasked."""
    path = Path(path)
    if path.suffix.lower() != ".toml":
        raise DrumtutorError(f"{path}: a song file's name ends in .toml")
    if not path.parent.is_dir():
        raise DrumtutorError(f"{path}: the folder {path.parent} does not exist")
    kl = load_kit_report(kit_path or paths.DEFAULT_KIT)
    song = empty_song(kl.kit)
    song.title = path.stem.replace("-", " ").replace("_", " ").strip() or song.title
    return kl.kit, song, kl.warnings
