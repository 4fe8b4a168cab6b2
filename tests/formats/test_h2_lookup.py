"""Hydrogen kit lookup and numbers (issue 25, items 1 and 6): a song's ``<drumkit>`` is a kit
only when it is an installed kit's name or a folder holding ``drumkit.xml`` inside the song's
folder tree (or Hydrogen's kit folders); samples stay inside the kit's folder, links
resolved; a number too large for the arithmetic after it is refused in one line naming
the Hydrogen file. Every import here runs ``drumtutor import`` as a subprocess, with a
fake HOME."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import ROOT
from tests.formats.test_hydrogen import instrument, small_kit, write_wav

KEY = b"-----BEGIN OPENSSH PRIVATE KEY----- not really, but private"


@pytest.fixture
def home(tmp_path) -> Path:
    """A fake home with a private key and a shell profile, and no Hydrogen kits."""
    h = tmp_path / "home"
    (h / ".ssh").mkdir(parents=True)
    (h / ".ssh" / "id_ed25519").write_bytes(KEY)
    os.chmod(h / ".ssh" / "id_ed25519", 0o600)
    (h / ".bashrc").write_text("export PS1='$ '\n")
    return h


def run_import(home: Path, cwd: Path, *args: str) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "DRUMTUTOR_HYDROGEN_KITS"}
    env.update(HOME=str(home), PYTHONPATH=str(ROOT),
               DRUMTUTOR_HYDROGEN_KITS=str(home / "no-kits-here"))
    return subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", *args], cwd=cwd,
                          env=env, capture_output=True, text=True, timeout=120, check=False)


def h2song(path: Path, drumkit: str, layers: list[tuple[str, float, float]],
           note: str = "<position>0</position><velocity>0.8</velocity>",
           size: str = "192") -> Path:
    """A one-pattern song whose kick names ``drumkit`` and plays ``layers``."""
    inst = instrument(0, "Kick", layers).replace("<name>", f"<drumkit>{drumkit}</drumkit><name>", 1)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(
        f"<song><version>1.2.0</version><bpm>100</bpm><name>groove</name>"
        f"<instrumentList>{inst}</instrumentList><patternList><pattern><name>A</name>"
        f"<size>{size}</size><denominator>4</denominator><noteList><note>{note}"
        f"<instrument>0</instrument></note></noteList></pattern></patternList>"
        f"<patternSequence><group><patternID>A</patternID></group></patternSequence></song>")
    return path


def assert_refused(r: subprocess.CompletedProcess, *words: str) -> None:
    assert r.returncode == 1, (r.stdout, r.stderr)
    lines = [ln for ln in (r.stdout + r.stderr).splitlines() if ln.strip()]
    assert len(lines) == 1, lines
    assert "Traceback" not in lines[0] and "unexpected error" not in lines[0], lines[0]
    for w in words:
        assert w in lines[0], (w, lines[0])


def no_key_anywhere(folder: Path) -> None:
    for p in folder.rglob("*"):
        if p.is_file() and not p.is_symlink():
            assert KEY not in p.read_bytes(), f"{p} holds the private key"


@pytest.mark.parametrize("drumkit", ["~/.bashrc", "~", "~/.ssh", "/etc/passwd"])
def test_a_song_naming_a_private_file_as_its_kit_is_refused_and_copies_nothing(
        tmp_path, home, drumkit):
    work = tmp_path / "project" / "songs"
    song = h2song(work / "groove.h2song", drumkit, [(".ssh/id_ed25519", 0, 1)])
    r = run_import(home, work, "groove.h2song", "-o", "groove.toml")
    assert_refused(r, "groove.h2song", "<drumkit>", "not a Hydrogen drumkit")
    assert sorted(p.name for p in work.iterdir()) == [song.name]  # nothing written
    no_key_anywhere(tmp_path / "project")


def test_a_kit_outside_the_songs_folder_tree_is_refused(tmp_path, home):
    # A real drumkit, but in the home folder, not beside the song: the song may not
    # make it the kit (its samples could name anything in it).
    evil = home / "evil"
    evil.mkdir()
    write_wav(evil / "k.wav")
    (evil / "drumkit.xml").write_text(
        "<drumkit_info><name>Evil</name><instrumentList>"
        + instrument(0, "Kick", [("../.ssh/id_ed25519", 0, 0.5), ("k.wav", 0.5, 1)])
        + "</instrumentList></drumkit_info>")
    work = tmp_path / "project" / "songs"
    h2song(work / "groove.h2song", "~/evil", [("k.wav", 0, 1)])
    r = run_import(home, work, "groove.h2song", "-o", "groove.toml")
    assert_refused(r, "groove.h2song", "<drumkit>", "outside the song's folder tree")
    assert not (work / "groove.toml").exists() and not (work / "groove-kit-sounds").exists()


def test_samples_leading_out_of_a_kit_in_the_songs_tree_are_left_out(tmp_path, home):
    project = tmp_path / "project"
    kit = project / "kits" / "Mine"
    small_kit(kit)
    # A link inside the kit's folder to the key, and a name climbing out to it.
    os.symlink(home / ".ssh" / "id_ed25519", kit / "snare-link.wav")
    work = project / "songs"
    h2song(work / "groove.h2song", "../kits/Mine",
           [("k1.wav", 0, 0.3), ("snare-link.wav", 0.3, 0.6),
            ("../../../home/.ssh/id_ed25519", 0.6, 1)])
    r = run_import(home, work, "groove.h2song", "-o", "groove.toml")
    assert r.returncode == 0, r.stderr
    assert r.stdout.count("lies outside the drumkit's folder: layer left out") == 2, r.stdout
    assert (work / "groove-kit-sounds" / "k1.wav").is_file()
    no_key_anywhere(project)


def test_a_link_inside_a_kit_folder_is_not_copied_on_a_kit_import(tmp_path, home):
    kit = tmp_path / "Tiny"
    small_kit(kit)
    (kit / "s.wav").unlink()
    os.symlink(home / ".ssh" / "id_ed25519", kit / "s.wav")  # the snare's only sample
    out = tmp_path / "out"
    out.mkdir()
    r = run_import(home, out, str(kit), "-o", "tiny.toml")
    assert r.returncode == 0, r.stderr
    assert "Snare: sample 's.wav' lies outside the drumkit's folder" in r.stdout
    assert not (out / "tiny-sounds" / "s.wav").exists()
    no_key_anywhere(out)


def test_an_installed_kit_is_found_by_name_only(tmp_path, home):
    kits = home / "no-kits-here"
    small_kit(kits / "Tiny")
    work = tmp_path / "project" / "songs"
    h2song(work / "groove.h2song", "Tiny", [("k1.wav", 0, 1)])
    r = run_import(home, work, "groove.h2song", "-o", "groove.toml")
    assert r.returncode == 0, r.stderr
    assert (work / "groove-kit-sounds" / "k1.wav").is_file()
    h2song(work / "other.h2song", "Nope", [("k1.wav", 0, 1)])
    r = run_import(home, work, "other.h2song", "-o", "other.toml")
    assert_refused(r, "other.h2song", "<drumkit>", "no installed Hydrogen drumkit 'Nope'")


@pytest.mark.parametrize("note,size,place", [
    ("<position>0</position><velocity>1e308</velocity>", "192", "<velocity>"),
    ("<position>0</position><velocity>-1e308</velocity>", "192", "<velocity>"),
    ("<position>1e308</position><velocity>0.8</velocity>", "192", "<position>"),
    ("<position>0</position><velocity>0.8</velocity>", "1e308", "<size>"),
])
def test_a_huge_number_in_a_song_is_one_line_naming_the_song(tmp_path, home, note, size, place):
    work = tmp_path / "project" / "songs"
    h2song(work / "groove.h2song", "Tiny", [("k1.wav", 0, 1)], note=note, size=size)
    kit = ROOT / "kits" / "default.toml"
    r = run_import(home, work, "groove.h2song", "--kit", str(kit), "-o", "groove.toml")
    assert_refused(r, "groove.h2song", place, "out of range")
    assert "default.toml" not in r.stderr  # the song is at fault, not the --kit file
    assert not (work / "groove.toml").exists()


def test_a_huge_layer_bound_in_a_kit_is_one_line_naming_the_kit(tmp_path, home):
    kit = tmp_path / "Tiny"
    small_kit(kit)
    xml = kit / "drumkit.xml"
    xml.write_text(xml.read_text().replace("<max>1</max>", "<max>1e308</max>", 1))
    r = run_import(home, tmp_path, str(kit), "-o", "tiny.toml")
    assert_refused(r, "drumkit.xml", "<max>", "out of range")
    assert not (tmp_path / "tiny.toml").exists()
