"""A small on-disk cache of what is slow to derive and cheap to keep (the drummer's
performance of a song, the drummer's reach at a kit): docs/decisions/0013.

Where: the user's cache folder (``$XDG_CACHE_HOME/drumtutor``, else ``~/.cache/drumtutor``
on Linux; ``$DRUMTUTOR_HOME/cache`` when that is set); ``DRUMTUTOR_CACHE=DIR`` puts it
elsewhere, ``DRUMTUTOR_CACHE=off`` turns it off. Safe to delete at any time.

What a cache file is trusted with: nothing until it proves it is ours.

* The folder is made owner-only (0700) and must be owned by the user, with no group or
  other access; else the cache is not used at all (nothing is read or written there).
* Each entry's name is a hash of what it was derived from (``key``): the inputs'
  content, and ``fingerprint()``, a hash of the program's own source and numpy's version,
  so a changed program never reads an older program's entries.
* An entry is ``MAGIC``, an HMAC-SHA256 tag, then the payload. The tag's key is 32 random
  bytes in the folder's ``key`` file (0600, made on first use). An entry is read only when
  it is a regular file of the user's, owner-only, under ``MAX_BYTES``, with the right
  magic and tag over its name and payload; its pickle is then loaded with an unpickler that
  builds nothing but numpy arrays and drumtutor's own classes. Anything else (a corrupt, foreign, truncated
  or tampered file, an unreadable folder) is a miss: the value is derived again and the
  entry rewritten. Writes go to a temp file renamed into place, so a reader sees a whole
  entry or none.
* Objects the caller already holds (the kit, the song, the humanoid) are not stored but
  referred to by name (``refs``) and put back on load, so an entry cannot bring its own.
* ``MAX_ENTRIES`` per kind of entry; the least recently used go first.
"""
from __future__ import annotations

import dataclasses
import enum
import hashlib
import hmac
import io
import os
import pickle
import secrets
import stat
import sys
from pathlib import Path, PurePath

import numpy as np

MAGIC = b"DTCACHE1"
MAX_BYTES = 64 * 1024 * 1024
MAX_ENTRIES = 64
_FINGERPRINT: str | None = None


class NotHashable(TypeError):
    """A value ``content_hash`` does not know how to hash (its caller does not cache)."""


def cache_dir() -> Path | None:
    """The cache folder, or None when caching is off."""
    env = os.environ.get("DRUMTUTOR_CACHE", "")
    if env.lower() in ("off", "0", "no", "false"):
        return None
    if env:
        return Path(env)
    from drumtutor.core.base.paths import user_cache_dir

    return user_cache_dir()


def _private_dir(path: Path, make: bool = True) -> bool:
    """Make ``path`` (0700) if missing and ``make``; True when it is the user's own and
    owner-only (never where there are no Unix owners to check: no cache there)."""
    if not hasattr(os, "getuid"):
        return False
    try:
        if make:
            path.mkdir(mode=0o700, parents=True, exist_ok=True)
        st = os.lstat(path)
    except OSError:
        return False
    return (stat.S_ISDIR(st.st_mode) and st.st_uid == os.getuid()
            and not st.st_mode & 0o077)


def _own_file(st: os.stat_result) -> bool:
    return (stat.S_ISREG(st.st_mode) and st.st_uid == os.getuid() and not st.st_mode & 0o077
            and st.st_size <= MAX_BYTES)


def _secret(root: Path, make: bool = True) -> bytes | None:
    path = root / "key"
    for _ in range(2):
        try:
            fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
        except FileNotFoundError:
            if not make:
                return None
            try:
                fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
            except FileExistsError:
                continue  # another process made it first: read theirs
            except OSError:
                return None
            with os.fdopen(fd, "wb") as f:
                f.write(secrets.token_bytes(32))
            continue
        except OSError:
            return None
        with os.fdopen(fd, "rb") as f:
            if not _own_file(os.fstat(f.fileno())):
                return None
            key = f.read(64)
        return key if len(key) == 32 else None
    return None


