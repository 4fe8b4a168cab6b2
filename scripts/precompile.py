"""Compiles numba's kernels once, at set-up (``make setup`` runs this after installing), so
the first start of the app does not wait ~20 s for them (numba keeps what it compiled in
its cache, ``__pycache__`` beside the modules or ``$NUMBA_CACHE_DIR``), as pip compiles a
package's ``.pyc`` files when it installs it. Nothing of the user's is read or written:
the shipped kit and demo song, the performance cache off.

Then the kernels the app runs are compiled once more, ahead of time, into an extension
module that needs no numba at all (drumtutor/core/compiled/aot.py); ``--if-stale`` does only that, and only
when the module is missing or was built for other kernel sources (``make setup`` runs it
every time, so an edited kernel is compiled again).

Run by hand: ``.venv/bin/python scripts/precompile.py``. Prints the time it took."""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ["DRUMTUTOR_CACHE"] = "off"  # solve the drummer: the IK kernels compile


def main() -> int:
    if sys.argv[1:] == ["--if-stale"]:  # make setup, every time: only a stale module
        return build_ahead_of_time()
    import numpy as np

    from drumtutor.core.audio.mixer import Mixer, VoiceBank
    from drumtutor.core.base import paths
    from drumtutor.core.compiled import lazyjit
    from drumtutor.core.kit.files import load_kit
    from drumtutor.core.motion.check import check_performance
    from drumtutor.core.motion.performance import Performance
    from drumtutor.core.render.encode import sixel
    from drumtutor.core.song.files import load_song

    t0 = time.monotonic()
    lazyjit.materialize()
    kit = load_kit(paths.DEFAULT_KIT)
    song, kit = load_song(paths.DEFAULT_SONG, kit)
    check_performance(Performance.build(kit, song, song.tempo))  # IK, planner, collisions
    sixel.encode(np.zeros((12, 16, 3), np.uint8))
    Mixer(VoiceBank.from_kit(kit, song), engine="numba").warm()
    print(f"numba's kernels compiled (or found in its cache) in {time.monotonic() - t0:.1f} s")
    return build_ahead_of_time()


def build_ahead_of_time() -> int:
    """The live mixer, the sixel encoder and the IK as an extension module of their own:
    the app plays, draws and builds drummers without loading numba (drumtutor/core/compiled/aot.py), built
    when it is missing or was built for other kernel sources. Needs a C compiler; without
    one numba's kernels are used."""
    from drumtutor.core.compiled import aot

    if aot.disabled():  # DRUMTUTOR_AOT=off: numba's kernels only, nothing built
        return 0
    if aot.kernel("mix_block") is not None:
        return 0  # the module of these sources is there

    t0 = time.monotonic()
    try:
        aot.build()
    except Exception as exc:  # noqa: BLE001 - optional: numba's kernels are used then
        print(f"note: the kernels were not compiled ahead of time ({exc}); "
              "numba's will be used (more memory, and a first drummer waits for them)")
        return 0
    print(f"the live mixer, the sixel encoder and the IK compiled ahead of time in "
          f"{time.monotonic() - t0:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
