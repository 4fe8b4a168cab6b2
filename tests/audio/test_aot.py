"""core.audio.aot: the live stream's kernel compiled ahead of time gives the numpy mixer's
(and so the numba kernel's) samples bit for bit, and with it the live stream never loads
numba."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from core.audio import aot
from core.audio.mixer import Mixer

from .test_npmix import ROOT, busy_bank

needs_compiler = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                                    reason="no C compiler: the kernel cannot be built here")


@needs_compiler
def test_the_kernel_built_ahead_of_time_mixes_the_same_samples(tmp_path, monkeypatch):
    path = aot.build(tmp_path)
    assert path.name.startswith(aot.module_name())
    compiled = aot.load(path)
    monkeypatch.setattr(aot, "_loaded", [compiled])
    for seed in (3, 11):  # steals, chokes, shortened fades, more strokes than slots
        b, strokes = busy_bank(seed)
        ev = b.events(strokes)
        want = Mixer(b, engine="numpy").render(ev)
        assert np.array_equal(Mixer(b, engine="auto").render(ev), want)
        m = Mixer(b, engine="auto")  # block by block, irregular blocks, the state carried
        out = np.zeros_like(want)
        rng = np.random.default_rng(seed)
        a = e = 0
        while a < len(out):
            n = int(rng.integers(1, 3000))
            e = m.mix_into(out[a:a + n], a, ev, e)
            a += n
        assert np.array_equal(out, want)
    # Built again for the same source: the same name, the old file replaced, no other left.
    again = aot.build(tmp_path)
    assert again == path and sorted(p.name for p in tmp_path.iterdir()) == [path.name]


def test_a_kernel_built_for_another_source_is_not_used(tmp_path, monkeypatch):
    monkeypatch.setattr(aot, "HERE", tmp_path)
    monkeypatch.setattr(aot, "_loaded", [])
    for name in ("kernel.py", "voices.py"):
        shutil.copy(ROOT / "core" / "audio" / name, tmp_path / name)
    before = aot.module_name()
    (tmp_path / "kernel.py").write_text((tmp_path / "kernel.py").read_text() + "\n# edited\n")
    assert aot.module_name() != before  # an edit names another module
    (tmp_path / (before + ".cpython-311-x86_64-linux-gnu.so")).write_bytes(b"stale")
    assert aot.kernel() is None  # nothing for this source: the mixer loads numba


@needs_compiler
def test_the_live_stream_plays_without_numba_once_built():
    if aot.kernel() is None:
        pytest.skip("make setup has not built the kernel in this checkout")
    code = (
        "import sys\n"
        "from core.song.files import load_song\n"
        "from core.transport import Transport\n"
        f"song, kit = load_song({str(ROOT / 'songs' / 'rock-beat.toml')!r})\n"
        "import time\n"
        "tr = Transport.for_song(kit, song)\n"  # the device (miniaudio's null one here)
        "tr.play(0.0)\n"
        "time.sleep(1.5)\n"
        "tr.stop()\n"
        "time.sleep(0.2)\n"
        "handed, error = tr.output.frames_handed(), tr.output.error\n"
        "tr.close()\n"
        "assert error is None, error\n"
        "assert handed > 44100, handed\n"
        "assert 'numba' not in sys.modules, 'numba loaded'\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       check=False, timeout=120, env={**os.environ, "DRUMTUTOR_AUDIO": "null"})
    assert r.returncode == 0, r.stderr
