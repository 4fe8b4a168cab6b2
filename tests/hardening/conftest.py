"""Hostile kits and songs, made from the default kit in a temp folder."""
from __future__ import annotations

import copy
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_KIT = ROOT / "kits" / "default.toml"
DEFAULT_SONG = ROOT / "songs" / "rock-beat.toml"


@pytest.fixture
def kit_copy(tmp_path, default_kit):
    """The default kit saved as tmp/project/kits/k.toml (with k-sounds/), and its text."""
    from drumtutor.core.kit.files import save_kit

    kits = tmp_path / "project" / "kits"
    kits.mkdir(parents=True)  # saves never create folders
    path = kits / "k.toml"
    save_kit(copy.deepcopy(default_kit), path)
    return path


def with_sound(kit_path: Path, sound: str, old: str = "snare-head-1.wav") -> Path:
    """The kit file with one level's sound replaced by ``sound`` (as written)."""
    text = kit_path.read_text()
    assert f'"{old}"' in text
    kit_path.write_text(text.replace(f'"{old}"', _toml_str(sound), 1))
    return kit_path


def _toml_str(s: str) -> str:
    import json

    return json.dumps(s)


def secret(path: Path, data: bytes = b"RIFF-secret-key-material", mode: int = 0o600) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data)
    os.chmod(path, mode)
    return path


def cli(*args, cwd=None, env=None, timeout=120):
    """``drumtutor ARGS`` as a subprocess: (exit code, stdout, stderr)."""
    e = dict(os.environ)
    e.update(env or {})
    p = subprocess.run([sys.executable, "-m", "drumtutor.cli", *map(str, args)], check=False, cwd=cwd or ROOT,
                       capture_output=True, text=True, timeout=timeout, env=e)
    return p.returncode, p.stdout, p.stderr


def assert_one_line_error(rc, out, err):
    assert rc == 1, (rc, out, err)
    text = (out + err).strip()
    assert "Traceback" not in text, text
    lines = [ln for ln in text.splitlines() if ln.strip()]
    assert lines, "no message"
    for ln in lines:
        assert ln.count(": ") >= 1, ln


# The app tests here use the TUI tests' song folder and their asyncio runner.
from tests.tui.conftest import pytest_pyfunc_call, song_file  # noqa: F401
