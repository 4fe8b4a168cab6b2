"""The key help: every key of the app in one screen (``?``, or the palette's Keys);
Escape (or ``?`` again, or q) closes it. The same tables are in the README (a test
compares them)."""
from __future__ import annotations

from typing import ClassVar

from rich.table import Table
from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import VerticalScroll
from textual.screen import ModalScreen
from textual.widgets import Static

from drumtutor.tui.keys import KEY_TABLES


def key_tables() -> list[Table]:
    out = []
    for title, rows in KEY_TABLES:
        t = Table(title=Text(title, style="bold"), title_justify="left", show_header=False,
                  box=None, padding=(0, 1), expand=True)
        t.add_column(style="bold #ffd75f", ratio=1)
        t.add_column(ratio=3)
        for keys, what in rows:
            t.add_row(keys, what)
        out.append(t)
    return out


class HelpScreen(ModalScreen[None]):
    DEFAULT_CSS = """
    HelpScreen { align: center middle; }
    HelpScreen > VerticalScroll { width: 100%; max-width: 110; height: 100%;
                                  border: round $accent; background: $surface;
                                  padding: 0 1; }
    HelpScreen .section { margin-bottom: 1; }
    """
    BINDINGS: ClassVar[list] = [
        Binding("escape,question_mark,q", "close", "close"),
        Binding("down,j", "scroll(1)", show=False),
        Binding("up,k", "scroll(-1)", show=False),
        Binding("pagedown,space", "scroll(10)", show=False),
        Binding("pageup", "scroll(-10)", show=False),
    ]

    def __init__(self) -> None:
        super().__init__()
        self.tables = key_tables()

    def compose(self) -> ComposeResult:
        with VerticalScroll():
            yield Static(Text("Keys — Escape closes; arrows / PageDown scroll",
                              style="bold"), classes="section")
            for table in self.tables:
                yield Static(table, classes="section")

    def on_mount(self) -> None:
        self.query_one(VerticalScroll).focus()

    def action_scroll(self, lines: int) -> None:
        self.query_one(VerticalScroll).scroll_relative(y=lines, animate=False)

    def action_close(self) -> None:
        self.dismiss(None)
