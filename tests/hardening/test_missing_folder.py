"""A command told to write into a folder that is not there says so in one line and creates
nothing: a typo in a folder name must never leave new folders behind."""
from __future__ import annotations

import pytest

from tests.hardening.conftest import ROOT, cli

SONG = ROOT / "songs" / "rock-beat.toml"
KIT = ROOT / "kits" / "default.toml"
GMD = ROOT.parent / "shared" / "testdata" / "gmd" / "gmd_drummer3__session1__1_rock_105_beat_4-4.mid"

COMMANDS = [
    ("export-midi", SONG, "x.mid"),
    ("export-musicxml", SONG, "x.musicxml"),
    ("export-groove", SONG, "x.txt"),
    ("export-motion", SONG, "x.json"),
    ("render-audio", SONG, "x.wav"),
    ("render-video", SONG, "x.gif"),
    ("snapshot", SONG, "x.png"),
    ("mirror", KIT, "x.toml"),
    ("import", GMD, "x.toml"),
]


@pytest.mark.parametrize("command, source, name", COMMANDS, ids=[c[0] for c in COMMANDS])
def test_a_missing_output_folder_is_one_line_and_nothing_is_created(tmp_path, command,
                                                                    source, name):
    if not source.is_file():
        pytest.skip(f"{source} absent")
    out = tmp_path / "typo" / "deeper" / name
    rc, _out, err = cli(command, source, "-o", out)
    assert rc == 1
    assert err.count("\n") == 1 and err.startswith("drumtutor: "), err
    assert f"the folder {out.parent} does not exist: nothing was written" in err, err
    assert not (tmp_path / "typo").exists()  # (the user's cache folder may be made)
