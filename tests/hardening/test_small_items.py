"""The smaller findings of issue 25 (item 6), each as the tester met it, on the command line:
control characters in titles and file names reach the terminal escaped (``timeline``, the
non-tty listing, ``check``, error lines, a writer's summary); a bad option value is one
line; ``check`` on compressed files; ``mirror`` of a kit whose sounds folder has an internal
link that ``check`` accepts."""
from __future__ import annotations

import gzip
import os
import shutil
from pathlib import Path

import pytest

from drumtutor.core.base.terminal_text import Shown, shown
from tests.cli.conftest import cli

from .conftest import ROOT

# A window title, a screen clear, an 8-bit CSI and a right-to-left override.
HOSTILE = "Evil\x1b]0;pwned\x07\x1b[2J\x9b31m\u202egnos"
ESCAPED = "Evil\\x1b]0;pwned\\x07\\x1b[2J\\x9b31m\\u202egnos"
RAW = ("\x1b", "\x07", "\x9b", "\u202e")


def toml_escaped(text: str) -> str:
    return "".join(c if c.isprintable() and c not in '"\\' else f"\\u{ord(c):04x}"
                   for c in text)


@pytest.fixture
def hostile_song(tmp_path) -> Path:
    shutil.copytree(ROOT / "kits", tmp_path / "kits", ignore=shutil.ignore_patterns(".*"))
    (tmp_path / "songs").mkdir()
    text = (ROOT / "songs" / "rock-beat.toml").read_text().splitlines()
    text = [f'title = "{toml_escaped(HOSTILE)}"' if ln.startswith("title =") else ln
            for ln in text]
    p = tmp_path / "songs" / "evil.toml"
    p.write_text("\n".join(text) + "\n")
    return p


def no_raw_controls(text: str) -> None:
    for c in RAW:
        assert c not in text, (c, text[:300])


def test_shown_escapes_controls_and_keeps_text():
    assert shown(HOSTILE) == ESCAPED
    assert shown("a\nb\tc\r") == "a\\nb\\tc\\r"
    assert shown("a\nb\tc", keep="\n") == "a\nb\\tc"
    assert shown("Café 🥁 drum\u200dkit ½") == "Café 🥁 drum\u200dkit ½"  # printable: kept
    assert shown("\x00\x7f\x85\u2028\u2066") == "\\x00\\x7f\\x85\\u2028\\u2066"


def test_the_shown_stream_escapes_what_is_written(capsys):
    import sys

    s = Shown(sys.stdout)
    s.write(f"{HOSTILE}\n")
    s.flush()
    assert capsys.readouterr().out == f"{ESCAPED}\n"


def test_timeline_shows_a_hostile_title_escaped(hostile_song):
    r = cli("timeline", hostile_song)
    assert r.returncode == 0, r.stderr
    no_raw_controls(r.stdout)
    assert r.stdout.splitlines()[0].startswith(f"{ESCAPED}: ")


def test_the_non_tty_listing_shows_a_hostile_title_escaped(hostile_song):
    r = cli(hostile_song)  # stdout is a pipe: the listing instead of the app
    assert r.returncode == 0, r.stderr
    no_raw_controls(r.stdout + r.stderr)
    assert f"song: {ESCAPED} — 4/4" in r.stdout


def test_check_shows_a_hostile_title_escaped(hostile_song):
    r = cli("check", hostile_song)
    assert r.returncode == 0, r.stderr
    no_raw_controls(r.stdout)
    assert ESCAPED in r.stdout


