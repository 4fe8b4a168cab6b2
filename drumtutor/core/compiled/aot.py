"""The kernels the app and its IK run, compiled ahead of time into one small extension
module that needs no numba when it runs: the live stream's mixer, the sixel band encoder,
and the IK solver with the forward kinematics and collision kernels that building a
drummer's performance calls.

They must be compiled code. numpy's mixer is exact but makes hundreds of calls a block,
and while the UI thread is busy each waits for the GIL (a dense 32-voice song against a
busy Python thread: numpy 251 ms median per 30 ms block, a compiled kernel 0.2 ms); the
sixel encoder's numpy twin takes ~20 ms a busy 640x360 frame against ~3 ms; the IK solver
has no numpy twin at all. Loading numba for them costs ~100 MiB for as long as a process
runs and, with its cache empty, ~30 s of compiling the IK before the first drummer
(docs/decisions/0013). numba's ``pycc`` compiles the same Python functions, with fixed
argument types, into an ordinary extension module; ``make setup`` builds it
(``scripts/precompile.py``), a C compiler being needed then only.

The module's name carries a hash of the kernels' sources, the signatures, numpy's and
Python's versions: a kernel edited after the build, or a module built for another numpy,
is never imported (the callers then use numba, or numpy, as before). Its results are the
numba kernels' and the numpy twins', bit for bit (tests/test_aot.py).

A compiled function trusts its arguments' types (a float32 array where it expects float64
is read as garbage, or crashes the process), so each is called through ``Checked``: the
arguments are compared with the declared signature first, and a call that does not match
goes to the numba kernel instead, with a warning.
"""
from __future__ import annotations

import hashlib
import importlib
import importlib.machinery
import importlib.util
import os
import shutil
import sys
import tempfile
import threading
import warnings
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent  # drumtutor/core/compiled/: the module is built here
CORE = HERE.parent  # drumtutor/core/: SOURCES are named from here
PREFIX = "_aot_"
# name -> (module, function, argument types as the callers pass them: C-contiguous arrays).
# Each is the one signature numba compiles for these callers (scripts/precompile.py's
# workload); tests/test_aot.py runs the app's work through them with numba forbidden.
_J3 = "f8[:,::1]"  # (J, 3) angles, offsets, limits; (3, 3) rotations
KERNELS = {
    "mix_block": ("drumtutor.core.audio.kernel", "mix_block",
                  ("i8(f4[:,::1], i8, i8[::1], i4[::1], f4[::1], f4[::1], i4[::1], i4[::1], i8, "
                   "i8[::1], i8[::1], f4[:,::1], i1[::1], i4[::1], i8[::1], i8[::1], i4[::1], "
                   "i8[::1], f8[::1], f4[::1], f4[::1], i8[::1], i8, i8, i8)")),
    "sixel_bands": ("drumtutor.core.render.encode.sixel", "_encode_bands", "i8(u1[:,::1], u1[::1])"),
    "solve_frames": ("drumtutor.core.ik.solver", "_solve_frames",
                     (f"i8(i8, i4[::1], {_J3}, {_J3}, {_J3}, {_J3}, {_J3}, f8[::1], i4[:,::1], "
                      f"i4[::1], {_J3}, {_J3}, f8[::1], f8[::1], f8[:,:,::1], f8[:,:,::1], "
                      f"{_J3}, {_J3}, i4[::1], b1, f8, f8, i8, b1, f8, f8, i8, i8, "
                      "f8[:,:,::1], f8[:,:,::1])")),
    "fk_all": ("drumtutor.core.ik.fk", "fk_all",
               f"void(i4[::1], {_J3}, {_J3}, {_J3}, f8[::1], {_J3}, f8[:,:,::1])"),
    "fk_many": ("drumtutor.core.motion.collide", "_fk_many",
                (f"void(i4[::1], {_J3}, f8[:,:,::1], {_J3}, f8[::1], f8[:,:,::1], "
                 "f8[:,:,:,::1])")),
    "body_ends": ("drumtutor.core.motion.collide", "_body_ends",
                  (f"void(i4[::1], {_J3}, f8[:,:,::1], {_J3}, f8[::1], i4[:,::1], "
                   "f8[:,:,::1], f8[:,:,::1], f8[:,:,::1])")),
    "group_max": ("drumtutor.core.motion.collide", "_group_max",
                  "void(f4[:,::1], i8[::1], i8[::1], f4[:,::1], i8[:,::1])"),
    "penetrations": ("drumtutor.core.motion.collide", "_penetrations",
                     ("void(f8[:,:,::1], f8[:,:,::1], f8[::1], i4[::1], i4[:,::1], i1[::1], "
                      "i1[::1], f8[:,::1], f8[:,::1], f8[::1], f8[::1], i4[::1], f8[:,::1], "
                      "f8[:,::1], i4[:,::1], f8[:,::1], f4[:,::1])")),
}
# The files whose text the kernels are made of (their helpers, the voice-state layout).
SOURCES = ("audio/kernel.py", "audio/voices.py", "render/encode/sixel.py", "ik/solver.py",
           "ik/ccd.py", "ik/dls.py", "ik/chainops.py", "ik/fk.py", "motion/collide.py")

