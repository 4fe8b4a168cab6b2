"""The command line as a user meets it: ``drumtutor ...`` as a subprocess, on copies of the
demo songs and the default kit in a private folder."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def cli(*args, cwd=None, timeout=120) -> subprocess.CompletedProcess:
    """``drumtutor ARGS`` as a subprocess; a hang (a FIFO opened for writing) fails the test
    through ``timeout`` instead of blocking the run."""
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "drumtutor.cli", *map(str, args)],
                          cwd=cwd or ROOT, env=env, capture_output=True, text=True,
                          timeout=timeout, check=False)


def one_line_error(r: subprocess.CompletedProcess) -> str:
    """The single line a refused command prints (exit 1), checked to be one."""
    assert r.returncode == 1, (r.returncode, r.stdout, r.stderr)
    lines = [ln for ln in (r.stdout + r.stderr).splitlines() if ln.strip()]
    assert len(lines) == 1, lines
    assert lines[0].startswith("drumtutor: ") and "Traceback" not in lines[0], lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    """songs/ and kits/ copied, and a MIDI file to import (a.mid)."""
    w = tmp_path_factory.mktemp("work")
    shutil.copytree(ROOT / "songs", w / "songs")
    shutil.copytree(ROOT / "kits", w / "kits", ignore=shutil.ignore_patterns(".*"))
    r = cli("export-midi", w / "songs" / "rock-beat.toml", "-o", w / "a.mid")
    assert r.returncode == 0, r.stderr
    return w
