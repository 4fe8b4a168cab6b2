"""``njit`` that imports numba only when a compiled kernel is first called.

Importing numba costs ~0.2 s of CPU and ~90 MiB of memory, and loading its first kernel
from the on-disk cache another ~0.2 s: more than ``drumtutor timeline`` or a warm
``check-motion`` need in all (docs/decisions/0013). Modules that hold kernels write
``from drumtutor.core.compiled.lazyjit import njit`` instead of ``from numba import njit``; the decorated
function stays a plain Python function wrapped in a ``LazyKernel`` until something calls
it. The first call of *any* lazy kernel compiles them all (``numba.njit`` with the same
options, so the cache on disk is the same as before) and puts the real dispatchers in
place of the wrappers in every module that holds one, so kernels that call each other are
compiled against real dispatchers, and later calls from Python go straight to numba.

``loaded()`` says whether that has happened: callers with a numpy path of their own take
it while numba is not loaded (``drumtutor.core.motion.collide``), so a process that does not need
the IK never pays for numba.

``without_numba()`` marks a stretch of work on one thread that must not load numba: a
kernel's first call raises ``NeedsNumba`` there instead. The app tries its derived work
that way and hands what needs the IK to a child process (``drumtutor.core.motion.worker``), so the
app itself never holds numba's ~100 MiB.
"""
from __future__ import annotations

import sys
import threading
from contextlib import contextmanager

from drumtutor.core.base.threadflag import ThreadFlag

_PENDING: list[LazyKernel] = []
_LOCK = threading.RLock()
_LOADED = False


_FORBIDDEN = ThreadFlag()  # without_numba(): on this thread, kernels may not load numba


class NeedsNumba(RuntimeError):
    """A kernel was called inside ``without_numba()`` before numba was loaded."""


@contextmanager
def without_numba():
    """On this thread, while inside: a kernel's first call raises ``NeedsNumba`` rather
    than import numba (once numba is loaded, kernels simply run)."""
    with _FORBIDDEN.held():
        yield


class LazyKernel:
    """A kernel not compiled yet: calling it compiles every pending kernel first."""

    def __init__(self, func, options: dict) -> None:
        self.py_func = func
        self.options = options
        self.real = None
        self.__name__ = func.__name__
        self.__qualname__ = func.__qualname__
        self.__module__ = func.__module__
        self.__doc__ = func.__doc__

    def __call__(self, *args, **kwargs):
        if self.real is None:
            if _FORBIDDEN.raised and not _LOADED:
                raise NeedsNumba(f"{self.__qualname__} needs numba")
            materialize()
        return self.real(*args, **kwargs)

    def __repr__(self) -> str:
        state = "compiled" if self.real is not None else "not loaded"
        return f"<lazy kernel {self.__module__}.{self.__qualname__} ({state})>"


def njit(func=None, **options):
    """``@njit``, ``@njit(cache=True, ...)``: as numba's, loaded on the first call."""
    def wrap(f):
        k = LazyKernel(f, options)
        with _LOCK:
            if _LOADED:
                # numba is in already: the dispatcher itself, as numba's njit returns it
                # (the module's global is only bound after this returns, so replacing it
                # "everywhere" now would miss it, and kernels calling it would not type).
                _compile(k)
                return k.real
            _PENDING.append(k)
        return k

    return wrap(func) if func is not None else wrap


def loaded() -> bool:
    """Whether numba has been imported and the kernels put in place."""
    return _LOADED


def _compile(k: LazyKernel) -> None:
    import numba

    k.real = numba.njit(**k.options)(k.py_func)


def materialize() -> None:
    """Import numba and replace every pending kernel by its numba dispatcher (compiled
    lazily by numba itself, or loaded from its cache, at each one's first call)."""
    global _LOADED
    with _LOCK:
        if _LOADED:
            return
        pending = list(_PENDING)
        # In definition order: a kernel is defined after those it calls, so by the time
        # numba types a caller the callees' module globals are real dispatchers.
        for k in pending:
            _compile(k)
        _replace_everywhere({id(k): k for k in pending})
        _PENDING.clear()
        _LOADED = True


def _replace_everywhere(kernels: dict[int, LazyKernel]) -> None:
    """Module globals that hold a wrapper now hold its dispatcher (numba resolves a
    kernel's callees from its module's globals when it compiles it)."""
    for mod in list(sys.modules.values()):
        d = getattr(mod, "__dict__", None)
        if not isinstance(d, dict):
            continue
        for name, v in list(d.items()):
            if type(v) is LazyKernel and id(v) in kernels:
                d[name] = v.real
