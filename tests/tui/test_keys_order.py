"""Keys reach their handlers in the order they were typed, whatever arrives in one read.

Over a laggy SSH link, a paste or a macro, several keys come in one read of the terminal.
Textual handles a key on one of three paths (an app's priority binding at once, an
Input's typing in the focused widget, every other binding after the key has bubbled up
through each ancestor's queue), so a key could overtake the ones before it: ``Home F5``
played from the old place, a digit typed into a prompt came before the backspace typed
ahead of it. ``drumtutor/tui/app.py`` now runs each key to its end before the next.

The tests here meet the app as a user does: the app runs as a subprocess on a real
pseudo-terminal, a burst of keys goes in one ``write``, and the result is read back from
the song the app saves (ctrl+s in the same burst) — never a sleep and a hope. Pilot tests
show the same order inside one process.
"""
from __future__ import annotations

import fcntl
import os
import select
import signal
import struct
import subprocess
import sys
import termios
import threading
import time
from pathlib import Path

import pytest

from drumtutor.core.edit.loading import open_song_or_kit
from tests.tui.conftest import make_app, wait_until

ROOT = Path(__file__).resolve().parents[2]

# What an xterm sends for these keys.
HOME = "\x1b[H"
END = "\x1b[F"
F5 = "\x1b[15~"
RIGHT = "\x1b[C"
DOWN = "\x1b[B"
ENTER = "\r"
BACKSPACE = "\x7f"
CTRL_S = "\x13"
CTRL_Q = "\x11"
PASTE_START, PASTE_END = "\x1b[200~", "\x1b[201~"

STARTUP_S = 120.0  # a first start may compile kernels on a loaded machine: generous
SAVE_S = 60.0


class PtyApp:
    """drumtutor on a pseudo-terminal of 120x40, in a private HOME; what it writes is
    drained by a thread (a full pty would block the app) and kept for ``wait_output``."""

    def __init__(self, tmp: Path, song: Path) -> None:
        home = tmp / "home"
        home.mkdir()
        env = {k: v for k, v in os.environ.items()
               if not k.startswith(("XDG_", "DRUMTUTOR_", "TEXTUAL"))}
        env.update(HOME=str(home), XDG_CONFIG_HOME=str(home / ".config"),
                   XDG_DATA_HOME=str(home / ".local/share"),
                   XDG_CACHE_HOME=str(home / ".cache"),
                   XDG_STATE_HOME=str(home / ".local/state"),
                   XDG_RUNTIME_DIR=str(home / "run"),
                   DRUMTUTOR_HOME=str(home / "drumtutor"), DRUMTUTOR_AUDIO="null",
                   DRUMTUTOR_SHARE="0", TERM="xterm-256color", COLORTERM="truecolor",
                   PYTHONPATH=str(ROOT))
        (home / "run").mkdir(mode=0o700)
        self.master, slave = os.openpty()
        fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 120, 0, 0))
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "drumtutor", str(song), "--graphics", "none"],
            stdin=slave, stdout=slave, stderr=slave, cwd=tmp, env=env,
            start_new_session=True, close_fds=True)
        os.close(slave)
        self._out = bytearray()
        self._lock = threading.Lock()
        self._reader = threading.Thread(target=self._drain, daemon=True)
        self._reader.start()

    def _drain(self) -> None:
        while True:
            try:
                ready, _, _ = select.select([self.master], [], [], 0.5)
                if not ready:
                    if self.proc.poll() is not None:
                        return
                    continue
                data = os.read(self.master, 65536)
            except OSError:
                return  # the app closed the terminal
            if not data:
                return
            with self._lock:
                self._out += data

    def output(self) -> bytes:
        with self._lock:
            return bytes(self._out)

    def wait_output(self, needle: bytes, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        while needle not in self.output():
            if self.proc.poll() is not None:
                raise AssertionError(f"the app ended ({self.proc.returncode}): "
                                     f"{self.output()[-2000:]!r}")
            if time.monotonic() > deadline:
                raise AssertionError(f"no {needle!r} on the screen within {timeout:g} s: "
                                     f"{self.output()[-2000:]!r}")
            time.sleep(0.05)

    def ready(self) -> None:
        """The editor is on the screen: the app reads keys in raw mode from now on."""
        self.wait_output(b"song editor", STARTUP_S)

    def write(self, keys: str) -> None:
        """``keys`` in one write: one read for the app."""
        data = keys.encode()
        assert os.write(self.master, data) == len(data)

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.write(CTRL_Q + CTRL_Q)
                self.proc.wait(timeout=20)
            except (OSError, subprocess.TimeoutExpired):
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=20)
        os.close(self.master)
        self._reader.join(timeout=5)


@pytest.fixture
def pty_app(tmp_path):
    apps: list[PtyApp] = []

    def start(song: Path) -> PtyApp:
        app = PtyApp(tmp_path, song)
        apps.append(app)
        app.ready()
        return app

    yield start
    for app in apps:
        app.close()


