"""Every ``-o`` writer of the command line keeps one rule (issue 25, item 4): a FIFO, a
device, a symbolic link and a read-only file are refused in one line and left as they
were; an existing file is replaced only with ``--force``, keeping its permission; the
rule is said in each command's ``--help``."""
from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from drumtutor.cli import outputs
from drumtutor.core.kit.model import sounds_dir_for

from .conftest import cli, one_line_error

SNAP = ["--size", "64x48", "--msaa", "0", "--no-drummer"]
VIDEO = ["--size", "64x36", "--seconds", "0.3", "--fps", "15"]

# writer -> (its arguments before -o, given the work folder; the output's suffix)
WRITERS = {
    "export-midi": (lambda w: ["export-midi", w / "songs" / "rock-beat.toml"], ".mid"),
    "export-groove": (lambda w: ["export-groove", w / "songs" / "rock-beat.toml"], ".txt"),
    "export-musicxml": (lambda w: ["export-musicxml", w / "songs" / "rock-beat.toml"],
                        ".musicxml"),
    "export-motion": (lambda w: ["export-motion", w / "songs" / "rock-beat.toml",
                                 "--seconds", "0.5"], ".json"),
    "render-audio": (lambda w: ["render-audio", w / "songs" / "rock-beat.toml", "--block", "1"],
                     ".wav"),
    "render-video": (lambda w: ["render-video", w / "songs" / "rock-beat.toml", *VIDEO], ".gif"),
    "snapshot": (lambda w: ["snapshot", w / "kits" / "default.toml", *SNAP], ".png"),
    "import": (lambda w: ["import", w / "a.mid", "--kit", w / "kits" / "default.toml"], ".toml"),
    "mirror": (lambda w: ["mirror", w / "kits" / "default.toml"], ".toml"),
}
NAMES = sorted(WRITERS)


def command(work: Path, name: str, out: Path, *extra) -> list:
    return [*WRITERS[name][0](work), "-o", out, *extra]


def out_path(work: Path, name: str, case: str) -> Path:
    folder = work / "out" / f"{name}-{case}"
    folder.mkdir(parents=True)
    return folder / f"o{WRITERS[name][1]}"


@pytest.mark.parametrize("name", NAMES)
def test_a_fifo_is_refused_without_opening_it(work, name):
    out = out_path(work, name, "fifo")
    os.mkfifo(out)
    # A writer that opened the FIFO would block until a reader came: the timeout fails it.
    line = one_line_error(cli(*command(work, name, out, "--force"), timeout=60))
    assert line == f"drumtutor: {out}: is a FIFO (named pipe), not a file; nothing written"
    assert stat.S_ISFIFO(os.lstat(out).st_mode)
    assert sorted(p.name for p in out.parent.iterdir()) == [out.name]


@pytest.mark.parametrize("name", NAMES)
def test_a_symbolic_link_is_refused_and_its_target_kept(work, name):
    out = out_path(work, name, "link")
    target = out.parent / "elsewhere.dat"
    target.write_bytes(b"the user's own file")
    os.symlink(target, out)
    line = one_line_error(cli(*command(work, name, out, "--force")))
    assert line == f"drumtutor: {out}: is a symbolic link, not a file; nothing written"
    assert os.path.islink(out) and target.read_bytes() == b"the user's own file"


@pytest.mark.parametrize("name", NAMES)
def test_a_read_only_file_is_refused_even_with_force(work, name):
    out = out_path(work, name, "ro")
    out.write_bytes(b"keep me")
    os.chmod(out, 0o444)
    line = one_line_error(cli(*command(work, name, out, "--force")))
    assert line == f"drumtutor: {out}: is read-only; nothing written"
    assert out.read_bytes() == b"keep me" and stat.S_IMODE(out.stat().st_mode) == 0o444


@pytest.mark.parametrize("name", NAMES)
def test_an_existing_file_is_replaced_only_with_force_keeping_its_mode(work, name):
    out = out_path(work, name, "exists")
    out.write_bytes(b"an older output")
    os.chmod(out, 0o640)
    line = one_line_error(cli(*command(work, name, out)))
    assert line == f"drumtutor: {out}: exists; nothing written (--force replaces it)"
    assert out.read_bytes() == b"an older output"
    r = cli(*command(work, name, out, "--force"))
    assert r.returncode == 0, r.stderr
    assert out.read_bytes() != b"an older output" and out.stat().st_size > 0
    assert stat.S_IMODE(out.stat().st_mode) == 0o640  # never more than it had
    assert [p.name for p in out.parent.iterdir() if ".tmp" in p.name] == []


@pytest.mark.skipif(os.geteuid() != 0, reason="making a device node needs root")
@pytest.mark.parametrize("name", NAMES)
def test_a_device_is_refused(work, name):
    out = out_path(work, name, "dev")
    os.mknod(out, 0o666 | stat.S_IFCHR, os.makedev(1, 3))  # a /dev/null of our own
    line = one_line_error(cli(*command(work, name, out, "--force")))
    assert line == f"drumtutor: {out}: is a device, not a file; nothing written"
    assert stat.S_ISCHR(os.lstat(out).st_mode)


def test_dev_null_is_refused_as_a_device(work):
    # Refused before anything is opened or renamed, so trying it on the real one is safe.
    line = one_line_error(cli("export-midi", work / "songs" / "rock-beat.toml", "-o",
                              "/dev/null"))
    assert line == "drumtutor: /dev/null: is a device, not a file; nothing written"
    assert stat.S_ISCHR(os.lstat("/dev/null").st_mode)


def test_a_sounds_folder_that_is_a_link_is_refused(work):
    out = work / "out" / "mirror-sounds-link" / "m.toml"
    out.parent.mkdir(parents=True)
    elsewhere = work / "out" / "mirror-sounds-link-elsewhere"
    elsewhere.mkdir()
    os.symlink(elsewhere, sounds_dir_for(out))
    line = one_line_error(cli("mirror", work / "kits" / "default.toml", "-o", out))
    assert line == (f"drumtutor: {sounds_dir_for(out)}: is a symbolic link, not a folder; "
                    "nothing written")
    assert list(elsewhere.iterdir()) == [] and not out.exists()


def test_the_cli_sounds_folder_rule_is_the_kit_models():
    p = Path("/x/my kit.v2.toml")
    assert outputs.sounds_folder(p) == sounds_dir_for(p)


def test_an_import_follows_the_rule_for_the_song_too(work):
    # It used to replace an existing song silently while OUT-kit.toml needed --force.
    out = work / "out" / "import-song" / "s.toml"
    out.parent.mkdir(parents=True)
    out.write_text("# the user's song\n")
    line = one_line_error(cli("import", work / "a.mid", "-o", out))
    assert "exists; nothing written (--force replaces it)" in line
    assert out.read_text() == "# the user's song\n"


@pytest.mark.parametrize("name", NAMES)
def test_the_rule_is_in_each_writers_help(name):
    r = cli(name, "--help")
    assert r.returncode == 0
    text = " ".join(r.stdout.split())
    assert "--force" in text and "replaced only with --force" in text, text
