"""Hostile files: random damage to real kit and song files must end in a clean one-line
error (or a valid load), never in another exception and never in a hang."""
from __future__ import annotations

import random
import tomllib
from pathlib import Path

import pytest

from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.kit.files import load_kit
from drumtutor.core.song.files import load_song

ROOT = Path(__file__).resolve().parents[2]
KIT = ROOT / "kits" / "default.toml"
SONG = ROOT / "songs" / "funk-16ths.toml"

JUNK = ['"x"', "-1", "1e400", "nan", "[]", "{}", "true", '"../../../etc/passwd"', "999999",
        '""', "[1, 2]", '{ a = 1 }', "0.0", '"\\u0000"']


def _mutate_text(text: str, rng: random.Random) -> str:
    lines = text.splitlines()
    for _ in range(rng.randint(1, 4)):
        i = rng.randrange(len(lines))
        how = rng.randrange(6)
        if how == 0:  # delete a line
            del lines[i]
        elif how == 1:  # duplicate a line (duplicate keys, duplicate tables)
            lines.insert(i, lines[i])
        elif how == 2 and "=" in lines[i]:  # replace a value by junk
            key = lines[i].split("=", 1)[0]
            lines[i] = f"{key}= {rng.choice(JUNK)}"
        elif how == 3:  # flip a character
            line = lines[i]
            if line:
                k = rng.randrange(len(line))
                lines[i] = line[:k] + chr(rng.randrange(32, 127)) + line[k + 1:]
        elif how == 4:  # truncate the file
            lines = lines[: i + 1]
        else:  # swap two lines
            j = rng.randrange(len(lines))
            lines[i], lines[j] = lines[j], lines[i]
        if not lines:
            lines = [""]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("seed", range(6))
def test_damaged_kits_fail_cleanly(tmp_path, seed):
    rng = random.Random(seed)
    text = KIT.read_text()
    for n in range(40):
        p = tmp_path / f"k{n}.toml"
        p.write_text(_mutate_text(text, rng))
        try:
            load_kit(p)
        except DrumtutorError as exc:
            assert "\n" not in str(exc) and str(exc).startswith(str(p))


@pytest.mark.parametrize("seed", range(6))
def test_damaged_songs_fail_cleanly(tmp_path, seed):
    rng = random.Random(1000 + seed)
    text = SONG.read_text().replace('kit = "../kits/default.toml"', f'kit = "{KIT.as_posix()}"')
    for n in range(40):
        p = tmp_path / f"s{n}.toml"
        p.write_text(_mutate_text(text, rng))
        try:
            load_song(p)
        except DrumtutorError as exc:
            assert "\n" not in str(exc) and str(exc).startswith(str(p))


def test_binary_and_huge_input(tmp_path):
    p = tmp_path / "bin.toml"
    p.write_bytes(bytes(range(256)) * 4)
    with pytest.raises(DrumtutorError, match="not UTF-8"):
        load_song(p)
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 5000 + "]" * 5000 + "\n")
    with pytest.raises(DrumtutorError):
        load_kit(deep)
    # A valid TOML file of the wrong kind is an error about its keys, not a crash.
    other = tmp_path / "other.toml"
    other.write_text('[tool]\nname = "x"\n')
    assert tomllib.loads(other.read_text())
    with pytest.raises(DrumtutorError):
        load_kit(other)
