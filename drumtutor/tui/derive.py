"""Derived data off the UI thread: the sticking (planned limbs) and the drummer's
performance, recomputed after edits.

Edits come in bursts (a key held down), and building a performance takes about half a
second, so requests are debounced and only the newest one is ever computed: a result for
an older revision is still delivered (the app shows it as stale until the newest lands).
A request may be a function that makes the job: it is called here, on the worker thread,
once the burst is over, so the copy of the song and kit a job needs is made once a burst
and off the UI thread, not once a key on it.

With a ``MotionWorker`` (the app's case) each part is first tried here without numba and
without solving the IK: a performance or reach table already in the disk cache needs
neither. What needs the IK (a new kit or song) is built in the worker's child process
instead, so the IK's seconds of CPU do not compete with the UI thread for the GIL, and the
app never loads numba's ~100 MiB when the kernels were not compiled ahead of time.
"""
from __future__ import annotations

import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from drumtutor.core.kit.model import Kit
from drumtutor.core.motion.plan import kit_geometry_key
from drumtutor.core.song.model import Song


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
                 figure: Any | None = None, worker: Any | None = None,
                 on_seating: Callable[[int, Any], None] | None = None) -> None:
        self.on_sticking = on_sticking
        # ``on_seating(revision, advice)``: drumtutor.core.motion.seat_advice.SeatAdvice,
        # once for each kit geometry (the throne or a part moved), after the performance.
        self.on_seating = on_seating
        self._seated_for: tuple | None = None
        self.figure = figure  # which humanoid plays (drumtutor.core.motion.figure); None: default
        self.worker = worker  # drumtutor.core.motion.worker.MotionWorker, or None: all done here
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
        if self.worker is not None:
            self.worker.close()  # a build in progress ends: its answer would be dropped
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

    def _here_or_in_worker(self, kind: str, job: Job):
        """``planned_strokes`` or the (cached) performance for the job: in this process
        when that needs no numba or there is no worker, else in the worker's child."""
        from drumtutor.core.compiled.lazyjit import NeedsNumba, without_numba
        from drumtutor.core.ik.solver import IKNotHere, without_ik
        from drumtutor.core.motion.worker import WorkerUnavailable, build

        if self.worker is None:
            return build(kind, job.kit, job.song, self.figure)
        try:
            with without_numba(), without_ik():
                return build(kind, job.kit, job.song, self.figure)
        except (NeedsNumba, IKNotHere):
            ask = getattr(self.worker, kind)  # sticking, performance or seating
            try:
                return ask(job.kit, job.song)
            except WorkerUnavailable:
                if self._stopping():
                    raise
                return build(kind, job.kit, job.song, self.figure)  # no child: here then

    def _seating(self, job: Job):
        """The seating's advice, from the worker's child where there is one: the seat
        fitting and its collision model would bring numba into the app's process."""
        from drumtutor.core.motion.worker import WorkerUnavailable, build

        if self.worker is not None:
            try:
                return self.worker.seating(job.kit, job.song)
            except WorkerUnavailable:
                if self._stopping():
                    raise
        return build("seating", job.kit, job.song, self.figure)

    def _run(self) -> None:
        while (job := self._next()) is not None:
            try:
                # The same reach-aware plan the performance below plays.
                self.on_sticking(job.revision, self._here_or_in_worker("sticking", job))
                if self.after is not None:
                    self.after(job)
                if self.on_performance is not None and not self._superseded():
                    # read back from the disk cache when played before
                    self.on_performance(job.revision,
                                        self._here_or_in_worker("performance", job))
                if self.on_seating is not None and not self._superseded():
                    key = kit_geometry_key(job.kit)
                    if key != self._seated_for:
                        self._seated_for = key
                        self.on_seating(job.revision, self._seating(job))
            except Exception as exc:  # noqa: BLE001 - shown in the status line, thread lives on
                if self.on_error is not None:
                    self.on_error(job.revision, exc)
            finally:
                with self._cond:
                    self._busy = False

    def _stopping(self) -> bool:
        with self._cond:
            return self._stop

    def _superseded(self) -> bool:
        """A newer edit is waiting: skip the slow part, it would be stale at once."""
        with self._cond:
            return self._pending is not None
