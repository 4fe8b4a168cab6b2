"""Keep Python's full garbage collections short while the app runs.

A full (generation 2) collection walks every container object the process holds; after a
start that is Textual's widgets and styles, the kit, the drummer's figure and performance,
about 70-80 ms of the UI thread on this machine, every few seconds while playing (every
step allocates strips and segments). A key pressed then waits that long. Once the app is
set up, those objects live until it exits, so they are moved out of the collector's
sight (``gc.freeze``, after one last collection): later full collections walk only what
was made since. Done once: an object frozen and later dropped is still freed by its
reference count; only a reference cycle among frozen objects would stay, and the startup
objects are not dropped.
"""
from __future__ import annotations

import gc

_frozen = False


def frozen() -> bool:
    """The startup objects are frozen already (nothing more to schedule)."""
    return _frozen


def freeze_startup_objects() -> bool:
    """Collect once, then freeze every object alive now; True the first time only."""
    global _frozen
    if _frozen:
        return False
    _frozen = True
    gc.collect()
    gc.freeze()
    return True
