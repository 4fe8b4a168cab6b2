"""Fixtures: a copy of the default kit whose sounds are impulses (one amplitude per file,
so a rendered sample tells which file played), and small songs built in code."""
from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from drumtutor.core.kit.files import load_kit

from .helpers import write_impulse_wav

ROOT = Path(__file__).resolve().parents[2]


def sound_names() -> list[str]:
    return sorted(p.name for p in (ROOT / "kits" / "default-sounds").glob("*.wav"))


def impulse_amp(name: str, decoded: bool = True) -> float:
    """A distinct amplitude per file: 0.01 x (its index + 1); ``decoded``: as it reads back
    from 16 bits (miniaudio divides by 32768)."""
    amp = 0.01 * (sound_names().index(name) + 1)
    return round(amp * 32767) / 32768 if decoded else amp


def make_impulse_kit(folder: Path, rate: int = 44100):
    kit_path = folder / f"imp{rate}.toml"
    shutil.copy(ROOT / "kits" / "default.toml", kit_path)
    sounds = folder / f"imp{rate}-sounds"
    sounds.mkdir()
    for name in sound_names():
        write_impulse_wav(sounds / name, impulse_amp(name, decoded=False), length=16, rate=rate)
    return load_kit(kit_path)


@pytest.fixture()
def impulse_kit(tmp_path: Path):
    return make_impulse_kit(tmp_path)


@pytest.fixture()
def default_kit():
    return load_kit(ROOT / "kits" / "default.toml")
