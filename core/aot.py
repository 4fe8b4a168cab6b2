"""The kernels a live app runs, compiled ahead of time into one small extension module
that needs no numba when it runs: the live stream's mixer and the sixel band encoder.

Both must be compiled code. numpy's mixer is exact but makes hundreds of calls a block,
and while the UI thread is busy each waits for the GIL (a dense 32-voice song against a
busy Python thread: numpy 251 ms median per 30 ms block, a compiled kernel 0.2 ms); the
sixel encoder's numpy twin takes ~20 ms a busy 640x360 frame against ~3 ms, at ~13 frames
a second while playing. Loading numba for them costs ~100 MiB for as long as the app runs
(docs/decisions/0013). numba's ``pycc`` compiles the same Python functions, with fixed
argument types, into an ordinary extension module (+0.2 MiB when imported); ``make setup``
builds it (``scripts/precompile.py``), a C compiler being needed then only.

The module's name carries a hash of the kernels' sources, the signatures, numpy's and
Python's versions: a kernel edited after the build, or a module built for another numpy,
is never imported (the callers then use numba, or numpy, as before). Its results are the
numba kernels' and the numpy twins', bit for bit (tests/test_aot.py).
"""
from __future__ import annotations

import hashlib
import importlib
import importlib.machinery
import importlib.util
import shutil
import sys
import tempfile
import threading
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent  # core/: the module is built here
PREFIX = "_aot_"
# name -> (module, function, argument types as the callers pass them: C-contiguous arrays)
KERNELS = {
    "mix_block": ("core.audio.kernel", "mix_block",
                  ("i8(f4[:,::1], i8, i8[::1], i4[::1], f4[::1], f4[::1], i4[::1], i4[::1], i8, "
                   "i8[::1], i8[::1], f4[:,::1], i1[::1], i4[::1], i8[::1], i8[::1], i4[::1], "
                   "i8[::1], f8[::1], f4[::1], f4[::1], i8[::1], i8, i8, i8)")),
    "sixel_bands": ("core.render.encode.sixel", "_encode_bands", "i8(u1[:,::1], u1[::1])"),
}
# The files whose text the kernels are made of (their helpers, the voice-state layout).
SOURCES = ("audio/kernel.py", "audio/voices.py", "render/encode/sixel.py")

_lock = threading.Lock()
_loaded: dict = {}  # name -> compiled function or None, once looked for
_UNSEEN = object()


def module_name() -> str:
    """The extension's name for these kernel sources, numpy and Python."""
    h = hashlib.sha256()
    for name in SOURCES:
        h.update((HERE / name).read_bytes())
    for name, spec in sorted(KERNELS.items()):
        h.update(repr((name, spec)).encode())
    h.update(f"{np.__version__} {sys.version}".encode())
    return PREFIX + h.hexdigest()[:16]


def load(path: Path) -> dict:
    """The compiled kernels of the extension module in ``path``, by name."""
    name = f"{__package__}.{path.name.split('.')[0]}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"not an extension module: {path}")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return {k: getattr(mod, k) for k in KERNELS}


def kernel(name: str):
    """The compiled kernel ``name`` (a key of ``KERNELS``), or None when the module was
    not built for this source."""
    found_before = _loaded.get(name, _UNSEEN)  # the hot path (every audio block): no lock
    if found_before is not _UNSEEN:
        return found_before
    with _lock:
        if name not in _loaded:
            found: dict = {}
            for suffix in importlib.machinery.EXTENSION_SUFFIXES:
                path = HERE / (module_name() + suffix)
                if path.is_file():
                    try:
                        found = load(path)
                    except (ImportError, OSError, AttributeError):
                        found = {}
                    break
            for k in KERNELS:
                _loaded.setdefault(k, found.get(k))
        return _loaded.get(name)


def build(folder: Path | None = None) -> Path:
    """Compile the kernels into ``folder`` (``core/``, by default), replacing any module
    built for another source. Needs numba and a C compiler; returns the file."""
    from core import lazyjit

    folder = Path(folder or HERE)
    lazyjit.materialize()  # the kernels' helpers as numba functions they can call
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pycc's pending-deprecation notice
        from numba.pycc import CC
    name = module_name()
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        cc = CC(name)
        cc.output_dir = tmp
        cc.verbose = False
        for export, (module, func, signature) in KERNELS.items():
            source = getattr(importlib.import_module(module), func)
            cc.export(export, signature)(getattr(source, "py_func", source))
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            cc.compile()
        built = next(Path(tmp).glob(name + ".*"))
        target = folder / built.name
        for old in folder.glob(PREFIX + "*"):
            if old.name != target.name:
                old.unlink()
        shutil.move(str(built), target)  # a rename within the folder: atomic
    return target
