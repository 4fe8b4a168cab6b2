"""Atomic file writes: temp file in the same folder, flush, fsync, rename.

The target's folder must exist: nothing here creates folders (a save into a folder that is
not there is a one-line error naming it).

The previous good file survives any failure before the rename (a kill, a full disk: the
temp file is removed, or cleaned at the next save or start when the process died). Temp
files are named ``.NAME.PID.RANDOM.tmp`` (folders ``.NAME.PID.RANDOM.tmpd``), so a later
run can tell a dead writer's leftovers from a live one's.

A target without its owner's write bit is read-only: it is not replaced unless the caller
says the user agreed (``replace_readonly``); the app asks, the command line refuses. A
target that is not a regular file (a device such as /dev/null, a FIFO, a socket, a
symbolic link, a folder) is never replaced by any writer here: a rename would swap the
device node or the link for a plain file.

The command line's one rule for its ``-o`` files (``check_output``): an existing output is
replaced only with ``--force``; devices, FIFOs, sockets, links and read-only files never.
"""
from __future__ import annotations

import errno
import os
import re
import secrets
import shutil
import stat
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

from drumtutor.core.base.errors import DrumtutorError


class SaveError(DrumtutorError, OSError):
    """A file could not be saved; the previous file is untouched. Also an ``OSError``, so
    callers that catch the system's error keep working (``strerror`` is the message)."""

    def __init__(self, message: str, file=None, where=None):
        super().__init__(message, file, where)
        self.strerror = message
        self.filename = file


class ReadOnlyTarget(SaveError):
    """The file to replace is read-only; ``path`` is that file."""

    def __init__(self, path: Path):
        super().__init__("is read-only; nothing written", str(path))
        self.path = Path(path)


class NotAFile(SaveError):
    """The target is a device, FIFO, socket, link or folder: never replaced."""

    def __init__(self, path: Path, what: str, want: str = "a file"):
        super().__init__(f"{what}, not {want}; nothing written", str(path))
        self.path = Path(path)


class OutputExists(SaveError):
    """The command line's output exists and ``--force`` was not given."""

    def __init__(self, path: Path):
        super().__init__("exists; nothing written (--force replaces it)", str(path))
        self.path = Path(path)


def target_kind(path: str | Path) -> str | None:
    """What ``path`` is when it is there but not a regular file a writer may replace
    ("is a device", ...), else None (a regular file, or nothing yet). Looked at with
    lstat: a link is a link, whatever it points to."""
    try:
        st = os.lstat(path)
    except OSError:
        return None  # not there (or its folder is not): the write says why, if it fails
    mode = st.st_mode
    if stat.S_ISREG(mode):
        return None
    if stat.S_ISLNK(mode):
        return "is a symbolic link"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "is a device"
    if stat.S_ISFIFO(mode):
        return "is a FIFO (named pipe)"
    if stat.S_ISSOCK(mode):
        return "is a socket"
    if stat.S_ISDIR(mode):
        return "is a folder"
    return "is not a regular file"


def check_target(path: str | Path) -> None:
    """Raises ``NotAFile`` when ``path`` is something no writer may replace."""
    what = target_kind(path)
    if what is not None:
        raise NotAFile(Path(path), what)


def check_output(path: str | Path, force: bool = False) -> Path:
    """The command line's rule for an output file, checked before any work (a render
    takes minutes): not a device, FIFO, socket, link or folder; not read-only; not an
    existing file unless ``force``; its folder there. Returns the path."""
    path = Path(path)
    check_target(path)
    check_writable(path)
    if not force and path.exists():
        raise OutputExists(path)
    check_folder(path)
    return path


_TEMP = re.compile(r"^\.(?P<name>.+)\.(?P<pid>\d+)\.[A-Za-z0-9_-]+\.tmpd?$")
# Names left by earlier versions (tempfile.mkstemp): no pid in them.
_OLD_TEMP = re.compile(r"^\.(?P<name>.+)\.[a-z0-9_]{8}\.tmp$")
OLD_TEMP_AGE_S = 60.0


def temp_name(name: str, folder: bool = False) -> str:
    return f".{name}.{os.getpid()}.{secrets.token_hex(4)}.tmp{'d' if folder else ''}"


def _alive(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError, ValueError):
        return True  # someone else's process: leave its files
    return True


