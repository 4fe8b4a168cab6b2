"""VRML97 reader: a regex tokenizer and a recursive-descent parser into generic nodes.

``parse_vrml(text, file)`` parses one file; ``load_vrml(path)`` also resolves ``Inline`` urls
relative to the including file (recursively, each file read once, cycles refused).

What is kept: node statements with their fields (typed by the table in ``fieldtypes`` or by
the PROTO / EXTERNPROTO interface, guessed from the value's shape otherwise), DEF/USE (a USEd
node is the very same ``Node`` object).  What is read and dropped: PROTO / EXTERNPROTO
declarations (only their interface's field types are remembered, so their instances parse
as generic nodes), ROUTEs, Script interface declarations.  Unknown node types are parsed,
dropped and reported in ``Scene.warnings`` (a list of one-line strings, never Python
warnings).  Malformed input raises ``HanimError`` with ``where="line L, column C"``.
"""
from __future__ import annotations

import math
import os
import re
import sys
import zlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import unquote

import numpy as np

from drumtutor.core.base import confine, limits
from drumtutor.core.base.errors import HanimError
from drumtutor.core.hanim.fieldtypes import (
    ALL_TYPES,
    ARITY,
    FIELD_TYPES,
    HANIM_NODES,
    STANDARD_NODES,
)

_TOKEN = re.compile(
    r"""(?P<num>[+-]?(?:0[xX][0-9a-fA-F]+|(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?))
      |(?P<str>"(?:[^"\\]++|\\.)*+")
      |(?P<punct>[\[\]{}.])
      |(?P<id>[^\x00-\x20"'\#,.\[\]\\{}+\-0-9\x7f][^\x00-\x20"'\#,.\[\]\\{}\x7f]*)""",
    re.VERBOSE | re.DOTALL,
)
_SKIP = re.compile(r"(?:[\s,]+|#[^\n\r]*)*")
_ESCAPE = re.compile(r"\\(.)", re.DOTALL)
_HEADER = re.compile(r"#VRML V2\.0 utf8")
_INTERFACE_KINDS = ("eventIn", "eventOut", "field", "exposedField")
# Nodes nested deeper than this are refused (real humanoids nest well under a hundred
# levels); with ``deep_recursion`` it keeps the recursive descent within Python's limit.
MAX_DEPTH = 250
# A string is a name, a url or an info line: the longest in real humanoids is a few hundred
# bytes. (A 10 MB one took 1.7 GB in the tokenizer's backtracking before its pattern
# became possessive.)
MAX_STRING = 64 * 1024
# Nodes once every USE and Inline is expanded, as a program walking the scene meets them:
# 10 USEs a level for 9 levels (2.6 KB) or 30 files inlining the next twice are 10^9 nodes
# that nothing can walk. The default drummer expands to ~300 nodes; real H-Anim figures
# with their skin to a few thousand.
MAX_EXPANDED_NODES = 50_000
# One list of numbers as text: ~1.2 million numbers, a skin of 300,000 triangles (real
# figures: tens of thousands). Split into words it holds ~100 MiB for a moment; 3x10^6
# faces (84 MB) took 2 GB.
MAX_LIST_TEXT = 8 * 1024 * 1024


@contextmanager
def deep_recursion(limit: int = 6000) -> Iterator[None]:
    """Raise Python's recursion limit to ``limit`` for a recursive walk, then restore it."""
    old = sys.getrecursionlimit()
    if old < limit:
        sys.setrecursionlimit(limit)
    try:
        yield
    finally:
        if old < limit:
            sys.setrecursionlimit(old)

EOF = "eof"


