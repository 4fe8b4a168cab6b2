"""drumtutor's engine, by role, from the bottom layer up (each imports only from below):

- ``base``: errors, paths, limits, atomic writes, confinement, TOML helpers, the disk cache;
- ``compiled``: numba loaded lazily, and the kernels compiled ahead of time;
- ``kit`` and ``song``: the models and their files; ``timeline``: strokes and tempo map;
- ``edit``: the open document, edited through undoable commands; recovery; opening files;
- ``ik``, ``hanim``: the generic solver and the humanoid figure; ``motion``: the drummer;
- ``audio`` (the mixer and the transport), ``render`` (the 3D view), ``formats`` (interchange).

Nothing under ``drumtutor.core`` imports Textual; ``drumtutor.tui`` drives this package.
"""
from __future__ import annotations