def fingerprint() -> str:
    """A hash of the program that derives cached values: every source file of ``core``,
    numpy's version and Python's. Any change to the code is a new cache."""
    global _FINGERPRINT
    if _FINGERPRINT is None:
        h = hashlib.sha256()
        h.update(f"{sys.version_info[:2]} numpy {np.__version__}".encode())
        core = Path(__file__).resolve().parents[1]  # drumtutor/core/
        for p in sorted(core.rglob("*.py")):
            h.update(str(p.relative_to(core)).encode() + b"\0")
            h.update(p.read_bytes())
            h.update(b"\0")
        _FINGERPRINT = h.hexdigest()
    return _FINGERPRINT


def content_hash(*values) -> str:
    """A hash of ``values``' content: numbers, strings, bytes, paths, numpy arrays, lists, tuples,
    dicts (in order), sets (sorted) and dataclasses (their public fields, by name). Raises
    ``NotHashable`` for anything else."""
    h = hashlib.sha256()
    for v in values:
        _feed(h, v)
    return h.hexdigest()


def _feed(h, v) -> None:
    if v is None or isinstance(v, (bool, int, float, str, complex)):
        h.update(f"{type(v).__name__}:{v!r};".encode())
    elif isinstance(v, (bytes, bytearray)):
        h.update(f"bytes:{len(v)};".encode())
        h.update(v)
    elif isinstance(v, enum.Enum):
        h.update(f"enum:{type(v).__qualname__}.{v.name};".encode())
    elif isinstance(v, PurePath):
        h.update(f"path:{str(v)!r};".encode())
    elif isinstance(v, np.ndarray):
        h.update(f"nd:{v.dtype.str}:{v.shape};".encode())
        h.update(np.ascontiguousarray(v).tobytes())
    elif isinstance(v, np.generic):
        _feed(h, v.item())
    elif isinstance(v, (list, tuple)):
        h.update(f"{type(v).__name__}[{len(v)}:".encode())
        for x in v:
            _feed(h, x)
        h.update(b"]")
    elif isinstance(v, dict):
        h.update(f"dict[{len(v)}:".encode())
        for k, x in v.items():
            _feed(h, k)
            _feed(h, x)
        h.update(b"]")
    elif isinstance(v, (set, frozenset)):
        items = sorted(content_hash(x) for x in v)
        h.update(f"set[{len(items)}:{','.join(items)}]".encode())
    elif dataclasses.is_dataclass(v) and not isinstance(v, type):
        h.update(f"dc:{type(v).__module__}.{type(v).__qualname__}(".encode())
        for f in dataclasses.fields(v):
            if not f.name.startswith("_"):  # private fields are caches of the public ones
                h.update(f.name.encode() + b"=")
                _feed(h, getattr(v, f.name))
        h.update(b")")
    else:
        raise NotHashable(f"cannot hash a {type(v).__qualname__}")


# ---- entries ---------------------------------------------------------------------------

_NUMPY_OK = {
    ("numpy", "dtype"), ("numpy", "ndarray"),
    ("numpy._core.multiarray", "scalar"), ("numpy._core.multiarray", "_reconstruct"),
    ("numpy._core.numeric", "_frombuffer"),
    ("numpy.core.multiarray", "scalar"), ("numpy.core.multiarray", "_reconstruct"),
    ("numpy.core.numeric", "_frombuffer"),
    ("builtins", "set"), ("builtins", "frozenset"), ("builtins", "complex"),
    ("builtins", "slice"), ("collections", "OrderedDict"), ("copyreg", "_reconstructor"),
    ("builtins", "object"), ("pathlib", "PosixPath"), ("pathlib", "PurePosixPath"),
    ("pathlib", "WindowsPath"), ("pathlib", "PureWindowsPath"),
}