def saved(path: Path, after: tuple[int, int] | None, timeout: float = SAVE_S):
    """The song as saved at ``path`` once it was written (again, if ``after`` is the
    ``stamp`` it had), read back through the project's loader."""
    deadline = time.monotonic() + timeout
    while not path.exists() or (after is not None and stamp(path) == after):
        if time.monotonic() > deadline:
            raise AssertionError(f"{path} was not saved within {timeout:g} s")
        time.sleep(0.05)
    _, song, _ = open_song_or_kit(path)
    return song


def stamp(path: Path) -> tuple[int, int]:
    """A save replaces the file (a new one renamed over it): a new inode, a new time."""
    st = path.stat()
    return st.st_ino, st.st_mtime_ns


def notes_of(song, block: int = 0) -> dict[tuple[str, int], int]:
    return {(h, s): n.velocity for (h, s), n in song.blocks[block].notes.items()}


def kit_rows() -> list[str]:
    """The hitpoints of the grid's rows on the default kit (a new song's)."""
    kit, _, _ = open_song_or_kit(ROOT / "kits" / "default.toml")
    return kit.hitpoint_ids()


def kit_row(i: int) -> str:
    return kit_rows()[i]


def first_save(app: PtyApp, path: Path) -> tuple[int, int]:
    """ctrl+s on the new song: the file exists from now on; its stamp tells the next
    save from it."""
    app.write(CTRL_S)
    saved(path, None)
    return stamp(path)


def test_cursor_keys_then_f5_in_one_write_play_from_where_they_led(tmp_path, pty_app):
    song_path = tmp_path / "burst.toml"
    app = pty_app(song_path)
    hid = kit_row(0)
    before = first_save(app, song_path)

    # Five steps right and F5 in one write; F5 again (the cursor goes back to where
    # playing started), a strike there and a save.
    app.write(RIGHT * 5 + F5)
    app.write(F5 + " " + CTRL_S)
    song = saved(song_path, before)
    assert notes_of(song) == {(hid, 5): 100}
    before = stamp(song_path)

    # Further on, then Home and F5 in one write: playing starts at the first step.
    app.write(RIGHT * 9 + DOWN)
    app.write(HOME + F5)
    app.write(F5 + " " + CTRL_S)
    song = saved(song_path, before)
    second = song.blocks[0].notes
    assert {(h, s) for h, s in second} == {(hid, 5), (kit_row(1), 0)}


def test_text_with_backspaces_in_one_write_reaches_the_prompt_in_order(tmp_path, pty_app):
    song_path = tmp_path / "tempo.toml"
    app = pty_app(song_path)
    before = first_save(app, song_path)
    # t opens the tempo prompt (its value selected); the keys after it in the same write
    # go to the prompt once it is open: 9 5 backspace 0 -> 90.
    app.write("t95" + BACKSPACE + "0" + ENTER + CTRL_S)
    song = saved(song_path, before)
    assert song.tempo == 90
    before = stamp(song_path)
    # The prompt again, then in a write of its own (the case the issue saw lost): Home
    # and End (the selection gone), two backspaces ("90" -> ""), 7 2 and Enter -> 72.
    app.write("t")
    app.write(HOME + END + BACKSPACE + BACKSPACE + "72" + ENTER + CTRL_S)
    song = saved(song_path, before)
    assert song.tempo == 72
    before = stamp(song_path)
    # A paste (bracketed, as terminals send one) takes its turn among the keys: it
    # replaces the selected value of the prompt t opened, a backspace after it counts.
    app.write("t" + PASTE_START + "856" + PASTE_END + BACKSPACE + ENTER + CTRL_S)
    song = saved(song_path, before)
    assert song.tempo == 85


def test_fifty_keys_in_one_write_leave_the_grid_as_typed(tmp_path, pty_app):
    song_path = tmp_path / "fifty.toml"
    app = pty_app(song_path)
    rows = kit_rows()
    before = first_save(app, song_path)
    # 50 keys: velocity presets, strikes, moves, a strike struck again (20 softer), a
    # delete, a row down and back; then ctrl+s.
    keys = ("1 " + RIGHT + "2 " + RIGHT + "3 " + RIGHT + "4 " + RIGHT + "5 " + RIGHT  # 15
            + "4  " + RIGHT + " x" + RIGHT + DOWN + "3 " + RIGHT + " " + RIGHT + "1 "  # 15
            + "lll 5 " + "k" + "hhh " + "j" + HOME + "2 " + END + "  " + "h ")        # 20
    n = count_keys(keys)
    assert n == 50
    app.write(keys + CTRL_S)
    song = saved(song_path, before)
    expect = model_of(keys, rows=len(rows))
    assert notes_of(song) == {(rows[r], s): v for (r, s), v in expect.items()}