_DTYPES = {"f4": np.float32, "f8": np.float64, "i1": np.int8, "i4": np.int32,
           "i8": np.int64, "u1": np.uint8, "b1": np.bool_}
_SCALARS = {"i8": (int, np.integer), "f8": (float, int, np.floating, np.integer),
            "b1": (bool, np.bool_)}


def _arguments(signature: str) -> list[tuple[str, int]]:
    """``"i8(f4[:,::1], i8)"`` -> [("f4", 2), ("i8", 0)]: each argument's type code and
    its number of dimensions (0 for a scalar)."""
    inner = signature[signature.index("(") + 1:signature.rindex(")")]
    args, depth, start = [], 0, 0
    for i, ch in enumerate(inner + ","):
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        elif ch == "," and depth == 0:
            text = inner[start:i].strip()
            code, _, dims = text.partition("[")
            args.append((code, dims.count(":") - 1 if dims else 0))
            start = i + 1
    return args


class Checked:
    """A compiled kernel called only with the argument types it was compiled for: any
    other call goes to the numba kernel of the same source (warned once)."""

    def __init__(self, name: str, compiled) -> None:
        self.name = name
        self.compiled = compiled
        self._args = [(_DTYPES[code], nd) if nd else (None, _SCALARS[code])
                      for code, nd in _arguments(KERNELS[name][2])]
        self._warned = False

    def mismatch(self, args: tuple) -> str | None:
        """Why ``args`` cannot go to the compiled kernel; None when they can."""
        if len(args) != len(self._args):
            return f"{len(args)} arguments, not {len(self._args)}"
        for i, (a, (dtype, want)) in enumerate(zip(args, self._args)):
            if dtype is None:
                if not isinstance(a, want) or (isinstance(a, bool) and want[0] is not bool):
                    return f"argument {i} is {type(a).__name__}"
            elif not (type(a) is np.ndarray and a.dtype == dtype and a.ndim == want
                      and a.flags.c_contiguous):
                what = (f"{a.dtype}[{a.ndim}d{'' if a.flags.c_contiguous else ', strided'}]"
                        if isinstance(a, np.ndarray) else type(a).__name__)
                return f"argument {i} is {what}, not {np.dtype(dtype)}[{want}d]"
        return None

    def __call__(self, *args):
        why = self.mismatch(args)
        if why is None:
            return self.compiled(*args)
        if not self._warned:
            self._warned = True
            warnings.warn(f"drumtutor.core.compiled.aot: {self.name} called with {why}; using numba instead",
                          RuntimeWarning, stacklevel=2)
        module, func, _ = KERNELS[self.name]
        return getattr(importlib.import_module(module), func)(*args)


_lock = threading.Lock()
_loaded: dict = {}  # name -> compiled function or None, once looked for
_UNSEEN = object()


def module_name() -> str:
    """The extension's name for these kernel sources, numpy and Python."""
    h = hashlib.sha256()
    for name in SOURCES:
        h.update((CORE / name).read_bytes())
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
    return {k: Checked(k, getattr(mod, k)) for k in KERNELS}


def disabled() -> bool:
    """``DRUMTUTOR_AOT=off``: the module is not used (numba's kernels are, as on a machine
    without a C compiler): how ``scripts/precompile.py`` is tested to fill numba's cache."""
    return os.environ.get("DRUMTUTOR_AOT", "").lower() == "off"


def kernel(name: str):
    """The compiled kernel ``name`` (a key of ``KERNELS``, a ``Checked``), or None when
    the module was not built for this source."""
    found_before = _loaded.get(name, _UNSEEN)  # the hot path (every audio block): no lock
    if found_before is not _UNSEEN:
        return found_before
    with _lock:
        if name not in _loaded:
            found: dict = {}
            for suffix in (() if disabled() else importlib.machinery.EXTENSION_SUFFIXES):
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


def compiled_or_loaded(name: str, numba_kernel):
    """What to call for kernel ``name``: the one compiled ahead of time, else numba's
    ``numba_kernel`` once numba is loaded; None when neither is there (the caller's numpy
    twin gives the same numbers without loading numba)."""
    compiled = kernel(name)
    if compiled is not None:
        return compiled
    from drumtutor.core.compiled import lazyjit

    return numba_kernel if lazyjit.loaded() else None


def build(folder: Path | None = None) -> Path:
    """Compile the kernels into ``folder`` (``drumtutor/core/compiled/``, by default), replacing any module
    built for another source. Needs numba and a C compiler; returns the file."""
    from drumtutor.core.compiled import lazyjit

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
        return install(next(Path(tmp).glob(name + ".*")), folder)


def install(built: Path, folder: Path) -> Path:
    """Move the module ``built`` into ``folder`` (a rename: whoever imports it meanwhile
    finds the old file or the new one), then remove the modules built for other sources."""
    target = folder / built.name
    shutil.move(str(built), target)
    for old in folder.glob(PREFIX + "*"):
        if old.name != target.name:
            old.unlink()
    return target
