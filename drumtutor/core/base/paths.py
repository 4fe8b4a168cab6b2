"""Where the program's own files (default kit, demo songs) and the user's files live.

The default kit and the demo songs are ``kits/`` and ``songs/`` at the top of the checkout;
an installed copy (``pip install .``, pipx) carries the same two folders as package data in
``drumtutor/_data/`` (setup.py copies them there when building). The layout is kept (songs refer
to ``../kits/default.toml``), so both places work the same way.

The user's own files go to the platform's user folders (platformdirs): settings in the
config folder, imported kits in the data folder, the recovery files in the state folder
(``DRUMTUTOR_HOME=DIR`` moves all three under one folder: tests, portable set-ups).
"""
from __future__ import annotations

import os
from pathlib import Path

APP_NAME = "drumtutor"

PACKAGE_DIR = Path(__file__).resolve().parents[2]  # drumtutor/ (this file is core/base/paths.py)
_INSTALLED_DATA = PACKAGE_DIR / "_data"
_CHECKOUT = PACKAGE_DIR.parent

#: True when running from a wheel's install, False in a checkout (editable install too).
INSTALLED = (_INSTALLED_DATA / "kits" / "default.toml").is_file()
DATA_DIR = _INSTALLED_DATA if INSTALLED else _CHECKOUT
PROJECT_DIR = DATA_DIR  # the folder holding kits/ and songs/ (older name)
KITS_DIR = DATA_DIR / "kits"
SONGS_DIR = DATA_DIR / "songs"
DEFAULT_KIT = KITS_DIR / "default.toml"
DEFAULT_SONG = SONGS_DIR / "rock-beat.toml"


def _dirs():
    import platformdirs

    return platformdirs.PlatformDirs(APP_NAME, appauthor=False)


def _override(name: str) -> Path | None:
    # Tests and portable setups may move every user folder under one root.
    root = os.environ.get("DRUMTUTOR_HOME")
    return Path(root) / name if root else None


def user_config_dir() -> Path:
    return _override("config") or Path(_dirs().user_config_dir)


def user_data_dir() -> Path:
    return _override("data") or Path(_dirs().user_data_dir)


def user_state_dir() -> Path:
    return _override("state") or Path(_dirs().user_state_dir)


def user_cache_dir() -> Path:
    """Derived data kept between runs (drumtutor.core.base.diskcache); safe to delete."""
    return _override("cache") or Path(_dirs().user_cache_dir)


def user_kits_dir() -> Path:
    """Kits the user imported (saved from the app into their own folder)."""
    return user_data_dir() / "kits"


def recovery_dir() -> Path:
    return user_state_dir() / "recovery"