class _Unpickler(pickle.Unpickler):
    """Builds numpy arrays and drumtutor's own classes, nothing else."""

    def __init__(self, data: bytes, refs: dict):
        super().__init__(io.BytesIO(data))
        self._refs = refs

    def persistent_load(self, pid):
        try:
            return self._refs[pid]
        except KeyError:
            raise pickle.UnpicklingError(f"unknown reference {pid!r}") from None

    def find_class(self, module, name):
        if (module, name) in _NUMPY_OK:
            return super().find_class(module, name)
        if module.startswith("drumtutor.core.") and "." not in name and not name.startswith("__"):
            obj = getattr(sys.modules.get(module) or __import__(module, fromlist=[name]),
                          name, None)
            if isinstance(obj, type) and obj.__module__ == module:
                return obj
        raise pickle.UnpicklingError(f"{module}.{name} is not allowed in a cache entry")


class _Pickler(pickle.Pickler):
    def __init__(self, f, refs: dict):
        super().__init__(f, protocol=pickle.HIGHEST_PROTOCOL)
        self._ids = {id(o): name for name, o in refs.items()}

    def persistent_id(self, obj):
        return self._ids.get(id(obj))


def dumps(value, refs: dict | None = None) -> bytes:
    """``value`` as bytes, the objects in ``refs`` named instead of held (as an entry)."""
    buf = io.BytesIO()
    _Pickler(buf, refs or {}).dump(value)
    return buf.getvalue()


def loads(data: bytes, refs: dict | None = None):
    """What ``dumps`` wrote, by the same unpickler as an entry (numpy arrays and
    drumtutor's own classes only), the names in ``refs`` bound to the caller's objects."""
    return _Unpickler(data, refs or {}).load()


def _entry_path(root: Path, kind: str, key: str) -> Path:
    return root / kind / f"{key}.bin"


def load(kind: str, key: str, refs: dict | None = None):
    """The value stored under ``key`` (``content_hash`` of what it derives from), or None
    when there is none that can be trusted (see the module's docstring)."""
    root = cache_dir()
    # Reading makes nothing: a cache that is not there is a miss.
    if root is None or not _private_dir(root, False) or not _private_dir(root / kind, False):
        return None
    secret = _secret(root, make=False)
    if secret is None:
        return None
    path = _entry_path(root, kind, key)
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW)
    except OSError:
        return None
    try:
        with os.fdopen(fd, "rb") as f:
            if not _own_file(os.fstat(f.fileno())):
                return None
            data = f.read(MAX_BYTES + 1)
    except OSError:
        return None
    head = len(MAGIC) + 32
    if len(data) < head or data[:len(MAGIC)] != MAGIC:
        return None
    tag, payload = data[len(MAGIC):head], data[head:]
    want = hmac.new(secret, key.encode() + b"\0" + payload, hashlib.sha256).digest()
    if not hmac.compare_digest(tag, want):
        return None
    try:
        value = loads(payload, refs)
    except Exception:  # noqa: BLE001 - a bad entry is a miss, whatever is wrong with it
        return None
    try:
        os.utime(path)  # recently used: kept longest
    except OSError:
        pass
    return value


def store(kind: str, key: str, value, refs: dict | None = None) -> bool:
    """Keep ``value`` under ``key``; False when it could not be (caching off, a folder
    not the user's, a full disk: never an error for the caller)."""
    root = cache_dir()
    if root is None or not _private_dir(root) or not _private_dir(root / kind):
        return False
    secret = _secret(root)
    if secret is None:
        return False
    try:
        payload = dumps(value, refs)
    except Exception:  # noqa: BLE001 - something in the value cannot be kept: not cached
        return False
    if len(payload) + 64 > MAX_BYTES:
        return False
    tag = hmac.new(secret, key.encode() + b"\0" + payload, hashlib.sha256).digest()
    path = _entry_path(root, kind, key)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
        with os.fdopen(fd, "wb") as f:
            f.write(MAGIC + tag + payload)
        os.replace(tmp, path)
    except OSError:
        try:
            tmp.unlink()
        except OSError:
            pass
        return False
    _prune(root / kind)
    return True


def _prune(folder: Path) -> None:
    try:
        entries = [(p.stat().st_mtime, p) for p in folder.glob("*.bin")]
    except OSError:
        return
    entries.sort()
    for _, p in entries[:max(0, len(entries) - MAX_ENTRIES)]:
        try:
            p.unlink()
        except OSError:
            pass
