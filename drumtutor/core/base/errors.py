"""Errors shown to the user as one line: ``FILE: where: message``."""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path


class DrumtutorError(Exception):
    """Base of every error the user may see. ``str()`` is the one-line form."""

    def __init__(self, message: str, file: str | Path | None = None, where: str | None = None):
        super().__init__(message)
        self.message = message
        self.file = str(file) if file is not None else None
        self.where = where

    def __str__(self) -> str:
        parts = [p for p in (self.file, self.where) if p]
        return one_line(": ".join([*parts, self.message]))


_CONTROL = re.compile(r"[\x00-\x1f\x7f\u2028\u2029]")


def one_line(text: str) -> str:
    """``text`` with newlines and other control characters escaped (``\\n``, ``\\x1b``): an
    error is one line whatever the user's data holds, and cannot drive the terminal."""
    def esc(m: re.Match) -> str:
        c = m.group()
        return {"\n": "\\n", "\r": "\\r", "\t": "\\t"}.get(c) or f"\\x{ord(c):02x}" \
            if ord(c) < 0x100 else f"\\u{ord(c):04x}"
    return _CONTROL.sub(esc, text)


def from_exception(exc: BaseException, file=None, where: str | None = None,
                   kind: type[DrumtutorError] | None = None) -> DrumtutorError:
    """Any exception as the project's error type (for readers that call other libraries:
    MIDI, XML, sound decoders). An ``OSError`` says its reason; anything else its text."""
    kind = kind or DrumtutorError
    if isinstance(exc, DrumtutorError):
        return exc
    if isinstance(exc, OSError):
        reason = exc.strerror or str(exc)
        return kind(f"cannot read: {reason}", file or exc.filename, where)
    if isinstance(exc, MemoryError):
        return kind("too large to read (out of memory)", file, where)
    text = str(exc) or type(exc).__name__
    return kind(text, file, where)


class KitError(DrumtutorError):
    """A kit file or a kit edit is invalid."""


class SongError(DrumtutorError):
    """A song file or a song edit is invalid."""


class HanimError(DrumtutorError):
    """A humanoid (VRML97 / H-Anim) file is invalid."""


class AudioError(DrumtutorError):
    """A sound file cannot be loaded or played."""


class FileProblems(DrumtutorError):
    """A file with problems: ``problems`` holds every one, ``str()`` gives the first."""

    def __init__(self, problems: list[DrumtutorError]):
        first = problems[0]
        super().__init__(first.message, first.file, first.where)
        self.problems = problems


@dataclass
class Problems:
    """Collects every problem found while loading a file, so all are reported at once."""

    file: str
    items: list[DrumtutorError] = field(default_factory=list)
    warnings: list[DrumtutorError] = field(default_factory=list)

    def add(self, where: str, message: str, kind: type[DrumtutorError] = DrumtutorError) -> None:
        self.items.append(kind(message, self.file, where))

    def warn(self, where: str, message: str) -> None:
        self.warnings.append(DrumtutorError(message, self.file, where))

    def __bool__(self) -> bool:
        return bool(self.items)
