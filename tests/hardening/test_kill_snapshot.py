"""``snapshot`` killed while it saves (issue 25: 3 of 60 kills left a 0-byte PNG, the old one
gone): 30 SIGKILLs at random moments of repeated saves, through the kill script a user
runs; after each the PNG is the old one or the new one, whole, and the next save leaves
no temp file. The kill moments are random, the check after each is not: it holds
whenever the kill lands."""
from __future__ import annotations

import subprocess
import sys

import pytest

from .conftest import ROOT


# Slow (30 snapshot processes started and killed: ~80 s on a loaded 2-core machine, the
# longest of `make test` after the wheel): `make slow-test`, the second step of .ci/run.
@pytest.mark.slow
def test_a_killed_snapshot_leaves_the_old_png_or_the_new_one():
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "kill_during_save.py"),
                        "--writer", "snapshot", "--trials", "30", "--seed", "25"],
                       cwd=ROOT, capture_output=True, text=True, timeout=600, check=False)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "snapshot: 30 trials, 0 damaged, 0 temp files left" in r.stdout, r.stdout