def clean_stale_temps(folder: str | Path, name: str | None = None) -> list[Path]:
    """Removes the temp files (and staging folders) of saves whose process died, for the
    file ``name`` in ``folder`` (every file there when ``name`` is None). Returns them."""
    folder = Path(folder)
    removed: list[Path] = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    now = time.time()
    for e in entries:
        m = _TEMP.match(e.name)
        stale = False
        if m and (name is None or m["name"] == name):
            stale = not _alive(int(m["pid"]))
        elif not e.name.endswith(".tmpd"):
            o = _OLD_TEMP.match(e.name)
            if o and (name is None or o["name"] == name):
                try:
                    stale = now - e.stat(follow_symlinks=False).st_mtime > OLD_TEMP_AGE_S
                except OSError:
                    stale = False
        if not stale:
            continue
        p = folder / e.name
        try:
            if e.is_dir(follow_symlinks=False):
                shutil.rmtree(p)
            else:
                os.unlink(p)
            removed.append(p)
        except OSError:
            pass
    return removed


def is_read_only(path: Path) -> bool:
    """An existing file without its owner's write bit (checked by mode, not by access(),
    which says yes to root)."""
    try:
        st = os.stat(path)
    except OSError:
        return False
    return not st.st_mode & stat.S_IWUSR


def check_writable(path: str | Path, replace_readonly: bool = False) -> None:
    """Raises when ``path`` may not be replaced: not a regular file (never), or read-only
    (unless the user agreed)."""
    check_target(path)
    if not replace_readonly and is_read_only(Path(path)):
        raise ReadOnlyTarget(Path(path))


def _save_error(exc: OSError, path: Path) -> SaveError:
    # A missing folder is never created here: the user names where files go, and a typo in
    # a folder name must not leave new folders behind (callers that own a folder, such as
    # the recovery state folder, create it themselves).
    if exc.errno == errno.ENOENT and not path.parent.is_dir():
        return missing_folder(path)
    if exc.errno == errno.ENOSPC:
        return SaveError("disk full: nothing was changed", str(path))
    if exc.errno == errno.EDQUOT:
        return SaveError("disk quota exceeded: nothing was changed", str(path))
    return SaveError(f"cannot save: {exc.strerror or exc}", str(path))


def missing_folder(path: Path) -> SaveError:
    return SaveError(f"the folder {path.parent} does not exist: nothing was written", str(path))


def check_folder(path: str | Path) -> None:
    """Raises the one-line error when ``path``'s folder is missing: commands that work for
    a long time before they write (a video, a performance) say it before, not after."""
    if not Path(path).parent.is_dir():
        raise missing_folder(Path(path))


def write_error(exc: OSError, path: str | Path) -> DrumtutorError:
    """The one-line error for a failed write of ``path``: an error of ours as it is (it
    already names the file and says why), else the system's reason, with a missing folder
    named as such."""
    if isinstance(exc, DrumtutorError):
        return exc
    err = _save_error(exc, Path(path))
    if err.message.startswith("cannot save: "):
        err = SaveError("cannot write: " + err.message[len("cannot save: "):], str(path))
    return err


class AtomicFile:
    """A file written in two steps: ``write`` (the data reaches the disk in a temp file
    beside the target) and ``commit`` (one rename). ``abort`` removes the temp file.
    Lets a save prepare every file before it switches any."""

    def __init__(self, path: str | Path, replace_readonly: bool = False):
        self.path = Path(path)
        self.replace_readonly = replace_readonly
        self.tmp: Path | None = None

    def write(self, data: bytes) -> None:
        path = self.path
        check_writable(path, self.replace_readonly)
        try:
            clean_stale_temps(path.parent, path.name)
            tmp = path.parent / temp_name(path.name)
            fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
        except OSError as exc:
            raise _save_error(exc, path) from None
        self.tmp = tmp
        try:
            # A saved file gets the mode the user expects: the old file's (less its
            # read-only-ness when they agreed to replace it), or the default for new files.
            try:
                mode = stat.S_IMODE(path.stat().st_mode)
                if self.replace_readonly:
                    mode |= stat.S_IWUSR
            except FileNotFoundError:
                mode = 0o666 & ~umask()
            os.fchmod(fd, mode)
            with os.fdopen(fd, "wb") as fh:
                fd = -1
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        except BaseException as exc:
            if fd >= 0:
                os.close(fd)
            self.abort()
            if isinstance(exc, OSError):
                raise _save_error(exc, path) from None
            raise

    def commit(self) -> None:
        if self.tmp is None:
            raise RuntimeError("AtomicFile.commit before write")
        try:
            check_target(self.path)  # again: something may have been put there meanwhile
        except SaveError:
            self.abort()
            raise
        try:
            os.replace(self.tmp, self.path)
        except OSError as exc:
            self.abort()
            raise _save_error(exc, self.path) from None
        self.tmp = None
        fsync_dir(self.path.parent)

    def abort(self) -> None:
        if self.tmp is not None:
            try:
                os.unlink(self.tmp)
            except OSError:
                pass
            self.tmp = None


