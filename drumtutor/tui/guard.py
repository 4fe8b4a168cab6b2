"""What the app does when a load or a save meets a hostile or unlucky file: one line in
the status bar, a question before using a path outside its folder or replacing a
read-only file, and the app keeps running: a file must never cost the user their edits."""
from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from drumtutor.core.base.errors import from_exception


def load_error(exc: BaseException, path: Path | str | None) -> str:
    """Any exception of a load as the one-line ``FILE: where: message``."""
    return str(from_exception(exc, path))


def _ask(app, title: str, yes_label: str, on_yes: Callable[[], None]) -> None:
    from drumtutor.tui.prompts import ConfirmScreen

    def chosen(choice: str | None) -> None:
        if choice == "yes":
            on_yes()
        else:
            app.status("nothing changed", error=True)

    # the safe answer first (Enter); y / n answer directly
    app.push_screen(ConfirmScreen(title, [("no", "no, leave it"), ("yes", yes_label)]), chosen)


def ask_outside(app, exc, on_yes: Callable[[], None]) -> None:
    """Shows where an outside path leads and asks whether to use it."""
    shown = [str(p.path) for p in getattr(exc, "outside", []) if p.path is not None]
    if getattr(exc, "path", None) is not None and not shown:
        shown = [str(exc.path)]
    where = ", ".join(shown[:3]) + (f" (+{len(shown) - 3} more)" if len(shown) > 3 else "")
    _ask(app, f"{exc}\nuse the outside path {where}?", "yes, use it this time", on_yes)


def ask_replace_readonly(app, path: Path, on_yes: Callable[[], None]) -> None:
    _ask(app, f"{path} is read-only. Replace it anyway?", "yes, replace it", on_yes)
