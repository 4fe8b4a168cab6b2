"""The app meets faults (issue 13, items 2, 3, 5): SIGHUP / SIGTERM with unsaved edits
then recovery at the next start; a bad kit loaded from the kit editor; a read-only song;
a kit outside its folder; a second instance on the same file."""
from __future__ import annotations

import os
import signal
import stat
import subprocess
import sys

import pytest

from drumtutor.core.base import paths
from drumtutor.core.edit import recovery
from drumtutor.core.edit.loading import open_song_or_kit
from tests.tui.conftest import SIZE, make_app, wait_until


@pytest.fixture(autouse=True)
def _offer_own(monkeypatch):
    # Both runs (the one that dies, the next start) happen in this one test process.
    import drumtutor.tui.recovery

    monkeypatch.setattr(drumtutor.tui.recovery, "OFFER_OWN", True)


def _open(song_file):
    kit, song, _ = open_song_or_kit(song_file)
    return make_app(kit, song, song_path=song_file)


async def _edit(pilot, app, n=4):
    """Four unsaved edits in the song editor (strikes on free cells)."""
    rev = app.doc.revision
    for _ in range(n):
        await pilot.press("right", "space")
    await wait_until(pilot, lambda: app.doc.revision >= rev + n)
    assert app.doc.dirty


@pytest.mark.parametrize("sig", [signal.SIGHUP, signal.SIGTERM])
async def test_signal_with_unsaved_edits_then_recovery_at_next_start(song_file, sig):
    app = _open(song_file)
    on_disk = song_file.read_text()
    async with app.run_test(size=SIZE) as pilot:
        await _edit(pilot, app)
        edited = app.doc.snapshot()[1]
        os.kill(os.getpid(), sig)
        await wait_until(pilot, lambda: app.recovery.signalled == sig)
        await pilot.pause()
        # written at once: a SIGKILL after the SIGTERM (a shutdown) loses nothing
        assert list(paths.recovery_dir().glob("*.json"))
        if sig == signal.SIGTERM:  # the app asks, as ctrl+q does (drumtutor/tui/files.py)
            assert "SIGTERM" in str(app.screen.query_one("Label").render())
    if sig == signal.SIGHUP:
        assert app.return_code == 128 + sig
    assert song_file.read_text() == on_disk  # the user's file is untouched
    rec_dir = paths.recovery_dir()
    files = list(rec_dir.glob("*.json"))
    assert len(files) == 1
    assert stat.S_IMODE(files[0].stat().st_mode) == 0o600
    assert stat.S_IMODE(rec_dir.stat().st_mode) == 0o700
    # Next start: offered; the diff shows the change; restore brings the edits back.
    app2 = _open(song_file)
    async with app2.run_test(size=SIZE) as pilot:
        await wait_until(pilot, lambda: app2.recovery is not None
                         and app2.recovery.offered is not None)
        assert "+" in app2.recovery.offered.diff()
        await pilot.press("down", "enter")  # show the differences
        await pilot.pause()
        assert "DiffScreen" in type(app2.screen).__name__
        await pilot.press("escape")
        await pilot.pause()
        await pilot.press("enter")  # restore
        await wait_until(pilot, lambda: app2.doc.dirty)
        assert app2.doc.song.blocks == edited.blocks
        assert "restored" in app2.message
        await pilot.press("ctrl+s")
        await wait_until(pilot, lambda: not app2.doc.dirty)
        await pilot.pause(0.8)
    assert not list(rec_dir.glob("*.json"))  # saved: nothing left to recover


async def test_discard_removes_the_recovery_and_keeps_the_file(song_file):
    kit, song, _ = open_song_or_kit(song_file)
    recovery.write(recovery.key_for(song_file), kit, song, song_file)
    app = _open(song_file)
    async with app.run_test(size=SIZE) as pilot:
        await wait_until(pilot, lambda: app.recovery is not None
                         and app.recovery.offered is not None)
        await pilot.press("down", "down", "enter")
        await pilot.pause()
        assert "discarded" in app.message and not app.doc.dirty
    assert not list(paths.recovery_dir().glob("*.json"))


async def test_autosave_after_idle_seconds(song_file, monkeypatch):
    import drumtutor.tui.recovery as tr

    monkeypatch.setattr(tr, "IDLE_S", 0.3)
    app = _open(song_file)
    async with app.run_test(size=SIZE) as pilot:
        await _edit(pilot, app, 1)
        key = recovery.key_for(song_file)
        await wait_until(pilot, lambda: (paths.recovery_dir() / f"{key}.json").exists())
        rec = recovery.find(key)
        assert rec is not None
        assert rec.restore()[1].blocks == app.doc.song.blocks
        await pilot.press("ctrl+q")
        await pilot.pause()
        await pilot.press("ctrl+q")  # asked twice: quit without saving, on purpose
    assert not (paths.recovery_dir() / f"{key}.json").exists()


