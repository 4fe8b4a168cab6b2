"""Recovery files: the open song and kit, autosaved where a crash or a dropped SSH link
cannot take them, and offered back at the next start.

One recovery file per edited file, in the user's state folder (``paths.recovery_dir()``,
0700; each file 0600): ``<key>.json`` holds the song's and the kit's TOML text as they
were at the last autosave, the paths they belong to and when. The key is a hash of the
song's (or kit's) resolved path, so the next start on the same file finds it. A lock file
``<key>.lock`` holds the pid of the instance that has the file open: a second instance on
the same file is warned, and never offered the first one's live recovery.
"""
from __future__ import annotations

import copy
import difflib
import hashlib
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

from drumtutor.core.base import paths
from drumtutor.core.base.atomic import write_bytes_atomic
from drumtutor.core.base.errors import DrumtutorError, Problems
from drumtutor.core.kit.model import Kit
from drumtutor.core.song.model import Song

FORMAT = 1


def _dir() -> Path:
    d = paths.recovery_dir()
    d.mkdir(parents=True, exist_ok=True, mode=0o700)
    try:
        os.chmod(d, 0o700)  # owner-only even when the folder already existed
    except OSError:
        pass
    return d


def key_for(path: Path | str | None) -> str:
    """The recovery name of a document: its file's resolved path, hashed."""
    if path is None:
        return "untitled"
    real = os.path.realpath(path)
    return hashlib.sha256(real.encode("utf-8", "surrogatepass")).hexdigest()[:24]


@dataclass
class Recovered:
    """What a recovery file holds."""

    file: Path            # the recovery file itself
    song_path: str | None
    kit_path: str | None
    song_toml: str
    kit_toml: str
    saved_at: float
    pid: int

    def restore(self) -> tuple[Kit, Song]:
        """The kit and song as they were; raises ``DrumtutorError`` when they do not parse."""
        import tomllib

        from drumtutor.core.kit.files import parse_kit
        from drumtutor.core.song.files import parse_song

        where = str(self.file)
        try:
            kit_data = tomllib.loads(self.kit_toml)
            song_data = tomllib.loads(self.song_toml)
        except (tomllib.TOMLDecodeError, ValueError, RecursionError) as exc:
            raise DrumtutorError(f"recovery file is damaged: {exc}", where) from None
        problems = Problems(where)
        kit = parse_kit(kit_data, problems)
        if not problems:
            kit.path = Path(self.kit_path) if self.kit_path else None
            song = parse_song(song_data, kit, problems)
        if problems:
            raise DrumtutorError(f"recovery file is damaged: {problems.items[0]}", where)
        return kit, song

    def diff(self) -> str:
        """The recovered song (and kit, if edited) against the files on disk."""
        out: list[str] = []
        for label, on_disk, text in (("song", self.song_path, self.song_toml),
                                     ("kit", self.kit_path, self.kit_toml)):
            try:
                old = Path(on_disk).read_text(encoding="utf-8") if on_disk else ""
            except (OSError, UnicodeDecodeError):
                old = ""
            out += difflib.unified_diff(old.splitlines(), text.splitlines(),
                                        f"{label} on disk", f"{label} recovered", lineterm="")
        return "\n".join(out) or "(no difference from the files on disk)"


def write(key: str, kit: Kit, song: Song, song_path: Path | None) -> Path:
    """Writes (atomically, 0600) the recovery file for ``key``."""
    from drumtutor.core.kit.files import kit_to_toml
    from drumtutor.core.song.files import song_to_toml

    doc = {
        "format": FORMAT,
        "song_path": str(song_path) if song_path else None,
        "kit_path": str(kit.path) if kit.path else None,
        "saved_at": time.time(),
        "pid": os.getpid(),
        "song_toml": song_to_toml(copy.copy(song), kit),
        "kit_toml": kit_to_toml(kit),
    }
    target = _dir() / f"{key}.json"
    old_mask = None
    if not target.exists():
        old_mask = os.umask(0o077)  # a new file is created owner-only
    try:
        write_bytes_atomic(target, json.dumps(doc).encode("utf-8"), replace_readonly=True)
    finally:
        if old_mask is not None:
            os.umask(old_mask)
    os.chmod(target, 0o600)
    return target


def find(key: str) -> Recovered | None:
    """The recovery file for ``key``, unless its writer is still running (another
    instance's live autosave) or it cannot be read."""
    f = paths.recovery_dir() / f"{key}.json"
    try:
        doc = json.loads(f.read_text(encoding="utf-8"))
        rec = Recovered(f, doc.get("song_path"), doc.get("kit_path"), str(doc["song_toml"]),
                        str(doc["kit_toml"]), float(doc.get("saved_at", 0)),
                        int(doc.get("pid", 0)))
    except (OSError, ValueError, KeyError, TypeError):
        return None
    if rec.pid != os.getpid() and _alive(rec.pid):
        return None
    return rec


def discard(key: str) -> None:
    try:
        os.unlink(paths.recovery_dir() / f"{key}.json")
    except OSError:
        pass


# ---- one instance per file --------------------------------------------------------------


def lock(key: str) -> int | None:
    """Marks the file as open by this process. Returns the pid of another live instance
    that has it open (the caller warns), else None."""
    f = _dir() / f"{key}.lock"
    other = _lock_owner(f)
    if other is not None and other != os.getpid():
        return other
    fd = os.open(f, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    try:
        os.write(fd, str(os.getpid()).encode())
    finally:
        os.close(fd)
    return None


def unlock(key: str) -> None:
    f = paths.recovery_dir() / f"{key}.lock"
    if _lock_owner(f) == os.getpid():
        try:
            os.unlink(f)
        except OSError:
            pass


def _lock_owner(f: Path) -> int | None:
    try:
        pid = int(f.read_text().strip() or 0)
    except (OSError, ValueError):
        return None
    return pid if pid and _alive(pid) else None


def _alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):
        return True
    return True
