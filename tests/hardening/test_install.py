"""Item 7 of issue 13: a real install. Builds the wheel, installs it into a fresh virtual
environment outside the checkout and runs the packaged default song from another folder.

The third-party dependencies come from this checkout's environment (a .pth line) so the
test needs no network; the program itself, its kit, sounds, songs and drummer come only
from the wheel (checked: ``core`` is imported from the new environment)."""
from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from .conftest import ROOT


def _run(cmd, cwd, env=None, timeout=300):
    p = subprocess.run([str(c) for c in cmd], check=False, cwd=cwd, capture_output=True, text=True,
                       timeout=timeout, env=env)
    assert p.returncode == 0, f"{cmd}: {p.stdout}\n{p.stderr}"
    return p.stdout


# Slow (a wheel built, the kernels compiled, a virtual environment made: ~20 s quiet,
# ~50 s on a loaded 2-core machine): `make slow-test`, the second step of .ci/run.
@pytest.mark.slow
def test_wheel_installs_and_runs_outside_the_checkout(tmp_path):
    dist = tmp_path / "dist"
    _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q",
          "-w", dist, ROOT], cwd=tmp_path)
    (wheel,) = dist.glob("drumtutor-*.whl")
    names = set(zipfile.ZipFile(wheel).namelist())
    for must in ("drumtutor/_data/kits/default.toml", "drumtutor/_data/kits/default-sounds/kick-1.wav",
                 "drumtutor/_data/songs/rock-beat.toml", "drumtutor/core/hanim/drummer/drummer.wrl"):
        assert must in names, must
    # The kernels compiled ahead of time (setup.py, drumtutor/core/compiled/aot.py): a wheel for this platform.
    assert [n for n in names if n.startswith("drumtutor/core/compiled/_aot_") and n.endswith(".so")], names
    assert "-py3-none-any" not in wheel.name, wheel.name
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", venv], cwd=tmp_path)
    py = venv / "bin" / "python"
    purelib = Path(_run([py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                        cwd=tmp_path).strip())
    # Install the wheel with this environment's pip into the new one (no network).
    _run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", purelib,
          wheel], cwd=tmp_path)
    (purelib / "zz-deps.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    anywhere = tmp_path / "somewhere-else"
    anywhere.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH",)}
    env["DRUMTUTOR_HOME"] = str(tmp_path / "home")
    env["DRUMTUTOR_AUDIO"] = "null"
    where = _run([py, "-c", "import drumtutor.core.base.paths as p; print(p.INSTALLED, p.DEFAULT_SONG)"],
                 cwd=anywhere, env=env).split()
    assert where[0] == "True" and where[1].startswith(str(purelib)), where
    song = Path(where[1])
    cli = [py, "-m", "drumtutor.cli"]
    out = _run([*cli, "check", song], cwd=anywhere, env=env)
    assert "ok: song 'Rock beat'" in out
    out = _run([*cli, "timeline", song], cwd=anywhere, env=env)
    assert "strokes" in out
    wav = anywhere / "rock.wav"
    _run([*cli, "render-audio", song, "-o", wav], cwd=anywhere, env=env)
    assert wav.stat().st_size > 44100 * 4
    # The drummer of a song never seen (no cache) is solved and checked by the wheel's
    # compiled IK and collision kernels: numba is never imported (a kernel called with other
    # argument types would fall back to numba with a warning: an error here).
    no_numba = {**env, "DRUMTUTOR_CACHE": "off"}
    _run([py, "-W", "error::RuntimeWarning", "-c",
          ("import sys\nfrom drumtutor.cli import main\n"
           f"assert main(['check-motion', {str(song)!r}]) == 0\n"
           "from drumtutor.core.compiled import aot\n"
           "assert aot.kernel('solve_frames') and aot.kernel('mix_block')\n"
           "assert 'numba' not in sys.modules, 'numba loaded'\n")], cwd=anywhere, env=no_numba)
    # Without a file the app opens the packaged default song (text form without a terminal).
    out = _run([*cli], cwd=anywhere, env=env)
    assert "song: Rock beat" in out