@dataclass(eq=False)
class Node:
    """One node instance.  ``fields`` holds only the fields written in the file."""

    type: str
    fields: dict[str, Any] = field(default_factory=dict)
    def_name: str | None = None
    file: str = ""
    line: int = 0
    column: int = 0
    # For instances of a PROTO / EXTERNPROTO: its interface (field name -> type).
    interface: dict[str, str] | None = None
    # For Inline nodes once resolved: the root nodes of the inlined file.
    inline: list[Node] | None = None
    # For PROTO instances: the interface fields the PROTO body routes to a grouping
    # node's ``children`` (``children IS visual``), so their content can be drawn.
    child_fields: tuple[str, ...] | None = None

    @property
    def where(self) -> str:
        return f"line {self.line}, column {self.column}"

    def get(self, name: str, default: Any = None) -> Any:
        return self.fields.get(name, default)

    def __repr__(self) -> str:  # short: nodes nest deeply
        d = f"DEF {self.def_name} " if self.def_name else ""
        return f"<{d}{self.type} {self.file}:{self.line}>"


@dataclass
class Scene:
    """The parsed content of one file (with its Inline files attached to the Inline nodes)."""

    file: str
    roots: list[Node]
    protos: dict[str, dict[str, str]]
    defs: dict[str, Node]
    warnings: list[str]


