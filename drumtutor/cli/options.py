"""Checks of the numeric options every command shares, before any work starts: a NaN,
an infinity, a zero tempo or a billion loops is refused as ``FILE: --option: message``
(exit 1), the same form as a bad file."""
from __future__ import annotations

import math

from drumtutor.core.base import limits
from drumtutor.core.base.errors import DrumtutorError

_FILE_ARGS = ("song", "source", "file", "kit", "files", "path")


def subject_file(args) -> str | None:
    """The file a command works on, to start its error lines with."""
    for name in _FILE_ARGS:
        v = getattr(args, name, None)
        if isinstance(v, list):
            v = v[0] if v else None
        if v is not None:
            return str(v)
    return None


def _bad(args, option: str, message: str) -> DrumtutorError:
    return DrumtutorError(message, subject_file(args), option)


def _number(args, name: str, option: str, lo: float, hi: float, lo_open: bool = False) -> None:
    v = getattr(args, name, None)
    if v is None:
        return
    finite = math.isfinite(v)
    if finite and (lo < v or (v == lo and not lo_open)) and v <= hi:
        return
    span = f"{lo:g}..{hi:g}"
    if lo_open:
        want = "positive" if lo == 0 else f"> {lo:g}"
        if finite and v > hi:
            want = f"at most {hi:g}"
    elif lo == 0:
        want = ">= 0" if not finite or v < lo else f"at most {hi:g}"
    else:
        want = span
    # the house form: FILE: --option VALUE: must be ...
    shown = str(v) if isinstance(v, int) else f"{v:g}"
    raise _bad(args, f"{option} {shown}", f"must be {want}")


def check_options(args) -> None:
    from drumtutor.core.song.model import TEMPO_RANGE

    _number(args, "tempo", "--tempo", TEMPO_RANGE[0], TEMPO_RANGE[1])
    _number(args, "loops", "--loops", 1, limits.MAX_LOOPS)
    _number(args, "block", "--block", 1, limits.MAX_BLOCKS)
    _number(args, "seconds", "--seconds", 0, limits.MAX_VIDEO_SECONDS, lo_open=True)
    _number(args, "at", "--at", 0, limits.MAX_SNAPSHOT_AT)
    _number(args, "zoom", "--zoom", 0, 100, lo_open=True)
    _number(args, "msaa", "--msaa", 0, 16)
    orbit = getattr(args, "orbit", None)
    if isinstance(orbit, str):
        try:
            values = [float(v) for v in orbit.split(",")]
        except ValueError:
            values = []
        if len(values) == 2 and not all(math.isfinite(v) and abs(v) <= 3600 for v in values):
            raise _bad(args, f"--orbit {orbit}", "degrees must be finite numbers")