async def test_crash_writes_recovery(song_file):
    app = _open(song_file)
    with pytest.raises(RuntimeError, match="boom"):
        async with app.run_test(size=SIZE) as pilot:
            await _edit(pilot, app, 2)

            def boom():
                raise RuntimeError("boom")

            app.call_later(boom)
            await pilot.pause()
            await pilot.pause()
    assert recovery.find(recovery.key_for(song_file)) is not None


async def test_second_instance_on_the_same_file_is_warned(song_file):
    other = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])  # noqa: ASYNC220
    try:
        d = paths.recovery_dir()
        d.mkdir(parents=True, exist_ok=True)
        (d / f"{recovery.key_for(song_file)}.lock").write_text(str(other.pid))
        app = _open(song_file)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.pause()
            assert f"another drumtutor (pid {other.pid})" in app.message
    finally:
        other.kill()
        other.wait()


async def test_kit_editor_load_of_a_hostile_kit_keeps_the_app(song_file, tmp_path, monkeypatch):
    bad = tmp_path / "huge.toml"
    bad.write_text("format_version = 1\nname = \"x\"\nversion = " + "9" * 5000 + "\n")
    monkeypatch.chdir(tmp_path)
    app = _open(song_file)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2")
        rev = app.doc.revision
        await pilot.press("o")
        await pilot.pause()
        await pilot.press(*"huge.toml", "enter")
        await pilot.pause()
        assert app.is_running and app.doc.revision == rev, app.message
        assert "huge.toml: invalid TOML: a number is too long" in app.message
        # any exception out of a load: one line, the app runs on
        import drumtutor.tui.files

        def explode(*a, **k):
            raise RuntimeError("decoder\nexploded")

        monkeypatch.setattr(drumtutor.tui.files, "load_kit_report", explode)
        await pilot.press("o")
        await pilot.pause()
        await pilot.press(*"huge.toml", "enter")
        await pilot.pause()
        assert app.is_running and app.message == "huge.toml: decoder\\nexploded"


async def test_read_only_song_asks_before_it_is_replaced(song_file):
    os.chmod(song_file, 0o444)
    before = song_file.read_text()
    app = _open(song_file)
    async with app.run_test(size=SIZE) as pilot:
        await _edit(pilot, app, 1)
        await pilot.press("ctrl+s")
        await pilot.pause()
        assert "read-only" in str(app.screen.query_one("Label").render())
        await pilot.press("enter")  # the default: no
        await pilot.pause()
        assert song_file.read_text() == before and app.doc.dirty
        await pilot.press("ctrl+s")
        await pilot.pause()
        await pilot.press("y")  # yes, replace it
        await wait_until(pilot, lambda: not app.doc.dirty)
    assert song_file.read_text() != before


async def test_outside_sound_asks_and_shows_the_path(song_file, tmp_path, monkeypatch):
    from tests.hardening.conftest import secret, with_sound

    kits = song_file.parent.parent / "kits"
    other = kits / "other.toml"
    other.write_text((kits / "default.toml").read_text())
    (kits / "other-sounds").symlink_to(kits / "default-sounds")
    key = secret(tmp_path / "private" / "key.wav")
    with_sound(other, str(key))
    monkeypatch.chdir(kits)
    app = _open(song_file)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f2", "o")
        await pilot.pause()
        await pilot.press(*"other.toml", "enter")
        await pilot.pause()
        assert str(key) in str(app.screen.query_one("Label").render())
        await pilot.press("enter")  # the default: no
        await pilot.pause()
        assert app.doc.kit.path != other.resolve()
        await pilot.press("o")
        await pilot.pause()
        await pilot.press(*"other.toml", "enter")
        await pilot.pause()
        await pilot.press("y")  # yes
        await pilot.pause()
        assert app.doc.kit.path == other.resolve()
        assert str(key) in app.doc.kit.accepted_outside


async def test_import_that_raises_anything_keeps_the_app(song_file, tmp_path, monkeypatch):
    import drumtutor.tui.importer

    mid = tmp_path / "x.mid"
    mid.write_bytes(b"MThd")

    def explode(*a, **k):
        raise ValueError("mido\ncould not")

    monkeypatch.setattr(drumtutor.tui.importer, "_song", explode)
    app = _open(song_file)
    async with app.run_test(size=SIZE) as pilot:
        rev = app.doc.revision
        drumtutor.tui.importer.run(app, str(mid), mid)
        await pilot.pause()
        assert app.is_running and app.doc.revision == rev
        assert app.message == f"{mid}: mido\\ncould not"
