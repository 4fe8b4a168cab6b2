"""Compiles numba's kernels once, at set-up (``make setup`` runs this after installing), so
the first start of the app does not wait ~20 s for them (numba keeps what it compiled in
its cache, ``__pycache__`` beside the modules or ``$NUMBA_CACHE_DIR``), as pip compiles a
package's ``.pyc`` files when it installs it. Nothing of the user's is read or written:
the shipped kit and demo song, the performance cache off.

Run by hand: ``.venv/bin/python scripts/precompile.py``. Prints the time it took."""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ["DRUMTUTOR_CACHE"] = "off"  # solve the drummer: the IK kernels compile


def main() -> int:
    import numpy as np

    from core import lazyjit, paths
    from core.audio.mixer import Mixer, VoiceBank
    from core.kit.files import load_kit
    from core.motion.check import check_performance
    from core.motion.performance import Performance
    from core.render.encode import sixel
    from core.song.files import load_song

    t0 = time.monotonic()
    lazyjit.materialize()
    kit = load_kit(paths.DEFAULT_KIT)
    song, kit = load_song(paths.DEFAULT_SONG, kit)
    check_performance(Performance.build(kit, song, song.tempo))  # IK, planner, collisions
    sixel.encode(np.zeros((12, 16, 3), np.uint8))
    Mixer(VoiceBank.from_kit(kit, song), engine="numba").warm()
    print(f"numba's kernels compiled (or found in its cache) in {time.monotonic() - t0:.1f} s")
    # The live stream's mixer and the sixel encoder as an extension module of their own:
    # the app plays and draws without loading numba (core/aot.py). Needs a C compiler;
    # without one the app loads numba to play.
    t0 = time.monotonic()
    try:
        from core import aot

        if aot.kernel("mix_block") is None:
            aot.build()
        print(f"the live mixer and sixel encoder compiled ahead of time in "
              f"{time.monotonic() - t0:.1f} s")
    except Exception as exc:  # noqa: BLE001 - optional: the app loads numba to play then
        print(f"note: the live mixer was not compiled ahead of time ({exc}); "
              "the app will load numba to play")
    return 0


if __name__ == "__main__":
    sys.exit(main())
