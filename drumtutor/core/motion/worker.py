"""The sticking and the drummer's performance built in a short-lived child process.

Building either for a kit or song not seen before needs the IK, whose compiled kernels
bring numba into the process: ~100 MiB that stay until it exits (docs/decisions/0013).
The app hands that work here instead, so the app itself stays small: a child is started
at the first request, answers requests one at a time, and exits after ``idle_s`` seconds
without one (or as soon as the app is gone: its standard input closes). Its results are
the ones the same calls give in the app's own process, array for array, and it keeps
performances in the disk cache (``drumtutor.core.motion.cached``) as the app would.

The protocol is length-prefixed frames on the child's standard input and output. A
request carries everything it needs (kit, song, figure), so a child that exited between
two requests is simply started again. Objects go through ``drumtutor.core.base.diskcache``'s pickler both
ways: the answer names the request's kit, song, parts, hit points and figure instead of
holding copies, and the asking side binds those names to its own objects, so a returned
performance refers to the kit the app holds. Either side builds only numpy arrays and
drumtutor's own classes from what it reads.
"""
from __future__ import annotations

import os
import select
import struct
import subprocess
import sys
import threading
from pathlib import Path

from drumtutor.core.base import diskcache
from drumtutor.core.motion import cached  # light: kit and song models (the motion loads when built)

IDLE_S = 20.0  # a child waits this long for the next request, then exits
MAX_FRAME = 256 << 20
_HEADER = struct.Struct(">Q")


class WorkerError(RuntimeError):
    """The child could not do what was asked (its message)."""


class WorkerUnavailable(WorkerError):
    """No child could be started, or it died before answering (twice), or it was closed:
    the caller may do the work itself."""


# ---- framing (both sides) ------------------------------------------------------------------
def _read_exact(fd: int, n: int) -> bytes | None:
    parts, got = [], 0
    while got < n:
        chunk = os.read(fd, min(n - got, 1 << 20))
        if not chunk:
            return None
        parts.append(chunk)
        got += len(chunk)
    return b"".join(parts)


def read_frame(fd: int) -> bytes | None:
    """One frame's bytes; None at end of stream."""
    head = _read_exact(fd, _HEADER.size)
    if head is None:
        return None
    (n,) = _HEADER.unpack(head)
    if n > MAX_FRAME:
        raise WorkerError(f"a frame of {n} bytes is over the limit")
    return _read_exact(fd, n)


def write_frame(fd: int, data: bytes) -> None:
    view = memoryview(_HEADER.pack(len(data)) + data)
    while view:
        view = view[os.write(fd, view):]


def build(kind: str, kit, song, figure):
    """What a request of ``kind`` asks for, built in this process: "sticking" (the
    reach-aware plan), "performance" (read back from the disk cache when it is there) or
    "seating" (where the legs cannot clear the kit, what to change: seat_advice)."""
    from drumtutor.core.motion.plan import planned_strokes

    if kind == "sticking":
        return planned_strokes(kit, song, figure=figure)
    if kind == "performance":
        return cached.performance(kit, song, figure=figure)
    if kind == "seating":
        from drumtutor.core.motion.figure import default_figure
        from drumtutor.core.motion.seat_advice import advise

        return advise(kit, figure or default_figure())
    raise ValueError(f"unknown request {kind!r}")


# ---- the child ---------------------------------------------------------------------------
def _answer(request) -> tuple[str, bytes | str]:
    kind, kit, song, figure = request
    return "ok", diskcache.dumps(build(kind, kit, song, figure), cached.refs(kit, song, figure))


