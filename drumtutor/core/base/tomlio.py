"""Small helpers shared by the kit and song file readers and writers.

Reading: ``Reader`` walks a parsed TOML document and records every problem with its key path
(``parts[2].hitpoints[0].kind``) instead of stopping at the first. Writing: ``value()``
formats a value the way our files look (short floats, inline arrays), so saves diff well.
"""
from __future__ import annotations

import json
import math
import re
import tomllib
from pathlib import Path
from typing import Any

from drumtutor.core.base.errors import DrumtutorError, Problems
from drumtutor.core.base.limits import MAX_TOML_BYTES, read_capped

_TOML_POS = re.compile(r"^(?P<msg>.*?)\s*\(at line (?P<line>\d+), column (?P<col>\d+)\)$")
_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def load_toml(path: Path, kind: type[DrumtutorError]) -> dict:
    """Parses a TOML file; a syntax error becomes ``FILE: line L, column C: message``."""
    try:
        raw = read_capped(Path(path), MAX_TOML_BYTES, kind)
    except FileNotFoundError:
        raise kind("file not found", path) from None
    except IsADirectoryError:
        raise kind("is a folder, not a file", path) from None
    except OSError as exc:
        raise kind(f"cannot read: {exc.strerror or exc}", path) from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise kind(f"not UTF-8 text (byte {exc.start})", path) from None
    try:
        return tomllib.loads(text)
    except RecursionError:  # hostile nesting: tomllib recurses per level
        raise kind("invalid TOML: nested too deeply", path) from None
    except ValueError as exc:
        if isinstance(exc, tomllib.TOMLDecodeError):
            raise _syntax_error(exc, path, kind) from None
        # Python refuses integers of more than 4300 digits (int_max_str_digits).
        raise kind("invalid TOML: a number is too long", path) from None
    except MemoryError:
        raise kind("invalid TOML: too large to read", path) from None


def _syntax_error(exc: tomllib.TOMLDecodeError, path, kind) -> DrumtutorError:
    m = _TOML_POS.match(str(exc))
    if m:
        return kind(f"invalid TOML: {m['msg']}", path, f"line {m['line']}, column {m['col']}")
    return kind(f"invalid TOML: {exc}", path)


def key_path(base: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{base}[{key}]"
    k = key if _BARE_KEY.match(key) else json.dumps(key)
    return f"{base}.{k}" if base else k


class Reader:
    """Typed access to a TOML table that reports problems instead of raising."""

    def __init__(self, problems: Problems, kind: type[DrumtutorError]):
        self.problems = problems
        self.kind = kind

    def error(self, where: str, message: str) -> None:
        self.problems.add(where, message, self.kind)

    def keys(self, table: dict, where: str, required: set[str], optional: set[str]) -> bool:
        ok = True
        for k in table:
            if k not in required and k not in optional:
                allowed = ", ".join(sorted(required | optional))
                self.error(key_path(where, k), f"unknown key (allowed here: {allowed})")
                ok = False
        for k in sorted(required):
            if k not in table:
                self.error(key_path(where, k), "missing")
                ok = False
        return ok

    def get(self, table: dict, key: str, where: str, types, default: Any = None) -> Any:
        """The value at ``key`` if it has one of ``types`` (bool is never a number)."""
        if key not in table:
            return default
        v = table[key]
        w = key_path(where, key)
        if not _is(v, types):
            self.error(w, f"must be {_type_name(types)}, not {_type_name(type(v))} {_short(v)}")
            return default
        return v

    def number(self, table, key, where, lo=None, hi=None, default=None, integer=False):
        if key not in table:
            return default
        v = self.get(table, key, where, int if integer else (int, float), None)
        if v is None:
            return default
        if not _finite(v):
            self.error(key_path(where, key), "must be a finite number")
            return default
        if (lo is not None and v < lo) or (hi is not None and v > hi):
            self.error(key_path(where, key), f"{v} is out of range {lo}..{hi}")
            return default
        return v

    def vector(self, table, key, where, n=3, default=None):
        if key not in table:
            return default
        v = self.get(table, key, where, list, None)
        if v is None:
            return default
        w = key_path(where, key)
        if len(v) != n or not all(_finite(c) for c in v):
            self.error(w, f"must be a list of {n} numbers")
            return default
        return tuple(float(c) for c in v)


def _finite(v) -> bool:
    """A number that converts to a finite float (an integer of 400 digits does not)."""
    if not _is(v, (int, float)):
        return False
    if isinstance(v, int):
        return abs(v) <= _FLOAT_MAX_INT
    return math.isfinite(v)


_FLOAT_MAX_INT = 10**300


def _is(v, types) -> bool:
    types = types if isinstance(types, tuple) else (types,)
    if isinstance(v, bool):
        return bool in types
    return isinstance(v, types)


def _type_name(t) -> str:
    names = {str: "a string", int: "an integer", float: "a number", bool: "true or false",
             list: "a list", dict: "a table"}
    if isinstance(t, tuple):
        if set(t) == {int, float}:
            return "a number"
        return " or ".join(names.get(x, x.__name__) for x in t)
    return names.get(t, t.__name__)


def _short(v) -> str:
    s = repr(v)
    return s if len(s) <= 30 else s[:27] + "..."


# ---- writing ----------------------------------------------------------------------------


def fmt_float(x: float, digits: int = 5) -> str:
    x = round(float(x), digits)
    if x == 0:
        x = 0.0
    s = repr(x)
    return s if ("." in s or "e" in s or "inf" in s or "nan" in s) else s + ".0"


def value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return fmt_float(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{key_path('', k)} = {value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")
