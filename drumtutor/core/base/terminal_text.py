"""Text from files (song titles, part names, file names) made safe to print on a terminal.

A song title is the user's data, and songs travel: ``\\x1b]0;...`` in a title would retitle
the window, ``\\x1b[2J`` clear it, a C1 ``\\x9b`` start a control sequence on terminals that
take 8-bit controls, U+202E turn the rest of the line around. So every character that
controls instead of showing is written as its escape (``\\x1b``, ``\\x9b``, ``\\u202e``):
still readable, never obeyed. Newlines and tabs between lines are kept where the caller
prints several lines (``keep``).

``shown`` is the one function for it; ``Shown`` is a text stream that passes everything
through ``shown`` (the command line's stdout and stderr).
"""
from __future__ import annotations

import re
from typing import TextIO

# C0 and DEL, C1, the line and paragraph separators, and the bidirectional controls
# (embeddings, overrides, isolates, marks).
_CONTROLS = "\x00-\x1f\x7f\x80-\x9f\u2028\u2029\u200e\u200f\u202a-\u202e\u2066-\u2069\u061c"
_NAMED = {"\n": "\\n", "\r": "\\r", "\t": "\\t"}


def _escape(c: str) -> str:
    return _NAMED.get(c) or (f"\\x{ord(c):02x}" if ord(c) < 0x100 else f"\\u{ord(c):04x}")


def _pattern(keep: str) -> re.Pattern:
    if not keep:
        return re.compile(f"[{_CONTROLS}]")
    return re.compile(f"(?![{re.escape(keep)}])[{_CONTROLS}]")


_PATTERNS: dict[str, re.Pattern] = {}


def shown(text: str, keep: str = "") -> str:
    """``text`` with every control character escaped but those in ``keep`` (e.g. "\\n")."""
    pat = _PATTERNS.get(keep)
    if pat is None:
        pat = _PATTERNS[keep] = _pattern(keep)
    return pat.sub(lambda m: _escape(m.group()), text)


class Shown:
    """A text stream writing through ``shown``: what a command prints cannot drive the
    terminal, whatever titles and names it holds. ``keep``: the controls printed as they
    are (newlines; a progress bar's carriage return). Anything else (``fileno``, ``flush``,
    ``isatty``, ``buffer``) is the wrapped stream's."""

    def __init__(self, stream: TextIO, keep: str = "\n\t"):
        self._stream = stream
        self._keep = keep

    def write(self, text: str) -> int:
        self._stream.write(shown(text, self._keep))
        return len(text)

    def writelines(self, lines) -> None:
        for line in lines:
            self.write(line)

    def __getattr__(self, name: str):
        return getattr(self._stream, name)
