"""A yes/no that holds on one thread only, raised for the length of a ``with`` block.

The app's derive thread uses two (``drumtutor.core.compiled.lazyjit.without_numba``,
``drumtutor.core.ik.solver.without_ik``) to try work that may need numba or the IK without doing
either there, while other threads (the IK child's builder, tests) go on as usual.
"""
from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager


class ThreadFlag:
    def __init__(self) -> None:
        self._local = threading.local()

    @property
    def raised(self) -> bool:
        """Raised on the calling thread."""
        return getattr(self._local, "raised", False)

    @contextmanager
    def held(self) -> Iterator[None]:
        """Raised on this thread while inside (nested blocks restore what was before)."""
        before = self.raised
        self._local.raised = True
        try:
            yield
        finally:
            self._local.raised = before
