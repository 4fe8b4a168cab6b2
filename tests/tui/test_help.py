"""The key help: the ? screen lists every key, Escape closes it, the tables of docs/keys.md
are the same, and every binding of the editors is in them."""
from __future__ import annotations

import re

from drumtutor.tui.keys import EVERYWHERE, KEY_TABLES, KIT, PRACTICE, PROMPTS, SONG
from tests.tui.conftest import ROOT, SIZE, make_app

_NAMES = {"space": "Space", "delete": "Delete", "plus": "+", "minus": "-", "comma": ",",
          "full_stop": ".", "number_sign": "#", "percent_sign": "%",
          "left_curly_bracket": "{", "right_curly_bracket": "}", "less_than_sign": "<",
          "greater_than_sign": ">", "equals_sign": "=", "right_square_bracket": "]",
          "left_square_bracket": "[", "question_mark": "?", "pagedown": "PageDown",
          "pageup": "PageUp", "home": "Home", "end": "End", "escape": "Escape",
          "insert": "Insert", "enter": "Enter", "tab": "Tab"}
_ARROWS = {"up", "down", "left", "right"}


def doc_tables() -> list[tuple[str, list[tuple[str, str]]]]:
    text = (ROOT / "docs" / "keys.md").read_text()
    section = text[text.index("## In the app\n"):]
    section = section[: section.index("## In the second window")]
    out: list[tuple[str, list[tuple[str, str]]]] = []
    for line in section.splitlines():
        if line.startswith("### "):
            out.append((line[4:], []))
        elif line.startswith("| ") and not line.startswith("| key |"):
            cells = [c.strip().replace("\\|", "|")
                     for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            out[-1][1].append((cells[0], cells[1]))
    return out


def test_the_docs_key_tables_match_the_help_screen():
    assert doc_tables() == [(t, list(rows)) for t, rows in KEY_TABLES]


def _tokens(rows) -> set[str]:
    out = set()
    for keys, _ in rows:
        for t in re.split(r"\s+|/", keys):
            t = t.strip("()")
            out.add(t if t == "," else t.rstrip(","))
    return out - {"", "or"}


def _shown(key: str) -> set[str]:
    """How a binding's key may be written in the tables."""
    if key in _ARROWS:
        return {"arrows"}
    if key.startswith("shift+") and key[6:] in _ARROWS:
        return {"shift+arrows", key}
    if re.fullmatch(r"f\d+", key):
        return {key.upper()}
    return {_NAMES.get(key, key)}


def _missing(bindings, rows) -> list[str]:
    tokens = _tokens(rows)
    missing = []
    for b in bindings:
        for key in b.key.split(","):
            if (b.action.startswith(("orbit", "zoom")) and key.startswith(("ctrl+", "f"))
                    and {"ctrl+arrows", "F7", "F8"} & tokens):
                continue
            if not _shown(key) & tokens:
                missing.append(f"{key} ({b.action})")
    return missing


def test_every_binding_is_in_the_key_tables():
    from drumtutor.tui.app import DrumtutorApp
    from drumtutor.tui.files import QuitScreen
    from drumtutor.tui.kit_editor import KitTree
    from drumtutor.tui.prompts import ConfirmScreen
    from drumtutor.tui.song_grid import SongGrid

    assert not _missing(SongGrid.BINDINGS, SONG + EVERYWHERE + PRACTICE)
    assert not _missing(KitTree.BINDINGS, KIT + EVERYWHERE)
    assert not _missing(DrumtutorApp.BINDINGS, EVERYWHERE + PRACTICE + PROMPTS)
    assert not _missing(ConfirmScreen.BINDINGS, PROMPTS)
    assert QuitScreen is not None


async def test_question_mark_opens_every_key_and_escape_closes_it(rock):
    from drumtutor.tui.help import HelpScreen

    app = make_app(*rock)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("question_mark")
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen)
        shown = [(str(t.title), t.row_count) for t in app.screen.tables]
        assert shown == [(title, len(rows)) for title, rows in KEY_TABLES]
        assert len(app.screen.query(".section")) == len(KEY_TABLES) + 1
        await pilot.press("escape")
        await pilot.pause()
        assert not isinstance(app.screen, HelpScreen)
        # The command palette's Keys opens the same screen.
        app.action_help()
        await pilot.pause()
        assert isinstance(app.screen, HelpScreen)
        await pilot.press("escape")