def _line_col(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    col = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return line, col


class _Parser:
    def __init__(self, text: str, file: str) -> None:
        self.text = text
        self.file = file
        self.pos = 0
        self.protos: dict[str, dict[str, str]] = {}
        self.defs: dict[str, Node] = {}
        self.dropped_defs: set[str] = set()
        self.warnings: list[str] = []
        self.inlines: list[Node] = []
        self.quiet = 0  # > 0 inside PROTO bodies: no warnings, IS allowed
        self.depth = 0
        self.nodes = 0
        self.proto_stack: list[str] = []
        self.proto_children: dict[str, list[str]] = {}
        self._peeked: tuple[str, str, int, int] | None = None
        # incremental line counting (nodes are created in increasing offset order)
        self._lc_off = 0
        self._lc_line = 1

    # ---- errors and positions -------------------------------------------------------
    def where(self, offset: int) -> str:
        line, col = _line_col(self.text, offset)
        return f"line {line}, column {col}"

    def error(self, message: str, offset: int) -> HanimError:
        return HanimError(message, self.file, self.where(offset))

    def line_col(self, offset: int) -> tuple[int, int]:
        if offset < self._lc_off:
            self._lc_off, self._lc_line = 0, 1
        self._lc_line += self.text.count("\n", self._lc_off, offset)
        self._lc_off = offset
        col = offset - (self.text.rfind("\n", 0, offset) + 1) + 1
        return self._lc_line, col

    def warn(self, message: str, offset: int) -> None:
        if not self.quiet:
            self.warnings.append(f"{self.file}: {self.where(offset)}: {message}")

    # ---- tokens ---------------------------------------------------------------------
    def peek(self) -> tuple[str, str, int, int]:
        if self._peeked is None:
            pos = _SKIP.match(self.text, self.pos).end()
            if pos >= len(self.text):
                self._peeked = (EOF, "", pos, pos)
            else:
                m = _TOKEN.match(self.text, pos)
                if m is None:
                    ch = self.text[pos]
                    msg = "unterminated string" if ch == '"' else f"unexpected character {ch!r}"
                    raise self.error(msg, pos)
                if m.lastgroup == "str" and m.end() - pos > MAX_STRING:
                    raise self.error(f"a string of {m.end() - pos} bytes (at most "
                                     f"{MAX_STRING})", pos)
                self._peeked = (m.lastgroup or "", m.group(), pos, m.end())
        return self._peeked

    def next(self) -> tuple[str, str, int, int]:
        tok = self.peek()
        self.pos = tok[3]
        self._peeked = None
        return tok

    def expect(self, value: str, what: str | None = None) -> tuple[str, str, int, int]:
        tok = self.next()
        if tok[1] != value or tok[0] not in ("punct", "id"):
            raise self.error(f"expected {what or repr(value)}, found {self.describe(tok)}", tok[2])
        return tok

    def expect_id(self, what: str) -> tuple[str, str, int, int]:
        tok = self.next()
        if tok[0] != "id":
            raise self.error(f"expected {what}, found {self.describe(tok)}", tok[2])
        return tok

    @staticmethod
    def describe(tok: tuple[str, str, int, int]) -> str:
        if tok[0] == EOF:
            return "end of file"
        text = tok[1] if len(tok[1]) <= 30 else tok[1][:27] + "..."
        return repr(text)

    # ---- statements -----------------------------------------------------------------
    def parse_scene(self) -> list[Node]:
        roots: list[Node] = []
        while self.peek()[0] != EOF:
            node = self.statement()
            if node is not None:
                roots.append(node)
        return roots

    def statement(self) -> Node | None:
        """One statement at scene level or in a node body: PROTO, ROUTE or a node."""
        kind, val, _start, _ = self.peek()
        if kind == "id":
            if val == "PROTO":
                self.proto()
                return None
            if val == "EXTERNPROTO":
                self.externproto()
                return None
            if val == "ROUTE":
                self.route()
                return None
        return self.node_statement()

    def route(self) -> None:
        self.next()
        for what in ("node name", "."), ("event name", "TO"), ("node name", "."), ("event name",):
            self.expect_id(what[0])
            if len(what) > 1:
                self.expect(what[1])

    def interface(self, with_values: bool) -> dict[str, str]:
        self.expect("[")
        types: dict[str, str] = {}
        while True:
            kind, val, start, _ = self.next()
            if val == "]" and kind == "punct":
                return types
            if kind != "id" or val not in _INTERFACE_KINDS:
                raise self.error(
                    f"expected eventIn, eventOut, field or exposedField, found "
                    f"{self.describe((kind, val, start, 0))}", start)
            ttok = self.expect_id("a field type")
            if ttok[1] not in ALL_TYPES:
                raise self.error(f"unknown field type {ttok[1]!r}", ttok[2])
            name = self.expect_id("a field name")[1]
            if val in ("field", "exposedField"):
                types[name] = ttok[1]
                if with_values:
                    self.value(ttok[1], name)

    def proto(self) -> None:
        self.next()
        name = self.expect_id("a PROTO name")[1]
        types = self.interface(with_values=True)
        self.protos[name] = types
        self.proto_children[name] = []
        self.expect("{")
        self.quiet += 1
        self.proto_stack.append(name)
        try:
            while not (self.peek()[0] == "punct" and self.peek()[1] == "}"):
                if self.peek()[0] == EOF:
                    raise self.error("end of file inside a PROTO body", self.peek()[2])
                self.statement()
        finally:
            self.quiet -= 1
            self.proto_stack.pop()
        self.next()

    def externproto(self) -> None:
        self.next()
        name = self.expect_id("an EXTERNPROTO name")[1]
        self.protos[name] = self.interface(with_values=False)
        self.value("MFString", "url")

    def node_statement(self) -> Node | None:
        kind, val, start, _ = self.next()
        if kind != "id":
            raise self.error(f"expected a node, found {self.describe((kind, val, start, 0))}", start)
        if val == "USE":
            name = self.expect_id("a node name after USE")[1]
            if name in self.defs:
                return self.defs[name]
            if name in self.dropped_defs:
                return None
            raise self.error(f"USE of undefined node name {name!r}", start)
        def_name = None
        if val == "DEF":
            def_name = self.expect_id("a node name after DEF")[1]
            kind, val, start, _ = self.next()
            if kind != "id":
                raise self.error(f"expected a node type after DEF {def_name}", start)
        node = self.node(val, start, def_name)
        if def_name is not None:
            if node is None:
                self.dropped_defs.add(def_name)
                self.defs.pop(def_name, None)
            else:
                self.defs[def_name] = node
        return node

    def node(self, ntype: str, start: int, def_name: str | None) -> Node | None:
        if ntype in ("NULL", "TRUE", "FALSE", "IS"):
            raise self.error(f"expected a node, found {ntype!r}", start)
        self.expect("{", f"'{{' after the node type {ntype}")
        if self.depth >= MAX_DEPTH:
            raise self.error(f"nodes nested more than {MAX_DEPTH} deep", start)
        self.nodes += 1  # 10^6 joints held 1.7 GB once parsed: refused while parsing
        if self.nodes > MAX_EXPANDED_NODES:
            raise self.error(f"more than {MAX_EXPANDED_NODES} nodes", start)
        self.depth += 1
        try:
            return self.node_body(ntype, start, def_name)
        finally:
            self.depth -= 1

    def node_body(self, ntype: str, start: int, def_name: str | None) -> Node | None:
        interface = self.protos.get(ntype)
        if interface is not None:
            types = interface
        else:
            types = FIELD_TYPES.get(ntype, {})
        known = interface is not None or ntype in STANDARD_NODES or ntype in HANIM_NODES
        line, col = self.line_col(start)
        node = Node(ntype, {}, def_name, self.file, line, col, interface)
        if interface is not None and self.proto_children.get(ntype):
            node.child_fields = tuple(self.proto_children[ntype])
        while True:
            kind, val, fstart, _ = self.peek()
            if kind == "punct" and val == "}":
                self.next()
                break
            if kind != "id":
                raise self.error(
                    f"expected a field name or '}}' in {ntype}, found "
                    f"{self.describe((kind, val, fstart, 0))}", fstart)
            if val in ("PROTO", "EXTERNPROTO", "ROUTE"):
                self.statement()
                continue
            self.next()
            if val in _INTERFACE_KINDS:  # Script interface declaration
                ttok = self.expect_id("a field type")
                if ttok[1] not in ALL_TYPES:
                    raise self.error(f"unknown field type {ttok[1]!r}", ttok[2])
                fname = self.expect_id("a field name")[1]
                if self.peek()[1] == "IS":
                    self.next()
                    self.expect_id("an interface field name after IS")
                elif val in ("field", "exposedField"):
                    self.value(ttok[1], fname)
                continue
            if self.peek()[0] == "id" and self.peek()[1] == "IS":
                if not self.quiet:
                    raise self.error("IS is only allowed inside a PROTO body", self.peek()[2])
                self.next()
                target = self.expect_id("an interface field name after IS")[1]
                if val in ("children", "choice", "level") and self.proto_stack:
                    routed = self.proto_children[self.proto_stack[-1]]
                    if target not in routed:
                        routed.append(target)
                continue
            node.fields[val] = self.value(types.get(val), val)
        if not known:
            self.warn(f"unknown node type {ntype!r} skipped", start)
            return None
        if ntype == "Inline" and not self.quiet:
            self.inlines.append(node)
        return node

    # ---- values ---------------------------------------------------------------------
    def number(self, integer: bool) -> float | int:
        kind, val, start, _ = self.next()
        if kind != "num":
            raise self.error(f"expected a number, found {self.describe((kind, val, start, 0))}",
                             start)
        if integer:
            try:
                v = int(val, 0) if "x" in val or "X" in val else int(val)
            except ValueError:
                raise self.error(f"expected an integer, found {val!r}", start) from None
            if not _INT32_MIN <= v <= _INT32_MAX:  # SFInt32 / MFInt32 are 32-bit
                raise self.error(f"integer {val[:20]!r} out of the 32-bit range", start)
            return v
        f = float(int(val, 16)) if "x" in val or "X" in val else float(val)
        if not math.isfinite(f):
            raise self.error(f"number {val!r} out of range", start)
        return f

    def string(self) -> str:
        kind, val, start, _ = self.next()
        if kind != "str":
            raise self.error(f"expected a string, found {self.describe((kind, val, start, 0))}",
                             start)
        return _ESCAPE.sub(r"\1", val[1:-1])

    def boolean(self) -> bool:
        kind, val, start, _ = self.next()
        if kind == "id" and val in ("TRUE", "FALSE"):
            return val == "TRUE"
        raise self.error(f"expected TRUE or FALSE, found {self.describe((kind, val, start, 0))}",
                         start)

    def sf_value(self, ftype: str, fname: str) -> Any:
        if ftype == "SFBool":
            return self.boolean()
        if ftype == "SFString":
            return self.string()
        if ftype == "SFInt32":
            return self.number(True)
        if ftype == "SFNode":
            kind, val, _start, _ = self.peek()
            if kind == "id" and val == "NULL":
                self.next()
                return None
            return self.node_statement()
        if ftype == "SFImage":
            w, h, c = (int(self.number(True)) for _ in range(3))
            return (w, h, c, tuple(int(self.number(True)) for _ in range(w * h)))
        n = ARITY[ftype]
        if n == 1:
            return self.number(False)
        return np.array([self.number(False) for _ in range(n)])

    def value(self, ftype: str | None, fname: str) -> Any:
        if ftype is None:
            return self.guess_value(fname)
        if ftype.startswith("SF"):
            return self.sf_value(ftype, fname)
        sftype = "SF" + ftype[2:]
        kind, val, start, end = self.peek()
        if not (kind == "punct" and val == "["):
            single = self.sf_value(sftype, fname)
            if ftype == "MFNode":
                return [single] if single is not None else []
            if ftype in ("MFString",):
                return [single]
            if ftype == "MFInt32":
                return np.array([single], dtype=np.int64)
            return np.asarray(single, dtype=np.float64).reshape(-1, ARITY[sftype]) \
                if ARITY[sftype] > 1 else np.array([single])
        self.next()
        if ftype in ("MFFloat", "MFTime", "MFInt32", "MFVec2f", "MFVec3f", "MFColor",
                     "MFRotation"):
            return self.numeric_list(ftype, start, end)
        items: list[Any] = []
        while True:
            k, v, _s, _ = self.peek()
            if k == "punct" and v == "]":
                self.next()
                break
            if k == EOF:
                raise self.error(f"end of file inside the value of {fname} (this '[' is never "
                                 "closed)", start)
            item = self.sf_value(sftype, fname)
            if ftype != "MFNode" or item is not None:
                items.append(item)
        return items

    def numeric_list(self, ftype: str, start: int, body: int) -> np.ndarray:
        """The numbers after '[' up to ']'; fast path without a token per number."""
        integer = ftype == "MFInt32"
        close = self.text.find("]", body)
        values: np.ndarray | None = None
        if close - body > MAX_LIST_TEXT:
            raise self.error(f"a list of {(close - body) / limits.MiB:.0f} MiB of numbers (at "
                             f"most {MAX_LIST_TEXT // limits.MiB} MiB)", start)
        if close >= 0:
            chunk = self.text[body:close]
            if "#" not in chunk and '"' not in chunk and "x" not in chunk and "X" not in chunk:
                words = chunk.replace(",", " ").split()
                try:
                    if integer:
                        values = np.array(words, dtype=np.int64)
                        if values.size and (values.min() < _INT32_MIN or values.max() > _INT32_MAX):
                            values = None  # the slow path names the bad number
                    else:
                        values = np.array(words, dtype=np.float64)
                except (ValueError, OverflowError):
                    values = None
                if values is not None and not integer and not np.all(np.isfinite(values)):
                    values = None  # the slow path names the bad number
                if values is not None:
                    self.pos = close + 1
                    self._peeked = None
        if values is None:  # slow path: exact error positions, comments, hex numbers
            out: list[float | int] = []
            while True:
                k, v, _s, _ = self.peek()
                if k == "punct" and v == "]":
                    self.next()
                    break
                if k == EOF:
                    raise self.error("end of file inside a list (this '[' is never closed)",
                                     start)
                out.append(self.number(integer))
            values = np.array(out, dtype=np.int64 if integer else np.float64)
        n = ARITY.get(ftype, 1)
        if n > 1:
            if len(values) % n:
                raise self.error(
                    f"{ftype} needs a multiple of {n} numbers, found {len(values)}", start)
            values = values.reshape(-1, n)
        return values

    def guess_value(self, fname: str) -> Any:
        """A value of a field whose type is unknown, read by its shape."""
        kind, val, start, end = self.peek()
        if kind == "punct" and val == "[":
            m = _TOKEN.match(self.text, _SKIP.match(self.text, end).end())
            inner = (m.lastgroup, m.group()) if m else (EOF, "")
            if inner == ("punct", "]"):
                self.next()
                self.next()
                return []
            if inner[0] == "str":
                return self.value("MFString", fname)
            if inner[0] == "num":
                self.next()
                return self.numeric_list("MFFloat", start, end)
            if inner[0] == "id" and inner[1] in ("TRUE", "FALSE"):
                self.next()
                out = []
                while self.peek()[1] != "]":
                    out.append(self.boolean())
                self.next()
                return out
            return self.value("MFNode", fname)
        if kind == "str":
            return self.string()
        if kind == "num":
            nums = [self.number(False)]
            while self.peek()[0] == "num":
                nums.append(self.number(False))
            return nums[0] if len(nums) == 1 else np.array(nums)
        if kind == "id":
            if val in ("TRUE", "FALSE"):
                return self.boolean()
            if val == "NULL":
                self.next()
                return None
            if val in ("DEF", "USE"):
                return self.node_statement()
            m = _TOKEN.match(self.text, _SKIP.match(self.text, end).end())
            if m is not None and m.group() == "{":
                return self.node_statement()
        raise self.error(f"cannot read the value of field {fname!r}: found "
                         f"{self.describe((kind, val, start, end))}", start)


_INT32_MIN, _INT32_MAX = -(2**31), 2**31 - 1


def _gunzip(data: bytes, file: str, limit: int) -> bytes:
    """gzip data decompressed, refused as soon as it would pass ``limit`` bytes (a small
    file can expand to gigabytes)."""
    out = bytearray()
    while data:
        d = zlib.decompressobj(wbits=31)
        try:
            while True:
                chunk = d.decompress(data, limit + 1 - len(out))
                out += chunk
                if len(out) > limit:
                    raise HanimError(f"too large once decompressed (over "
                                     f"{limit // limits.MiB} MiB)", file)
                data = d.unconsumed_tail
                if d.eof or not data:
                    break
        except zlib.error as exc:
            raise HanimError(f"broken gzip data: {exc}", file) from None
        if not d.eof:
            raise HanimError("broken gzip data: it ends too soon", file)
        data = d.unused_data  # another gzip member may follow
        if data[:2] != b"\x1f\x8b":
            break
    return bytes(out)


def _decode(data: bytes, file: str) -> str:
    if data[:2] == b"\x1f\x8b":
        data = _gunzip(data, file, limits.MAX_VRML_TEXT)
    elif len(data) > limits.MAX_VRML_TEXT:
        raise HanimError(f"file too large (over {limits.MAX_VRML_TEXT // limits.MiB} MiB)", file)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError:
        return data.decode("latin-1")


def _check_header(text: str, file: str) -> None:
    text = text.removeprefix("\ufeff")
    if _HEADER.match(text):
        return
    if text.startswith("#VRML V1.0"):
        raise HanimError("VRML 1.0 files are not supported (need '#VRML V2.0 utf8')", file,
                         "line 1, column 1")
    raise HanimError("not a VRML97 file: the first line must start with '#VRML V2.0 utf8'",
                     file, "line 1, column 1")


def parse_vrml(text: str, file: str = "<string>") -> tuple[Scene, list[Node]]:
    """Parse one VRML97 text.  Returns the scene and its (unresolved) Inline nodes."""
    _check_header(text, file)
    p = _Parser(text.lstrip("\ufeff"), file)
    with deep_recursion():
        roots = p.parse_scene()
    return Scene(file, roots, p.protos, p.defs, p.warnings), p.inlines


def parse_string(text: str, file: str = "<string>") -> Scene:
    """Parse a VRML97 text without resolving Inline nodes."""
    return parse_vrml(text, file)[0]


def _resolve_url(url: str, base: Path) -> Path | None:
    u = url.strip()
    if "#" in u:
        u = u.split("#", 1)[0]
    if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]+://", u) and not u.startswith("file://"):
        return None  # remote: not fetched
    if u.startswith("file://"):
        u = u[len("file://"):]
    elif u.startswith("file:"):
        u = u[len("file:"):]
    u = unquote(u)
    if not u:
        return None
    p = Path(u)
    return p if p.is_absolute() else base / p


