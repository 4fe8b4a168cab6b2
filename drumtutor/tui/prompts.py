"""Small modal prompts: choose one of a few options (the part types a parent accepts), type
one line (a value, a path, a title), or answer a yes/no question.

A typed line that is wrong keeps the prompt open with the text as typed and says what is
wrong under it (Escape cancels); an empty Enter says so instead of closing silently.

Enter answers a prompt within the key itself (``PromptInput``, ``ChoiceList``): Textual's
Input and OptionList post a message that the screen would see later, after keys typed
behind Enter (a save, say) had already run.
"""
from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import ClassVar

from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.screen import ModalScreen
from textual.widgets import Input, Label, OptionList, Static
from textual.widgets.option_list import Option


class ChoiceList(OptionList):
    """An OptionList whose Enter (or click) chooses at once."""

    def action_select(self) -> None:
        option = self.highlighted_option
        screen = self.screen
        if option is not None and not option.disabled and isinstance(screen, ChoiceScreen):
            screen.dismiss(option.id)


class PromptInput(Input):
    """An Input whose Enter answers its prompt at once."""

    async def action_submit(self) -> None:
        screen = self.screen
        if isinstance(screen, TextScreen):
            screen.submit(self.value)


class ChoiceScreen(ModalScreen[str | None]):
    """Dismissed with the chosen option's id, or None on Escape."""

    DEFAULT_CSS = """
    ChoiceScreen { align: center middle; }
    ChoiceScreen > Vertical { width: 60; max-width: 95%; height: auto; max-height: 80%;
                              border: round $accent; background: $surface; padding: 0 1; }
    ChoiceScreen OptionList { height: auto; max-height: 20; }
    """
    BINDINGS: ClassVar[list] = [Binding("escape", "cancel", "cancel")]

    def __init__(self, title: str, options: list[tuple[str, str]]) -> None:
        super().__init__()
        self.title_text = title
        self.options = options  # (id, label)

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Label(self.title_text)
            yield ChoiceList(*[Option(label, id=oid) for oid, label in self.options])

    def on_mount(self) -> None:
        self.query_one(OptionList).focus()

    def action_cancel(self) -> None:
        self.dismiss(None)


class ConfirmScreen(ChoiceScreen):
    """A question with a few answers (the first is the safe default); y / n answer the
    common yes/no directly."""

    BINDINGS: ClassVar[list] = [
        Binding("escape", "cancel", "cancel"),
        Binding("y", "answer('yes')", "yes", show=False),
        Binding("n", "answer('no')", "no", show=False),
    ]

    def __init__(self, question: str, options: list[tuple[str, str]] | None = None) -> None:
        super().__init__(question, options or [("no", "no"), ("yes", "yes")])

    def action_answer(self, oid: str) -> None:
        if any(o == oid for o, _ in self.options):
            self.dismiss(oid)


Check = Callable[[str], str | None]  # the typed text -> what is wrong with it, or None


class TextScreen(ModalScreen[str | None]):
    """One line of text; dismissed with it on Enter, or None on Escape. ``check`` says what
    is wrong with a text (the prompt then stays open with it); by default an empty line is
    refused with a word."""

    DEFAULT_CSS = """
    TextScreen { align: center middle; }
    TextScreen > Vertical { width: 72; max-width: 95%; height: auto; border: round $accent;
                            background: $surface; padding: 0 1; }
    TextScreen Label { width: 100%; }  /* a long title wraps instead of being cut */
    TextScreen #problem { color: $error; height: auto; }
    TextScreen #hint { color: $text-muted; height: auto; max-height: 8; }
    """
    BINDINGS: ClassVar[list] = [Binding("escape", "cancel", "cancel")]

    def __init__(self, title: str, placeholder: str = "", value: str = "",
                 check: Check | None = None, allow_empty: bool = False) -> None:
        super().__init__()
        self.title_text = title
        self.placeholder = placeholder
        self.initial = value  # shown selected: typing replaces it
        self.check = check
        self.allow_empty = allow_empty

    def compose(self) -> ComposeResult:
        with Vertical():
            yield Label(self.title_text)
            yield PromptInput(self.initial, placeholder=self.placeholder)
            yield Static("", id="problem")
            yield Static("", id="hint")

    @property
    def input(self) -> Input:
        return self.query_one(Input)

    @property
    def problem(self) -> str:
        return str(self.query_one("#problem", Static).render())

    def on_mount(self) -> None:
        self.input.focus()

    def say(self, problem: str) -> None:
        """Shows what is wrong under the text (kept as typed); the bell as everywhere."""
        self.query_one("#problem", Static).update(problem)
        self.app.bell()

    def submit(self, text: str) -> None:
        """Enter: the text is checked; accepted, the prompt closes with it."""
        problem = self.check(text) if self.check is not None else None
        if problem is None and not text.strip() and not self.allow_empty:
            problem = "type a value, or Escape to cancel"
        if problem:
            self.say(problem)
            return
        self.dismiss(text)

    def on_input_changed(self, event: Input.Changed) -> None:
        self.query_one("#problem", Static).update("")

    def action_cancel(self) -> None:
        self.dismiss(None)


class PathScreen(TextScreen):
    """A file name; Tab completes it from the folders on disk (as a shell does): a unique
    match is filled in, several fill their common start and are listed under the line."""

    def __init__(self, title: str, value: str = "", check: Check | None = None,
                 placeholder: str = "folder/NAME.toml", base: Path | None = None) -> None:
        super().__init__(f"{title}   (Tab completes)", placeholder, value, check)
        self.base = base  # relative names complete from here (default: the working folder)

    def complete(self) -> None:
        inp = self.input
        text = inp.value
        done, matches = complete_path(text, self.base)
        if done != text:
            inp.value = done
            inp.cursor_position = len(done)
        hint = self.query_one("#hint", Static)
        if len(matches) > 1:
            hint.update("  ".join(matches[:40]) + (" …" if len(matches) > 40 else ""))
        elif not matches:
            hint.update("no file or folder starts so")
        else:
            hint.update("")


def complete_path(text: str, base: Path | None = None) -> tuple[str, list[str]]:
    """``text`` completed as far as the files on disk allow, and the names that match
    (folders with a trailing /). ``~`` is understood; the text keeps the user's spelling;
    a relative name is looked up from ``base`` (default: the working folder)."""
    head, _, stem = text.rpartition("/")
    folder = Path(os.path.expanduser(head + "/" if head or text.startswith("/") else "."))
    if text.startswith("/") and not head:
        folder = Path("/")
    if base is not None and not folder.is_absolute():
        folder = Path(base) / folder
    try:
        names = sorted(e.name + ("/" if e.is_dir() else "") for e in os.scandir(folder)
                       if e.name.startswith(stem) and (stem.startswith(".") or
                                                       not e.name.startswith(".")))
    except OSError:
        return text, []
    if not names:
        return text, []
    common = os.path.commonprefix(names)
    prefix = text[: len(text) - len(stem)]
    return prefix + common, names