def write_bytes_atomic(path: str | Path, data: bytes, replace_readonly: bool = False) -> None:
    f = AtomicFile(path, replace_readonly)
    f.write(data)
    f.commit()


def write_text_atomic(path: str | Path, text: str, replace_readonly: bool = False) -> None:
    write_bytes_atomic(path, text.encode("utf-8"), replace_readonly)


@contextmanager
def staging_dir(final: Path) -> Iterator[Path]:
    """A new private folder beside ``final`` to fill before switching it in; removed on
    leaving unless the caller renamed it away."""
    final = Path(final)
    try:
        clean_stale_temps(final.parent, final.name)
        stage = final.parent / temp_name(final.name, folder=True)
        os.mkdir(stage, 0o700)
    except OSError as exc:
        raise _save_error(exc, final) from None
    try:
        yield stage
    except OSError as exc:
        if isinstance(exc, DrumtutorError):
            raise  # already says what and where
        raise _save_error(exc, final) from None
    finally:
        if stage.exists():
            shutil.rmtree(stage, ignore_errors=True)


def fsync_dir(folder: Path) -> None:
    """Makes renames in ``folder`` durable."""
    try:
        dfd = os.open(folder, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError:
        pass


def umask() -> int:
    """The process's umask, read without changing it where /proc tells (threads may be
    creating files meanwhile)."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_umask = umask  # older name


@contextmanager
def atomic_writer(path: str | Path, replace_readonly: bool = False) -> Iterator[BinaryIO]:
    """A binary file to write in pieces (a long render streamed block by block): it is a
    temp file beside ``path`` that replaces ``path`` only when the block ends without an
    error; on any error (a full disk) the temp file is removed and ``path`` is untouched."""
    path = Path(path)
    check_writable(path, replace_readonly)
    try:
        clean_stale_temps(path.parent, path.name)
        tmp = path.parent / temp_name(path.name)
        fd = os.open(tmp, os.O_RDWR | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o600)
    except OSError as exc:
        raise _save_error(exc, path) from None
    try:
        try:
            mode = stat.S_IMODE(path.stat().st_mode) | (stat.S_IWUSR if replace_readonly else 0)
        except FileNotFoundError:
            mode = 0o666 & ~umask()
        os.fchmod(fd, mode)
        with os.fdopen(fd, "w+b") as fh:
            fd = -1
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        check_target(path)
        os.replace(tmp, path)
    except BaseException as exc:
        if fd >= 0:
            os.close(fd)
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        if isinstance(exc, OSError) and not isinstance(exc, DrumtutorError):
            raise _save_error(exc, path) from None
        raise
    fsync_dir(path.parent)


@contextmanager
def output_path(path: str | Path, replace_readonly: bool = False) -> Iterator[Path]:
    """A path with ``path``'s name in a new private folder beside it, for writers that want
    a name rather than a file object (an image library, ffmpeg, a writer with temp files
    of its own): what they leave there replaces ``path`` atomically (fsync, check, rename)
    when the block ends without an error. On any error, or when nothing was written,
    ``path`` is untouched and the folder removed; a kill leaves only the folder, named as
    a staging folder (``.NAME.PID.RANDOM.tmpd``), which the next save removes."""
    path = Path(path)
    check_writable(path, replace_readonly)
    with staging_dir(path) as stage:
        tmp = stage / path.name
        yield tmp
        try:
            mode = stat.S_IMODE(path.stat().st_mode) | (stat.S_IWUSR if replace_readonly else 0)
        except FileNotFoundError:
            mode = 0o666 & ~umask()
        try:
            fd = os.open(tmp, os.O_RDONLY | os.O_NOFOLLOW | os.O_CLOEXEC)
        except FileNotFoundError:
            raise SaveError("nothing was written: the old file is kept", str(path)) from None
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode) or st.st_size == 0:
                raise SaveError("nothing was written: the old file is kept", str(path))
            os.fchmod(fd, mode)
            os.fsync(fd)
        finally:
            os.close(fd)
        check_target(path)
        os.replace(tmp, path)
    fsync_dir(path.parent)
