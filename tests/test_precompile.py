"""``scripts/precompile.py`` (run by ``make setup``): numba's kernels compiled into its cache,
so that a later process finds them there instead of compiling."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from tests.conftest import ROOT


@pytest.mark.slow
def test_precompile_fills_numbas_cache_and_a_second_run_finds_it(tmp_path):
    # Without the module compiled ahead of time (as on a machine without a C compiler),
    # where every kernel the app and the drummer run is numba's: with it only the audio
    # engine that precompile asks for by name goes through numba.
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba"), "DRUMTUTOR_AOT": "off"}
    seen = []
    for _ in range(2):
        r = subprocess.run([sys.executable, str(ROOT / "scripts" / "precompile.py")], env=env,
                           capture_output=True, text=True, timeout=600, check=False)
        assert r.returncode == 0, r.stderr
        seen.append({p: p.stat().st_mtime_ns for p in (tmp_path / "numba").rglob("*.nb[ic]")})
    # the IK, collision, sixel and audio kernels' compiled code and indexes
    assert len([p for p in seen[0] if p.suffix == ".nbc"]) >= 5, sorted(seen[0])
    assert seen[1] == seen[0]  # the second run found them all: nothing compiled or written
