"""The engine's layers point one way (COMMON: kit/song models -> timeline -> motion ->
audio/render -> cli/tui): a module imports only from its own layer or the ones below."""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PKG = ROOT / "drumtutor"


def imported(path: Path) -> set[str]:
    """Every module a file imports, at the top or inside a function."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return out


def offenders(files, forbidden: tuple[str, ...]) -> list[str]:
    return sorted(f"{f.relative_to(ROOT)} imports {m}" for f in files for m in imported(f)
                  if m.startswith(forbidden))


def test_timeline_is_below_motion():
    assert offenders(sorted((PKG / "core" / "timeline").glob("*.py")),
                     ("drumtutor.core.motion", "drumtutor.core.render", "drumtutor.core.audio", "drumtutor.cli", "drumtutor.tui")) == []


def test_motion_is_below_render_audio_and_the_front_ends():
    files = sorted((PKG / "core" / "motion").glob("*.py"))
    assert files
    assert offenders(files, ("drumtutor.core.render", "drumtutor.core.audio", "drumtutor.cli", "drumtutor.tui", "textual")) == []


def test_models_are_below_the_timeline():
    files = [*sorted((PKG / "core" / "kit").glob("*.py")),
             *sorted((PKG / "core" / "song").glob("*.py"))]
    assert offenders(files, ("drumtutor.core.timeline", "drumtutor.core.motion", "drumtutor.core.render", "drumtutor.core.audio",
                             "drumtutor.cli", "drumtutor.tui")) == []
