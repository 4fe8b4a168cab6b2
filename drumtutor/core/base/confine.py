"""Where the files a file names may lie (docs/decisions/0011-confinement.md).

Kits and songs travel between people: a file must not make the program read, and later
copy, something the user never meant to share. So

* a kit's sounds lie inside its sounds folder: relative names, no ``..``, no symlink that
  leads out, regular files only;
* a song's kit lies inside the song's *folder tree* (``song_root``), or among the program's
  own kits;
* a humanoid's ``Inline`` files lie inside the folder of the file that was opened.

Anything else is a problem ``check`` reports, unless the user accepted the outside path in
the app (the question shows it). Copies (``copy_file``) never follow links and never give a
file more permission than its source had.
"""
from __future__ import annotations

import errno
import os
import stat
from pathlib import Path, PurePosixPath

from drumtutor.core.base import limits


class Outside(Exception):
    """A path that leads outside where it may lie; ``path`` is where it leads."""

    def __init__(self, message: str, path: Path | None = None):
        super().__init__(message)
        self.message = message
        self.path = path


def name_problem(name: str) -> str | None:
    """Why a path written in a file cannot be used at all (before touching the disk)."""
    if not name or "\x00" in name:
        return "must name a file"
    if len(name.encode("utf-8", "surrogatepass")) > limits.MAX_PATH_BYTES:
        return f"path too long (at most {limits.MAX_PATH_BYTES} bytes)"
    for part in name.replace("\\", "/").split("/"):
        if len(part.encode("utf-8", "surrogatepass")) > limits.MAX_NAME_BYTES:
            return f"file name too long (at most {limits.MAX_NAME_BYTES} bytes)"
    return None


def inside(path: Path, root: Path) -> bool:
    """Whether ``path`` (links followed) lies in ``root`` (links followed)."""
    try:
        return Path(os.path.realpath(path)).is_relative_to(os.path.realpath(root))
    except (OSError, ValueError):
        return False


def sound_file(sounds_dir: Path, sound: str, real_dir: str | None = None) -> Path | None:
    """The file a kit's sound name stands for, checked: ``None`` when it does not exist
    (a warning for the caller), ``Outside`` when it may not be used, else the path.
    ``real_dir``: ``os.path.realpath(sounds_dir)`` when the caller already has it."""
    problem = name_problem(sound)
    if problem:
        raise Outside(problem)
    p = PurePosixPath(sound.replace("\\", "/"))
    if p.is_absolute() or Path(sound).is_absolute():
        raise Outside(f"{sound!r} is an absolute path: sounds lie in the kit's sounds folder "
                      f"({sounds_dir})", Path(sound))
    if ".." in p.parts:
        raise Outside(f"{sound!r} leads out of the kit's sounds folder ('..')",
                      Path(os.path.normpath(sounds_dir / p)))
    path = sounds_dir / p
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return None
    except OSError as exc:
        if exc.errno in (errno.ENOTDIR, errno.ELOOP, errno.ENAMETOOLONG):
            raise Outside(f"{sound!r}: {exc.strerror}") from None
        raise Outside(f"{sound!r}: cannot read: {exc.strerror}") from None
    real = Path(os.path.realpath(path))
    if not real.is_relative_to(real_dir or os.path.realpath(sounds_dir)):
        raise Outside(f"{sound!r} is a link leading out of the kit's sounds folder, to {real}",
                      real)
    if not stat.S_ISREG(st.st_mode):
        raise Outside(f"{sound!r} is not a regular file", real)
    return path


def song_root(song_path: Path) -> Path:
    """The folder tree a song's kit may lie in: the folder above the song's folder, so the
    common layout ``project/songs/x.toml`` + ``project/kits/k.toml`` needs no question. When
    that folder is the filesystem's root or the user's home, only the song's own folder."""
    folder = Path(os.path.realpath(Path(song_path).parent))
    above = folder.parent
    home = Path(os.path.realpath(Path.home())) if "HOME" in os.environ else None
    if above == folder or above == Path(above.anchor) or above == home:
        return folder
    return above


def trusted_kit_dirs() -> list[Path]:
    """Kits that are the program's own (shipped with it) or the user's imported kits."""
    from drumtutor.core.base import paths

    return [paths.KITS_DIR, paths.user_kits_dir()]


def check_song_kit(song_path: Path, kit_path: Path) -> None:
    """Raises ``Outside`` when a song's kit lies outside the song's folder tree."""
    root = song_root(song_path)
    if inside(kit_path, root) or any(inside(kit_path, d) for d in trusted_kit_dirs()):
        return
    real = Path(os.path.realpath(kit_path))
    raise Outside(f"the kit {real} lies outside the song's folder tree ({root})", real)


# ---- copies -----------------------------------------------------------------------------


def copy_file(src: Path, dst: Path, max_bytes: int = limits.MAX_SOUND_BYTES) -> None:
    """Copies the regular file ``src`` to the new file ``dst``, streamed, refusing more than
    ``max_bytes``. Links are never followed (neither the source's last component nor the
    destination) and the copy gets at most the source's permission bits, so a private file
    stays private. ``dst`` must not exist; on any failure it is removed."""
    flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    fd = os.open(src, flags | getattr(os, "O_NONBLOCK", 0))
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise Outside(f"{src} is not a regular file", Path(src))
        if st.st_size > max_bytes:
            raise Outside(f"{src} is too large to copy ({st.st_size / limits.MiB:.1f} MiB, "
                          f"at most {max_bytes / limits.MiB:.0f} MiB)", Path(src))
        mode = stat.S_IMODE(st.st_mode) & 0o666 & ~_umask()
        out = os.open(dst, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0)
                      | getattr(os, "O_CLOEXEC", 0), 0o600)
        try:
            os.fchmod(out, mode)
            total = 0
            while True:
                chunk = os.read(fd, 1 << 20)
                if not chunk:
                    break
                total += len(chunk)
                if total > max_bytes:
                    raise Outside(f"{src} grew past {max_bytes / limits.MiB:.0f} MiB while "
                                  "copied", Path(src))
                view = memoryview(chunk)
                while view:
                    view = view[os.write(out, view):]
            os.fsync(out)
        except BaseException:
            os.close(out)
            out = -1
            try:
                os.unlink(dst)
            except OSError:
                pass
            raise
        finally:
            if out >= 0:
                os.close(out)
    finally:
        os.close(fd)


def _umask() -> int:
    from drumtutor.core.base.atomic import umask

    return umask()