def main(idle_s: float = IDLE_S) -> None:
    """The child's loop: a request in, an answer out, until idle or the input closes."""
    try:
        os.nice(4)  # background work: the app's keys and sound come first
    except OSError:
        pass
    rfd = sys.stdin.fileno()
    wfd = os.dup(sys.stdout.fileno())
    os.dup2(sys.stderr.fileno(), sys.stdout.fileno())  # a stray print cannot break a frame
    while True:
        ready, _, _ = select.select([rfd], [], [], idle_s)
        if not ready:
            return
        data = read_frame(rfd)
        if data is None:
            return
        try:
            answer = _answer(diskcache.loads(data))
        except Exception as exc:  # noqa: BLE001 - said to the app, which shows it
            answer = ("error", f"{type(exc).__name__}: {exc}")
        write_frame(wfd, diskcache.dumps(answer))


# ---- the app's side ------------------------------------------------------------------------
class MotionWorker:
    """``sticking(kit, song)`` and ``performance(kit, song)`` computed in a child process
    (started when needed, gone when idle). One request at a time; thread-safe."""

    def __init__(self, figure=None, idle_s: float = IDLE_S) -> None:
        self.figure = figure  # drumtutor.core.motion.figure.Figure; None: the default drummer
        self.idle_s = idle_s
        self._proc: subprocess.Popen | None = None
        self._lock = threading.Lock()
        self._closed = False
        self.started = 0  # children started so far (tests, the benchmark)

    @property
    def pid(self) -> int | None:
        proc = self._proc
        return proc.pid if proc is not None and proc.poll() is None else None

    def sticking(self, kit, song) -> list:
        return self._ask("sticking", kit, song)

    def performance(self, kit, song):
        return self._ask("performance", kit, song)

    def seating(self, kit, song):
        return self._ask("seating", kit, song)

    def close(self) -> None:
        """Stop the child; a request in progress fails (``WorkerError``), later ones too."""
        self._closed = True
        proc = self._proc
        if proc is not None and proc.poll() is None:
            proc.terminate()  # ends a build in progress: the asker's read sees the end
        with self._lock:
            self._stop()

    def _start(self) -> subprocess.Popen:
        root = Path(__file__).resolve().parents[2]  # the folder that holds ``core``
        code = (f"import sys; sys.path.insert(0, {str(root)!r}); "
                f"from drumtutor.core.motion.worker import main; main({float(self.idle_s)!r})")
        # -I: no user site, no PYTHON* variables, not the current folder on the path (a
        # drumtutor/core/ planted there is not imported); a session of its own: the terminal's
        # signals are the app's, and the child ends when its input closes.
        proc = subprocess.Popen([sys.executable, "-I", "-c", code], stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                                close_fds=True, start_new_session=True)
        self.started += 1
        # Reaped as soon as it exits (idle, or killed): no zombie waits for the next request.
        threading.Thread(target=proc.wait, name="motion-worker-reaper", daemon=True).start()
        return proc

    def _stop(self) -> None:
        proc, self._proc = self._proc, None
        if proc is None:
            return
        for pipe in (proc.stdin, proc.stdout):
            try:
                pipe.close()
            except OSError:
                pass
        if proc.poll() is None:
            proc.terminate()
        try:
            proc.wait(2)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()

    def _ask(self, kind: str, kit, song):
        request = diskcache.dumps((kind, kit, song, self.figure))
        with self._lock:
            for _attempt in range(2):  # a child that just went idle and exited: once more
                if self._closed:
                    raise WorkerUnavailable("the motion worker was closed")
                if self._proc is None or self._proc.poll() is not None:
                    self._stop()
                    try:
                        self._proc = self._start()
                    except OSError as exc:
                        raise WorkerUnavailable(f"cannot start the motion worker: {exc}") from None
                proc = self._proc
                try:
                    write_frame(proc.stdin.fileno(), request)
                    data = read_frame(proc.stdout.fileno())
                except (OSError, ValueError):  # a closed pipe: the child is gone
                    data = None
                if data is not None:
                    break
                self._stop()
            else:
                raise WorkerUnavailable("the motion worker stopped before answering")
        status, value = diskcache.loads(data)
        if status != "ok":
            raise WorkerError(value)
        return diskcache.loads(value, cached.refs(kit, song, self.figure))
