"""The app exits 129 after SIGHUP (the SSH link dropped), as the README says: the app runs
in a pseudo-terminal of its own, like a user's, and gets SIGHUP once the kernel says it
catches it (``SigCgt`` in /proc/PID/status): the test does not guess when that is."""
from __future__ import annotations

import os
import pty
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import ROOT

pytestmark = pytest.mark.skipif(not Path("/proc/self/status").is_file(),
                                reason="needs /proc to see the app's signal handlers")


def catches(pid: int, sig: int) -> bool:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("SigCgt:"):
            return bool(int(line.split()[1], 16) >> (sig - 1) & 1)
    return False


def pump(fd: int, wait_s: float) -> None:
    """Reads what the app writes, so it never blocks on a full terminal."""
    ready, _, _ = select.select([fd], [], [], wait_s)
    if ready:
        try:
            os.read(fd, 65536)
        except OSError:
            pass


def test_sighup_ends_the_app_with_129(tmp_path, song_file):
    master, slave = pty.openpty()
    env = {**os.environ, "PYTHONPATH": str(ROOT), "TERM": "xterm-256color"}
    env.pop("TMUX", None)
    p = subprocess.Popen([sys.executable, "-m", "drumtutor.cli", str(song_file), "--graphics",
                          "none"], stdin=slave, stdout=slave, stderr=slave, cwd=tmp_path,
                         env=env, start_new_session=True)
    os.close(slave)
    try:
        end = time.monotonic() + 120
        while not catches(p.pid, signal.SIGHUP):
            assert p.poll() is None, f"the app ended first ({p.returncode})"
            assert time.monotonic() < end, "the app never set its SIGHUP handler"
            pump(master, 0.1)
        p.send_signal(signal.SIGHUP)
        end = time.monotonic() + 60
        while p.poll() is None:
            assert time.monotonic() < end, "the app did not end after SIGHUP"
            pump(master, 0.2)
        assert p.returncode == 128 + signal.SIGHUP
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
        os.close(master)
