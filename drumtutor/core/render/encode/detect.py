"""Which image protocol the terminal offers, found by asking it (before the app takes the
terminal), with a short timeout.

The questions, in one write: the kitty graphics query (``a=q`` of a 1x1 image: a kitty
graphics terminal answers ``ESC _ G i=31;OK ESC \\``), the cell size in pixels
(``CSI 16 t`` -> ``CSI 6 ; height ; width t``), the text area in pixels (``CSI 14 t``),
the terminal's name and version (XTVERSION, ``CSI > 0 q`` -> ``DCS > | name ST``: whether
kitty images may use Unicode placeholders) and last the primary device attributes (``CSI c``), which every terminal answers, so
its answer ends the wait; a ``4`` among its parameters means sixel.

Inside tmux the terminal outside is not asked (tmux answers for itself and does not hand
replies to passthrough queries back): tmux is asked instead whether passthrough is allowed
(``allow-passthrough``) and what the outer terminal is (``client_termname``,
``client_termfeatures``). The kitty protocol then goes through passthrough with Unicode
placeholders; sixel goes to tmux itself when it draws sixel; else half-blocks.

``parse_answers`` and ``choose`` are pure: the tests feed them recorded answers.
"""
from __future__ import annotations

import os
import re
import select
import subprocess
from dataclasses import dataclass

from drumtutor.core.render.encode import kitty

MODES = ("kitty", "sixel", "halfblock", "none")
QUERY = kitty.query(31) + "\x1b[16t\x1b[14t\x1b[>0q\x1b[c"
DEFAULT_CELL = (10, 20)  # a VT340's cell, when the terminal does not say

_KITTY_OK = re.compile(rb"\x1b_Gi=31;OK\x1b\\")
_CELL = re.compile(rb"\x1b\[6;(\d+);(\d+)t")
_AREA = re.compile(rb"\x1b\[4;(\d+);(\d+)t")
_DA1 = re.compile(rb"\x1b\[\?([\d;]*)c")
_VERSION = re.compile(rb"\x1bP>\|([\x20-\x7e]{0,80})\x1b\\")


@dataclass(frozen=True)
class Answers:
    kitty: bool = False
    da1: tuple[int, ...] | None = None
    cell: tuple[int, int] | None = None    # (width, height) px of one cell
    area: tuple[int, int] | None = None    # (width, height) px of the text area
    version: str | None = None             # XTVERSION's answer, e.g. "kitty(0.26.5)"

    @property
    def sixel(self) -> bool:
        return self.da1 is not None and 4 in self.da1


@dataclass(frozen=True)
class Graphics:
    """The choice: ``mode``; ``passthrough`` wraps image commands for tmux; ``cell`` is
    the pixel size of a cell; ``why`` says how it was chosen (shown in the status line);
    ``placeholders``: kitty images placed by Unicode placeholders (else directly);
    ``offered``: every image protocol the terminal offers, best first (the app's key
    that switches the protocol cycles through these, half-blocks and none)."""

    mode: str
    cell: tuple[int, int] = DEFAULT_CELL
    passthrough: bool = False
    why: str = ""
    placeholders: bool = True
    offered: tuple[str, ...] = ()


def parse_answers(data: bytes) -> Answers:
    cell = area = da1 = None
    if m := _CELL.search(data):
        h, w = int(m.group(1)), int(m.group(2))
        cell = (w, h) if w > 0 and h > 0 else None
    if m := _AREA.search(data):
        h, w = int(m.group(1)), int(m.group(2))
        area = (w, h) if w > 0 and h > 0 else None
    if m := _DA1.search(data):
        da1 = tuple(int(p) for p in m.group(1).split(b";") if p)
    version = m.group(1).decode("ascii") if (m := _VERSION.search(data)) else None
    return Answers(bool(_KITTY_OK.search(data)), da1, cell, area, version)


