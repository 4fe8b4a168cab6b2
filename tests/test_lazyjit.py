"""drumtutor.core.compiled.lazyjit: kernels are plain wrappers until one is called; after that every kernel,
and any defined later (a module imported after numba was loaded), is numba's own
dispatcher, so kernels that call kernels compile."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_kernels_load_numba_at_the_first_call_and_call_each_other():
    code = (
        "import sys\n"
        "from drumtutor.core.compiled.lazyjit import njit, LazyKernel, loaded\n"
        "@njit(cache=False)\n"
        "def inner(x):\n    return x + 1\n"
        "@njit(cache=False)\n"
        "def outer(x):\n    return inner(x) * 2\n"
        "assert type(outer) is LazyKernel and 'numba' not in sys.modules and not loaded()\n"
        "assert outer(3) == 8 and loaded() and 'numba' in sys.modules\n"
        "assert type(outer) is not LazyKernel\n"
        # Defined after numba is in (the audio kernel's module imported after the IK ran).
        "@njit(cache=False)\n"
        "def inner2(x):\n    return x + 2\n"
        "@njit(cache=False)\n"
        "def outer2(x):\n    return inner2(x) * 3\n"
        "assert type(inner2) is not LazyKernel and outer2(1) == 9\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       check=False)
    assert r.returncode == 0, r.stderr


def test_the_audio_kernel_imported_after_the_ik_compiles():
    """A cold start without the kernels compiled ahead of time: the IK loads numba first,
    the mixing kernel's module later."""
    code = (
        "import sys, numpy as np\n"
        "from drumtutor.core.compiled import aot\n"
        "aot._loaded.update(dict.fromkeys(aot.KERNELS))\n"  # as if never built

        "from drumtutor.core.song.files import load_song\n"
        "from drumtutor.core.motion.plan import reach_table\n"
        f"song, kit = load_song({str(ROOT / 'songs' / 'rock-beat.toml')!r})\n"
        "reach_table(kit)\n"
        "assert 'numba' in sys.modules and 'drumtutor.core.audio.kernel' not in sys.modules\n"
        "from drumtutor.core.audio.mixer import Mixer, VoiceBank\n"
        "m = Mixer(VoiceBank.from_kit(kit, song, 44100), engine='numba'); m.warm()\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       check=False, env={**__import__("os").environ, "DRUMTUTOR_CACHE": "off"})
    assert r.returncode == 0, r.stderr


def test_without_numba_a_first_call_raises_instead_of_loading_it_on_that_thread_only():
    code = (
        "import sys, threading\n"
        "from drumtutor.core.compiled.lazyjit import njit, without_numba, NeedsNumba, loaded\n"
        "@njit(cache=False)\n"
        "def f(x):\n    return x + 1\n"
        "try:\n"
        "    with without_numba():\n        f(1)\n"
        "    raise SystemExit('no NeedsNumba')\n"
        "except NeedsNumba:\n    pass\n"
        "assert not loaded() and 'numba' not in sys.modules\n"
        "with without_numba():\n"
        "    t = threading.Thread(target=lambda: f(1)); t.start(); t.join()\n"  # another thread
        "assert loaded()\n"
        "with without_numba():\n    assert f(2) == 3\n")  # loaded: kernels simply run
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       check=False)
    assert r.returncode == 0, r.stderr
