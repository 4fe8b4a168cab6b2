"""Saves under faults (issue 13, item 5): a full disk leaves the old files and no partial
folder; a kill during a save never leaves a corrupt file, and its temp files are cleaned
at the next save; the command line refuses to replace a read-only file."""
from __future__ import annotations

import contextlib
import copy
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from drumtutor.core.base.atomic import SaveError, clean_stale_temps, write_text_atomic
from drumtutor.core.kit.files import load_kit, save_kit

from .conftest import DEFAULT_KIT, ROOT, assert_one_line_error, cli

needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="mounting a small tmpfs needs root")


@contextlib.contextmanager
def small_disk(tmp_path, size="1m"):
    mnt = tmp_path / "disk"
    mnt.mkdir()
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(mnt)],
                       check=False, capture_output=True, text=True)
    if p.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {p.stderr.strip()}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=False)


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.rglob("*") if ".tmp" in p.name)


@needs_root
def test_disk_full_during_mirror_leaves_nothing(tmp_path):
    with small_disk(tmp_path, "1m") as disk:
        out = disk / "lefty.toml"
        rc, o, e = cli("mirror", DEFAULT_KIT, "-o", out)
        assert_one_line_error(rc, o, e)
        assert "disk full" in e, e
        assert not out.exists() and not (disk / "lefty-sounds").exists()
        assert list(disk.iterdir()) == []


@needs_root
def test_disk_full_during_a_save_keeps_the_old_kit(tmp_path, default_kit):
    with small_disk(tmp_path, "4m") as disk:
        path = disk / "k.toml"
        save_kit(copy.deepcopy(default_kit), path)
        good = path.read_text()
        sounds = sorted(p.name for p in (disk / "k-sounds").iterdir())
        with contextlib.suppress(OSError), open(disk / "filler", "wb") as fh:
            while True:  # fill the disk to the last byte
                fh.write(b"\0" * 4096)
                fh.flush()
        kit = load_kit(path)
        kit.name = "changed " * 400
        with pytest.raises(SaveError, match="disk full"):
            save_kit(kit, path)
        assert path.read_text() == good
        assert sorted(p.name for p in (disk / "k-sounds").iterdir()) == sounds
        assert _leftovers(disk) == []
        # save-as with sounds into a new folder: no partial folder either
        with pytest.raises(SaveError, match="disk full"):
            save_kit(load_kit(path), disk / "other.toml")
        assert not (disk / "other.toml").exists() and not (disk / "other-sounds").exists()
        assert _leftovers(disk) == []


@needs_root
def test_disk_full_during_render_audio_and_gif(tmp_path):
    import numpy as np

    from drumtutor.core.base.errors import DrumtutorError
    from drumtutor.core.render.video import encode_gif

    with small_disk(tmp_path, "256k") as disk:
        rc, o, e = cli("render-audio", ROOT / "songs" / "rock-beat.toml", "-o", disk / "x.wav")
        assert_one_line_error(rc, o, e)
        assert "disk full" in e, e
        assert list(disk.iterdir()) == []
        rng = np.random.default_rng(1)
        frames = (rng.integers(0, 255, (64, 64, 3), dtype=np.uint8) for _ in range(200))
        with pytest.raises(DrumtutorError, match="disk full: nothing was changed"):
            encode_gif(disk / "x.gif", frames, 10, 200)
        assert list(disk.iterdir()) == []


def test_command_line_refuses_a_read_only_target(tmp_path, default_kit):
    out = tmp_path / "ro.toml"
    save_kit(copy.deepcopy(default_kit), out)
    os.chmod(out, 0o444)
    before = out.read_text()
    rc, o, e = cli("mirror", DEFAULT_KIT, "-o", out)
    assert_one_line_error(rc, o, e)
    assert "read-only" in e and out.read_text() == before


def test_stale_temp_files_are_cleaned_at_the_next_save(tmp_path):
    target = tmp_path / "song.toml"
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".song.toml.{dead.pid}.abcd1234.tmp"
    stale.write_text("half")
    live = tmp_path / f".song.toml.{os.getppid()}.abcd1234.tmp"  # a live writer's
    live.write_text("busy")
    old_style = tmp_path / ".song.toml.a1b2c3d4.tmp"
    old_style.write_text("half")
    os.utime(old_style, (time.time() - 600, time.time() - 600))
    write_text_atomic(target, "x = 1\n")
    assert not stale.exists() and not old_style.exists() and live.exists()
    assert clean_stale_temps(tmp_path) == []


_SAVER = r"""
import copy, sys
from pathlib import Path
from drumtutor.core.kit.files import load_kit, save_kit
kit = load_kit(sys.argv[1])
out = Path(sys.argv[2])
print("ready", flush=True)
n = 0
while True:
    n += 1
    kit.name = f"version {n} " + "x" * (n % 7) * 500
    save_kit(kit, out)
"""


def kill_trials(tmp_path: Path, trials: int, seed: int = 0) -> dict:
    """Saves a kit (text and sounds) over and over in a child process and SIGKILLs it at a
    random moment, ``trials`` times; after each kill the kit must load (old or new text)
    and the next save must leave no temp file. Returns the counts."""
    rng = random.Random(seed)
    out = tmp_path / "killed" / "k.toml"
    out.parent.mkdir()
    save_kit(load_kit(DEFAULT_KIT), out)
    corrupt = leftovers_after_next_save = killed_with_temp = 0
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    for _ in range(trials):
        p = subprocess.Popen([sys.executable, "-c", _SAVER, str(out), str(out)],
                             stdout=subprocess.PIPE, env=env, cwd=ROOT)
        p.stdout.readline()
        time.sleep(rng.uniform(0.0, 0.25))
        p.send_signal(signal.SIGKILL)
        p.wait()
        p.stdout.close()
        try:
            load_kit(out)
        except Exception:  # noqa: BLE001 - any failure to load is a corrupt file
            corrupt += 1
        if _leftovers(out.parent):
            killed_with_temp += 1
        kit = load_kit(out)
        save_kit(kit, out)  # the next save cleans what the killed one left
        if _leftovers(out.parent):
            leftovers_after_next_save += 1
    return {"trials": trials, "corrupt": corrupt, "killed_with_temp": killed_with_temp,
            "leftovers_after_next_save": leftovers_after_next_save}


def test_kill_during_save_never_corrupts_and_cleans_up(tmp_path):
    r = kill_trials(tmp_path, 8)
    assert r["corrupt"] == 0 and r["leftovers_after_next_save"] == 0, r


@pytest.mark.slow
def test_kill_during_save_many_trials(tmp_path):
    r = kill_trials(tmp_path, 200, seed=1)
    print(r)
    assert r["corrupt"] == 0 and r["leftovers_after_next_save"] == 0, r
