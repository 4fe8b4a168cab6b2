"""drumtutor: a terminal drum-kit tutor (your kit, your rhythm, a 3D drummer playing it).

The package is laid out by role; dependencies point one way, from the bottom up:

- ``drumtutor.core``: the engine, which never imports Textual (see its docstring);
- ``drumtutor.cli``: the ``drumtutor`` command and its subcommands;
- ``drumtutor.tui``: the Textual app the bare ``drumtutor`` command starts.
"""
from __future__ import annotations

__version__ = "0.1.0"