def test_a_hostile_file_name_is_escaped_in_errors_and_summaries(hostile_song):
    folder = hostile_song.parent
    bad = folder / f"no{HOSTILE}.toml"
    r = cli("check", bad)
    assert r.returncode == 1
    no_raw_controls(r.stdout + r.stderr)
    r = cli("timeline", bad)
    assert r.returncode == 1
    no_raw_controls(r.stdout + r.stderr)
    assert f"no{ESCAPED}.toml" in r.stderr
    out = folder / f"o{HOSTILE}.mid"
    plain = folder / "plain.toml"  # a title MIDI can hold: only the file name is hostile
    shutil.copy(ROOT / "songs" / "rock-beat.toml", plain)
    r = cli("export-midi", plain, "-o", out)
    assert r.returncode == 0, r.stderr
    assert out.is_file()  # the file has the name asked for; only its display is escaped
    no_raw_controls(r.stdout + r.stderr)
    assert f"o{ESCAPED}.mid: " in r.stdout


@pytest.mark.parametrize("args,start", [
    (["render-audio", "songs/rock-beat.toml", "-o", "x.wav", "--tempo", "fast"],
     "drumtutor: render-audio: argument --tempo: invalid float value: 'fast'"),
    (["snapshot", "kits/default.toml", "-o", "x.png", "--msaa", "many"],
     "drumtutor: snapshot: argument --msaa: invalid int value: 'many'"),
    (["timeline", "songs/rock-beat.toml", "--block", "1.5"],
     "drumtutor: timeline: argument --block: invalid int value: '1.5'"),
    (["--max-fps", "lots"], "drumtutor: argument --max-fps: invalid float value: 'lots'"),
    (["songs/rock-beat.toml", "--graphics", "ascii"],
     "drumtutor: argument --graphics: invalid choice: 'ascii'"),
    (["render-audio"], "drumtutor: render-audio: the following arguments are required"),
])
def test_a_bad_option_is_one_line(tmp_path, args, start):
    r = cli(*args, cwd=ROOT)
    assert r.returncode == 2
    lines = (r.stdout + r.stderr).splitlines()
    assert len(lines) == 1 and lines[0].startswith(start), lines
    assert "usage:" not in lines[0]


def test_check_reads_a_gzipped_humanoid_and_refuses_other_compressed_files(tmp_path):
    wrl = ROOT / "drumtutor" / "core" / "hanim" / "drummer"
    shutil.copytree(wrl, tmp_path / "drummer", ignore=shutil.ignore_patterns("*.py",
                                                                          "__pycache__"))
    gz = tmp_path / "drummer" / "drummer.wrl.gz"
    gz.write_bytes(gzip.compress((wrl / "drummer.wrl").read_bytes()))
    r = cli("check", gz)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.startswith(f"{gz}: ") and "joints" in r.stdout
    for name in ("song.toml.gz", "kit.gz", "song.toml.xz"):
        f = tmp_path / name
        f.write_bytes(gzip.compress((ROOT / "songs" / "rock-beat.toml").read_bytes()))
        r = cli("check", f)
        assert r.returncode == 1
        lines = (r.stdout + r.stderr).splitlines()
        assert len(lines) == 1 and lines[0].startswith(f"{f}: a compressed file"), lines
        assert "UTF-8" not in lines[0]  # not read as TOML


def test_mirror_copies_a_sounds_folder_with_an_internal_link(tmp_path):
    kits = tmp_path / "kits"
    kits.mkdir()
    shutil.copytree(ROOT / "kits" / "default-sounds", kits / "k-sounds")
    os.symlink("snare-head-1.wav", kits / "k-sounds" / "alias.wav")  # inside the folder
    text = (ROOT / "kits" / "default.toml").read_text()
    assert '"snare-head-1.wav"' in text
    (kits / "k.toml").write_text(text.replace('"snare-head-1.wav"', '"alias.wav"', 1))
    r = cli("check", kits / "k.toml")
    assert r.returncode == 0, r.stdout + r.stderr
    out = tmp_path / "m.toml"
    r = cli("mirror", kits / "k.toml", "-o", out)
    assert r.returncode == 0, r.stdout + r.stderr
    copied = tmp_path / "m-sounds" / "alias.wav"
    assert copied.is_file() and not copied.is_symlink()
    assert copied.read_bytes() == (kits / "k-sounds" / "snare-head-1.wav").read_bytes()
    r = cli("check", out)
    assert r.returncode == 0, r.stdout + r.stderr
