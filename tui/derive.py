"""Derived data off the UI thread: the sticking (planned limbs) and the drummer's
performance, recomputed after edits.

Edits come in bursts (a key held down), and building a performance takes about half a
second, so requests are debounced and only the newest one is ever computed: a result for
an older revision is still delivered (the app shows it as stale until the newest lands).
A request may be a function that makes the job: it is called here, on the worker thread,
once the burst is over, so the copy of the song and kit a job needs is made once a burst
and off the UI thread, not once a key on it.
"""
from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from core.kit.model import Kit
from core.song.model import Song


@dataclass
class Job:
    revision: int
    kit: Kit
    song: Song


class Deriver:
    """``submit(job)`` from the UI thread; ``on_sticking(revision, strokes)`` and
    ``on_performance(revision, performance)`` are called on the worker thread (the app
    forwards them as messages). ``on_error(revision, exc)`` reports a failure without
    stopping the thread: the next edit may well be derivable."""

    def __init__(self, on_sticking: Callable[[int, list], None],
                 on_performance: Callable[[int, Any], None] | None = None,
                 on_error: Callable[[int, BaseException], None] | None = None,
                 after: Callable[[Job], None] | None = None, debounce_s: float = 0.12,
                 figure: Any | None = None) -> None:
        self.on_sticking = on_sticking
        self.figure = figure  # which humanoid plays (core.motion.figure); None: default
        self.on_performance = on_performance
        self.on_error = on_error
        self.after = after  # extra work per job (the transport's new events)
        self.debounce_s = debounce_s
        self._cond = threading.Condition()
        self._pending: Job | Callable[[], Job] | None = None
        self._submitted_at = 0.0
        self._stop = False
        self._busy = False
        self._thread = threading.Thread(target=self._run, name="derive", daemon=True)
        self._thread.start()

    def submit(self, job: Job | Callable[[], Job]) -> None:
        """A job, or a function returning one (called on the worker thread after the
        debounce; a newer submission replaces an older one before it is called)."""
        with self._cond:
            self._pending = job
            self._submitted_at = time.monotonic()
            self._cond.notify()

    @property
    def idle(self) -> bool:
        with self._cond:
            return self._pending is None and not self._busy

    def stop(self, timeout: float = 2.0) -> None:
        with self._cond:
            self._stop = True
            self._cond.notify_all()
        self._thread.join(timeout)

    def _next(self) -> Job | None:
        """The newest job once the burst is over (made here when it was submitted as a
        function); None when stopped."""
        while True:
            with self._cond:
                while True:
                    while self._pending is None and not self._stop:
                        self._cond.wait()
                    if self._stop:
                        return None
                    quiet = time.monotonic() - self._submitted_at
                    if quiet >= self.debounce_s:
                        job, self._pending = self._pending, None
                        self._busy = True
                        break
                    self._cond.wait(self.debounce_s - quiet)
            if not callable(job):
                return job
            try:
                return job()
            except Exception as exc:  # noqa: BLE001 - reported like a failed derivation
                if self.on_error is not None:
                    self.on_error(-1, exc)
                with self._cond:
                    self._busy = False

    def _run(self) -> None:
        from core.motion.plan import planned_strokes

        while (job := self._next()) is not None:
            try:
                # The same reach-aware plan the performance below plays.
                self.on_sticking(job.revision, planned_strokes(job.kit, job.song,
                                                               figure=self.figure))
                if self.after is not None:
                    self.after(job)
                if self.on_performance is not None and not self._superseded():
                    from core.motion import cached  # read back when played before

                    self.on_performance(job.revision, cached.performance(job.kit, job.song,
                                                                         figure=self.figure))
            except Exception as exc:  # noqa: BLE001 - shown in the status line, thread lives on
                if self.on_error is not None:
                    self.on_error(job.revision, exc)
            finally:
                with self._cond:
                    self._busy = False

    def _superseded(self) -> bool:
        """A newer edit is waiting: skip the slow part, it would be stale at once."""
        with self._cond:
            return self._pending is not None
