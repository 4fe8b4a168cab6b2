"""The live stream's mixing kernel compiled ahead of time: a small extension module that
needs no numba when it runs.

The live stream needs a compiled kernel: numpy's mixer is exact but makes hundreds of
calls a block, and while the UI thread is busy each waits for the GIL (measured, a dense
32-voice song against a busy Python thread: numpy 251 ms median per 30 ms block, the
compiled kernel 0.2 ms). Loading numba for it costs ~100 MiB for as long as the app runs
(docs/decisions/0013). numba's ``pycc`` compiles the same Python function, with the same
types, into an ordinary extension module (~0.7 MB, +0.2 MiB when imported); ``make
setup`` builds it (``scripts/precompile.py``), a C compiler being needed then only.

The module's name carries a hash of the kernel's source, the voice-state layout, the
signature, numpy's and Python's versions: a kernel edited after the build, or a module
built for another numpy, is never imported (the mixer then loads numba as before). The
samples are the numba kernel's and the numpy mixer's, bit for bit (tests/audio).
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

HERE = Path(__file__).resolve().parent
# mix_block's argument types, as core.audio.mixer.Mixer passes them (C-contiguous arrays).
SIGNATURE = ("i8(f4[:,::1], i8, i8[::1], i4[::1], f4[::1], f4[::1], i4[::1], i4[::1], i8, "
             "i8[::1], i8[::1], f4[:,::1], i1[::1], i4[::1], i8[::1], i8[::1], i4[::1], "
             "i8[::1], f8[::1], f4[::1], f4[::1], i8[::1], i8, i8, i8)")
PREFIX = "_mix_aot_"

_lock = threading.Lock()
_loaded: list = []  # [mix_block or None] once looked for


def module_name() -> str:
    """The extension's name for this kernel source, numpy and Python."""
    h = hashlib.sha256()
    for name in ("kernel.py", "voices.py"):
        h.update((HERE / name).read_bytes())
    h.update(SIGNATURE.encode())
    h.update(f"{np.__version__} {sys.version}".encode())
    return PREFIX + h.hexdigest()[:16]


def load(path: Path):
    """``mix_block`` of the extension module in ``path``."""
    name = f"{__package__}.{path.name.split('.')[0]}"
    spec = importlib.util.spec_from_file_location(name, path)
    if spec is None or spec.loader is None:
        raise ImportError(f"not an extension module: {path}")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.mix_block


def kernel():
    """The compiled ``mix_block``, or None when it was not built for this source."""
    with _lock:
        if not _loaded:
            found = None
            for suffix in importlib.machinery.EXTENSION_SUFFIXES:
                path = HERE / (module_name() + suffix)
                if path.is_file():
                    try:
                        found = load(path)
                    except (ImportError, OSError, AttributeError):
                        found = None
                    break
            _loaded.append(found)
        return _loaded[0]


def build(folder: Path | None = None) -> Path:
    """Compile the kernel into ``folder`` (this package's, by default), replacing any
    module built for another source. Needs numba and a C compiler; returns the file."""
    from core import lazyjit
    from core.audio import kernel as source

    folder = Path(folder or HERE)
    lazyjit.materialize()  # the kernel's helpers as numba functions it can call
    name = module_name()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # pycc's pending-deprecation notice
        from numba.pycc import CC
    with tempfile.TemporaryDirectory(dir=folder) as tmp:
        cc = CC(name)
        cc.output_dir = tmp
        cc.verbose = False
        cc.export("mix_block", SIGNATURE)(source.mix_block.py_func)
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