def count_keys(keys: str) -> int:
    return len(split_keys(keys))


def split_keys(keys: str) -> list[str]:
    out, i = [], 0
    while i < len(keys):
        if keys[i] == "\x1b":
            j = i + 2
            while not (keys[j].isalpha() or keys[j] == "~"):
                j += 1
            out.append(keys[i:j + 1])
            i = j + 1
        else:
            out.append(keys[i])
            i += 1
    return out


def model_of(keys: str, rows: int, length: int = 32) -> dict[tuple[int, int], int]:
    """What the grid must hold after ``keys``, worked out apart from the app: (row,
    step) -> velocity: Space strikes at the velocity (again: 20 softer, then deleted at
    the floor), x deletes, digits set the velocity, the cursor keys move."""
    presets = {"1": 25, "2": 50, "3": 75, "4": 100, "5": 127}
    row, step, vel = 0, 0, 100
    notes: dict[tuple[int, int], int] = {}
    for k in split_keys(keys):
        if k in presets:
            vel = presets[k]
        elif k == " ":
            cell = (row, step)
            if cell not in notes:
                notes[cell] = vel
            else:
                softer = notes[cell] - 20
                if softer <= 0:
                    del notes[cell]
                else:
                    notes[cell] = softer
        elif k == "x":
            notes.pop((row, step), None)
        elif k in (RIGHT, "l"):
            step = min(step + 1, length - 1)
        elif k == "h":
            step = max(step - 1, 0)
        elif k in (DOWN, "j"):
            row = min(row + 1, rows - 1)
        elif k == "k":
            row = max(row - 1, 0)
        elif k == HOME:
            step = 0
        elif k == END:
            step = length - 1
    return notes


# ---- the same order inside one process (Pilot) ----------------------------------------

async def test_pilot_keys_after_the_key_that_opens_a_prompt_go_to_the_prompt(rock):
    kit, song = rock
    app = make_app(kit, song)
    async with app.run_test(size=(120, 40)) as pilot:
        # Posted together, before any of them is handled: as one read of the terminal.
        for key in ("t", "9", "5", "backspace", "0", "enter"):
            app.post_message(key_event(key))
        await wait_until(pilot, lambda: app.doc.song.tempo == 90 and
                         len(app.screen_stack) == 1)
        assert app.doc.song.tempo == 90


async def test_pilot_f5_after_cursor_keys_plays_from_where_they_led(rock):
    from drumtutor.core.audio.transport import Transport

    kit, song = rock
    app = make_app(kit, song, transport=Transport.for_song(kit, song, output=False))
    async with app.run_test(size=(120, 40)) as pilot:
        grid = app.grid
        for _ in range(7):
            app.post_message(key_event("right"))
        app.post_message(key_event("home"))
        app.post_message(key_event("right"))
        app.post_message(key_event("f5"))
        await wait_until(pilot, lambda: app.practice.play_from is not None)
        assert app.practice.play_from == (0, 1)
        assert (grid.block, grid.step) == (0, 1)
        app.post_message(key_event("f5"))
        await wait_until(pilot, lambda: app.practice.play_from is None)


def key_event(key: str):
    from textual import events

    char = {"space": " ", "backspace": "\x7f", "enter": "\r", "ctrl+s": "\x13"}.get(key)
    if len(key) == 1:
        char = key
    return events.Key(key, char)


async def test_pilot_a_save_typed_after_a_strike_saves_the_strike(song_file):
    from drumtutor.core.edit.loading import open_song_or_kit as load

    kit, song, _ = load(song_file)
    app = make_app(kit, song, song_path=song_file)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        before = dict(app.doc.song.blocks[0].notes)
        # ctrl+s is a priority binding: Textual ran it before the Space queued ahead of it.
        for key in ("right", "right", "space", "ctrl+s"):
            app.post_message(key_event(key))
        await wait_until(pilot, lambda: not app.doc.dirty and
                         app.doc.song.blocks[0].notes != before)
        _, on_disk, _ = load(song_file)
        assert on_disk.blocks[0].notes == app.doc.song.blocks[0].notes
        assert set(on_disk.blocks[0].notes) ^ set(before) <= {(app.grid.cursor_hid(), 2)}


async def test_pilot_keys_after_f2_go_to_the_kit_tree(rock):
    from drumtutor.tui.kit_editor import KitTree

    kit, song = rock
    app = make_app(kit, song)
    async with app.run_test(size=(120, 40)) as pilot:
        await pilot.pause()
        tree = app.query_one(KitTree)
        line = tree.cursor_line
        # F2 gives the tree the focus through the app's queue; j behind it is the tree's.
        for key in ("f2", "j", "j"):
            app.post_message(key_event(key))
        await wait_until(pilot, lambda: tree.cursor_line == line + 2)
        assert app.grid.row == 0 and app.mode == "kit"
