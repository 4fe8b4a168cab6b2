"""core.aot: the live stream's mixer and the sixel encoder compiled ahead of time give the
numpy twins' (and so the numba kernels') samples and bytes bit for bit, and with them the
live stream never loads numba."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from core import aot
from core.audio.mixer import Mixer
from core.render.encode import sixel, sixel_np
from tests.audio.test_npmix import ROOT, busy_bank, mixed_in_blocks

needs_compiler = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                                    reason="no C compiler: the kernel cannot be built here")


@needs_compiler
def test_the_kernel_built_ahead_of_time_mixes_the_same_samples(tmp_path, monkeypatch):
    path = aot.build(tmp_path)
    assert path.name.startswith(aot.module_name())
    compiled = aot.load(path)
    assert sorted(compiled) == sorted(aot.KERNELS)
    monkeypatch.setattr(aot, "_loaded", dict(compiled))
    for seed in (3, 11):  # steals, chokes, shortened fades, more strokes than slots
        b, strokes = busy_bank(seed)
        ev = b.events(strokes)
        want = Mixer(b, engine="numpy").render(ev)
        assert np.array_equal(Mixer(b, engine="auto").render(ev), want)
        # block by block, irregular blocks, the state carried
        assert np.array_equal(mixed_in_blocks(Mixer(b, engine="auto"), ev, len(want), seed),
                              want)
    rng = np.random.default_rng(5)
    frames = [(rng.integers(0, 256, (h, w)) % k).astype(np.uint8)  # at most 255 colours
              for h, w, k in ((1, 1, 255), (7, 13, 3), (60, 97, 255), (361, 640, 40))]
    frames.append(np.zeros((0, 4), np.uint8))
    for idx in frames:
        assert sixel._bands_compiled(idx, compiled["sixel_bands"]) == sixel_np.encode_bands(idx)
    # Built again for the same source: the same name, the old file replaced, no other left.
    again = aot.build(tmp_path)
    assert again == path and sorted(p.name for p in tmp_path.iterdir()) == [path.name]


def test_a_kernel_built_for_another_source_is_not_used(tmp_path, monkeypatch):
    monkeypatch.setattr(aot, "HERE", tmp_path)
    monkeypatch.setattr(aot, "_loaded", {})
    for name in aot.SOURCES:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / "core" / name, tmp_path / name)
    before = aot.module_name()
    edited = tmp_path / "audio" / "kernel.py"
    edited.write_text(edited.read_text() + "\n# edited\n")
    assert aot.module_name() != before  # an edit names another module
    (tmp_path / (before + ".cpython-311-x86_64-linux-gnu.so")).write_bytes(b"stale")
    assert aot.kernel("mix_block") is None  # nothing for this source: numba then
    assert aot.kernel("sixel_bands") is None


@needs_compiler
def test_the_live_stream_plays_without_numba_once_built():
    if aot.kernel("mix_block") is None:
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
        "import numpy as np\n"
        "from core.render.encode import sixel\n"
        "img = (np.arange(36 * 40 * 3) % 251).astype(np.uint8).reshape(36, 40, 3)\n"
        "assert sixel.encode(img).startswith('\\x1bPq')\n"  # a frame of the view
        "assert 'numba' not in sys.modules, 'numba loaded'\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       check=False, timeout=120, env={**os.environ, "DRUMTUTOR_AUDIO": "null"})
    assert r.returncode == 0, r.stderr