def load_vrml(path: str | Path, _stack: tuple[Path, ...] = (),
              _cache: dict[Path, Scene] | None = None, _root: Path | None = None) -> Scene:
    """Read and parse a VRML97 file and, recursively, the files its Inline nodes name.

    Each resolved Inline node gets ``node.inline`` = the root nodes of its file.  Warnings
    of inlined files are appended to the including scene's ``warnings``.
    """
    path = Path(path)
    cache = {} if _cache is None else _cache
    file = str(path)
    # Inline files lie in the folder of the file that was opened (links followed), so a
    # humanoid cannot make the program read files elsewhere (docs/decisions/0011).
    root = _root if _root is not None else Path(os.path.realpath(path.parent))
    bad = confine.name_problem(file)
    if bad:
        raise HanimError(bad, file)
    try:
        data = limits.read_capped(path, limits.MAX_VRML_BYTES, HanimError)
    except FileNotFoundError:
        raise HanimError("file not found", file) from None
    except OSError as exc:
        raise HanimError(f"cannot read the file: {exc.strerror or exc}", file) from None
    scene, inlines = parse_vrml(_decode(data, file), file)
    here = path.resolve()
    stack = (*_stack, here)
    for node in inlines:
        urls = node.get("url", [])
        if isinstance(urls, str):
            urls = [urls]
        tried: list[str] = []
        target: Path | None = None
        for url in urls:
            cand = _resolve_url(str(url), path.parent)
            if cand is None:
                continue
            tried.append(str(url))
            if confine.name_problem(str(cand)):
                continue
            if not confine.inside(cand, root):
                raise HanimError(f"Inline file {url!r} lies outside the folder of "
                                 f"{_stack[0].name if _stack else path.name} ({root})",
                                 file, node.where)
            if cand.is_file():
                target = cand
                break
        if target is None:
            if not urls:
                raise HanimError("Inline without a url", file, node.where)
            names = ", ".join(tried or [str(u) for u in urls])
            raise HanimError(f"Inline file not found: {names}", file, node.where)
        key = target.resolve()
        if key in stack:
            raise HanimError(f"Inline cycle: {target.name} includes itself", file, node.where)
        if key not in cache:
            if len(cache) >= limits.MAX_INLINE_FILES:
                raise HanimError(f"too many Inline files (at most {limits.MAX_INLINE_FILES})",
                                 file, node.where)
            cache[key] = load_vrml(target, stack, cache, root)
            scene.warnings.extend(cache[key].warnings)
        node.inline = cache[key].roots
    if not _stack:
        n = expanded_nodes(scene.roots)
        if n > MAX_EXPANDED_NODES:
            raise HanimError(f"DEF/USE and Inline expand to {n:.3g} nodes (at most "
                             f"{MAX_EXPANDED_NODES})", file)
    return scene


def _child_nodes(node: Node) -> list[Node]:
    out = []
    for value in node.fields.values():
        if isinstance(value, Node):
            out.append(value)
        elif isinstance(value, list):
            out.extend(v for v in value if isinstance(v, Node))
    if node.inline:
        out.extend(node.inline)
    return out


def expanded_nodes(roots: list[Node]) -> int:
    """How many nodes a walk of the scene meets, each USE and Inline expanded where it
    stands; counted once per distinct node (memoised), so a bomb is measured in
    microseconds without being walked."""
    size: dict[int, int] = {}
    for root in roots:
        stack = [(root, False)]
        while stack:
            node, done = stack.pop()
            if id(node) in size:
                continue
            kids = _child_nodes(node)
            if done:
                size[id(node)] = 1 + sum(size.get(id(k), 0) for k in kids)
                continue
            stack.append((node, True))
            stack.extend((k, False) for k in kids if id(k) not in size)
    return sum(size[id(r)] for r in roots)
