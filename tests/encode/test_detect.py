"""Detection against recorded terminal answers: kitty, xterm with and without sixel, a
terminal that answers nothing, tmux with and without passthrough."""
from __future__ import annotations

import json
import os
import pty
from pathlib import Path

import pytest

from drumtutor.core.render.encode.detect import (
    Answers,
    cell_size,
    choose,
    parse_answers,
    query_terminal,
)

RECORDED = json.loads((Path(__file__).parent / "data" / "terminal-answers.json").read_text())


def _choice(name: str, tmux_extra: dict | None = None):
    rec = RECORDED[name]
    answers = parse_answers(rec["answers"].encode("latin-1"))
    rows, cols, xpx, ypx = rec["winsize"]
    got = answers if (answers.da1 is not None or answers.kitty) else None
    env = {"TERM": rec["TERM"]} | ({"TMUX": "/tmp/tmux-0/default,1,0"} if name.startswith("tmux")
                                   else {})
    tmux = dict(rec["tmux"]) | (tmux_extra or {})
    return choose(got, env, cell_size(answers, cols, rows, (xpx, ypx)), tmux or None)


def test_kitty():
    g = _choice("kitty")
    assert (g.mode, g.cell, g.passthrough) == ("kitty", (10, 21), False)


def test_kitty_places_by_unicode_placeholders_from_0_28_else_directly():
    assert _choice("kitty").placeholders
    # Recorded here: Debian 12's kitty refuses U=1 ("invalid key character: 0x55") and
    # showed a blank pane until frames were placed directly.
    old = _choice("kitty-0.26.5")
    assert (old.mode, old.cell, old.placeholders) == ("kitty", (9, 18), False)
    assert "kitty(0.26.5)" in old.why and "direct placement" in old.why
    assert parse_answers(RECORDED["kitty-0.26.5"]["answers"].encode("latin-1")).version \
        == "kitty(0.26.5)"


@pytest.mark.parametrize("version, drawn", [
    ("kitty(0.28.0)", True), ("kitty(0.35.2)", True), ("kitty(1.0.0)", True),
    ("kitty(0.27.1)", False), ("ghostty 1.1.3", True), ("WezTerm 20240203-110809-5046fc22",
                                                         False),
    ("Konsole 23.08.1", False), (None, False), ("", False)])
def test_which_terminals_draw_placeholders(version, drawn):
    from drumtutor.core.render.encode.kitty import placeholders_supported

    assert placeholders_supported(version) is drawn
    answers = Answers(True, (62,), (9, 18), None, version)
    assert choose(answers, {"TERM": "xterm-kitty"}, (9, 18)).placeholders is drawn


def test_tmux_passes_kitty_through_only_to_a_kitty_that_draws_placeholders():
    new = _choice("tmux-passthrough", {"client_termname": "xterm-kitty",
                                       "client_termtype": "kitty(0.35.2)"})
    assert (new.mode, new.passthrough, new.placeholders) == ("kitty", True, True)
    old = _choice("tmux-passthrough", {"client_termname": "xterm-kitty",
                                       "client_termtype": "kitty(0.26.5)"})
    assert old.mode == "halfblock" and "kitty(0.26.5)" in old.why


def test_xterm_with_sixel():
    answers = parse_answers(RECORDED["xterm-vt340"]["answers"].encode("latin-1"))
    assert answers.sixel and not answers.kitty and answers.cell is None
    g = _choice("xterm-vt340")
    # xterm does not answer CSI 16 t by default: the tty's pixel size gives the cell.
    assert (g.mode, g.cell) == ("sixel", (6, 13))


def test_xterm_without_sixel_and_a_silent_terminal():
    assert _choice("xterm").mode == "halfblock"
    g = _choice("none")
    assert (g.mode, g.cell) == ("halfblock", (10, 20))
    assert "did not answer" in g.why


def test_tmux_without_passthrough_is_half_blocks_even_for_kitty_outside():
    g = _choice("tmux", {"client_termname": "xterm-kitty"})
    assert g.mode == "halfblock" and "allow-passthrough" in g.why


def test_tmux_with_passthrough_passes_kitty_through():
    g = _choice("tmux-passthrough", {"client_termname": "xterm-kitty"})
    assert (g.mode, g.passthrough) == ("kitty", True)
    # Passthrough to a terminal without images gains nothing.
    assert _choice("tmux-passthrough", {"client_termname": "xterm-256color"}).mode == "halfblock"


def test_tmux_that_draws_sixel_itself():
    g = _choice("tmux", {"client_termfeatures": "256,RGB,sixel,title"})
    assert (g.mode, g.passthrough) == ("sixel", False)


def test_answers_parse_in_any_order_with_noise():
    data = b"x\x1b[?62;4;22c\x1b[6;18;9t\x1b_Gi=31;OK\x1b\\"
    assert parse_answers(data) == Answers(True, (62, 4, 22), (9, 18), None)
    data = b"\x1bP>|kitty(0.26.5)\x1b\\" + data
    assert parse_answers(data).version == "kitty(0.26.5)"


@pytest.mark.parametrize("reply", [b"\x1b[?63;1;2;4c", b""])
def test_query_on_a_pty_reads_the_answer_or_times_out(reply):
    """The real query on a pseudo-terminal: the answer ends the wait; silence times out."""
    master, slave = pty.openpty()
    try:
        pid = os.fork()
        if pid == 0:  # the "terminal": read the query, answer, exit
            os.close(slave)
            got = b""
            while b"\x1b[c" not in got:
                got += os.read(master, 1024)
            if reply:
                os.write(master, reply)
            os._exit(0)
        data = query_terminal(slave, slave, timeout=0.5)
        os.waitpid(pid, 0)
        assert data == reply
    finally:
        os.close(slave)
        os.close(master)


def test_what_the_terminal_offers_is_kept_for_switching_at_run_time():
    """The app's G key cycles through the protocols the terminal offers: all of them."""
    assert _choice("kitty").offered == ("kitty",)
    assert _choice("xterm-vt340").offered == ("sixel",)
    assert _choice("xterm").offered == () and _choice("none").offered == ()
    both = _choice("tmux-passthrough", {"client_termname": "xterm-kitty",
                                        "client_termfeatures": "256,RGB,sixel"})
    assert (both.mode, both.offered) == ("kitty", ("kitty", "sixel"))
    assert _choice("tmux", {"client_termname": "xterm-kitty"}).offered == ()