def cell_size(answers: Answers, cols: int = 0, rows: int = 0,
              winsize_px: tuple[int, int] = (0, 0)) -> tuple[int, int]:
    """The cell's pixel size: asked, else the text area (or the tty's pixel size) over
    its cells, else a VT340's."""
    if answers.cell:
        return answers.cell
    for w, h in (answers.area or (0, 0), winsize_px):
        if w and h and cols and rows:
            return max(1, w // cols), max(1, h // rows)
    return DEFAULT_CELL


def choose(answers: Answers | None, env: dict[str, str], cell: tuple[int, int] = DEFAULT_CELL,
           tmux: dict[str, str] | None = None) -> Graphics:
    """The best protocol offered. ``tmux``: what tmux said (``allow-passthrough``,
    ``client_termname``, ``client_termfeatures``) when running inside it."""
    if env.get("TMUX"):
        info = tmux or {}
        passthrough = info.get("allow-passthrough", "off") in ("on", "all")
        outer = info.get("client_termname", "")
        features = info.get("client_termfeatures", "").split(",")
        termtype = info.get("client_termtype", "")  # XTVERSION's answer (tmux 3.3+)
        sixel = "sixel" in features or (answers is not None and answers.sixel)
        kitty_through = passthrough and ("kitty" in outer or "ghostty" in outer) and (
            not termtype or kitty.placeholders_supported(termtype))
        offered = (("kitty",) if kitty_through else ()) + (("sixel",) if sixel else ())
        if kitty_through:
            # Only Unicode placeholders keep an image in its pane through tmux.
            return Graphics("kitty", cell, True, f"tmux passthrough to {outer}",
                            offered=offered)
        if sixel:
            return Graphics("sixel", cell, False, "tmux draws sixel", offered=offered)
        why = ("tmux: allow-passthrough is off" if not passthrough else
               f"tmux: {termtype} draws no Unicode placeholders (kitty 0.28 does)"
               if ("kitty" in outer or "ghostty" in outer) else
               f"tmux: {outer or 'the outer terminal'} has no image protocol tmux can pass")
        return Graphics("halfblock", cell, False, why)
    if answers is None:
        return Graphics("halfblock", cell, False, "the terminal did not answer")
    offered = (("kitty",) if answers.kitty else ()) + (("sixel",) if answers.sixel else ())
    if answers.kitty:
        if kitty.placeholders_supported(answers.version):
            return Graphics("kitty", cell, False,
                            "the terminal answers the kitty graphics query", offered=offered)
        return Graphics("kitty", cell, False, "the terminal answers the kitty graphics query; "
                        f"{answers.version or 'it does not say its version'}: direct "
                        "placement", placeholders=False, offered=offered)
    if answers.sixel:
        return Graphics("sixel", cell, False, "the terminal reports sixel", offered=offered)
    return Graphics("halfblock", cell, False, "no image protocol offered")


def tmux_info(run=subprocess.run) -> dict[str, str]:
    """What tmux says about this pane's passthrough and the client's terminal."""
    out: dict[str, str] = {}
    try:
        r = run(["tmux", "show-options", "-pv", "allow-passthrough"],
                capture_output=True, text=True, timeout=1)
        out["allow-passthrough"] = r.stdout.strip() or "off"
        r = run(["tmux", "display-message", "-p",
                 "#{client_termname}\t#{client_termfeatures}\t#{client_termtype}"],
                capture_output=True, text=True, timeout=1)
        name, features, termtype = (r.stdout.rstrip("\n").split("\t") + ["", ""])[:3]
        out["client_termname"], out["client_termfeatures"] = name, features
        out["client_termtype"] = termtype
    except (OSError, subprocess.SubprocessError):
        pass
    return out


def query_terminal(fd_in: int, fd_out: int, timeout: float = 0.3) -> bytes:
    """Ask the terminal (raw mode, restored after) and read until the device attributes
    answer arrives or ``timeout`` passes. Returns the raw answers."""
    import termios
    import tty

    old = termios.tcgetattr(fd_in)
    data = b""
    try:
        tty.setraw(fd_in, termios.TCSANOW)
        os.write(fd_out, QUERY.encode("ascii"))
        import time

        deadline = time.monotonic() + timeout
        while not _DA1.search(data):
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd_in], [], [], left)[0]:
                break
            chunk = os.read(fd_in, 4096)
            if not chunk:
                break
            data += chunk
    finally:
        termios.tcsetattr(fd_in, termios.TCSAFLUSH, old)
    return data


def detect(fd_in: int, fd_out: int, env: dict[str, str] | None = None,
           timeout: float = 0.3) -> Graphics:
    """Ask the terminal (or tmux) and choose."""
    import fcntl
    import struct
    import termios

    env = dict(os.environ) if env is None else env
    rows = cols = xpx = ypx = 0
    try:
        rows, cols, xpx, ypx = struct.unpack(
            "HHHH", fcntl.ioctl(fd_out, termios.TIOCGWINSZ, b"\0" * 8))
    except (OSError, termios.error):
        pass
    try:
        answers = parse_answers(query_terminal(fd_in, fd_out, timeout))
    except (OSError, termios.error):
        answers = None
    got = answers if answers is not None and (answers.da1 is not None or answers.kitty) else None
    cell = cell_size(answers or Answers(), cols, rows, (xpx, ypx))
    return choose(got, env, cell, tmux_info() if env.get("TMUX") else None)
