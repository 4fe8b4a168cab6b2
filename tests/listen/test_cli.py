"""``drumtutor score``, ``record`` (from a FIFO standing in for a kit), ``midi-ports`` and
``progress``, run as a user runs them: subprocesses on real files."""
from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from drumtutor.core.formats.drummap import KitMap
from drumtutor.core.listen import score as score_mod
from drumtutor.core.listen.ports import rtmidi_available
from drumtutor.core.listen.rawmidi import MAX_SYSEX
from drumtutor.core.listen.score import Hit
from drumtutor.core.listen.take import Take, midi_bytes, read_take
from drumtutor.core.motion.plan import planned_strokes

ROOT = Path(__file__).resolve().parents[2]
SONG = ROOT / "songs" / "rock-beat.toml"


def cli(*args, timeout=120):
    p = subprocess.run([sys.executable, "-m", "drumtutor.cli", *map(str, args)], cwd=ROOT,
                       capture_output=True, text=True, timeout=timeout, check=False)
    return p.returncode, p.stdout, p.stderr


def test_the_cli_default_window_is_the_scorer_s():
    from drumtutor.cli.score import DEFAULT_WINDOW_MS

    assert DEFAULT_WINDOW_MS == score_mod.DEFAULT_WINDOW * 1000


@pytest.fixture
def planned(rock_song):
    song, kit = rock_song
    return song, kit, planned_strokes(kit, song)


def _write_take(path: Path, song, kit, hits, tempo=None, lead_in_beats=0.0):
    take = Take(SONG, song.title, kit.name, tempo or song.tempo, song.tempo, hits,
                lead_in_beats)
    path.write_bytes(midi_bytes(take, kit))
    return path


TICK_MS = 60_000 / 100 / 1920  # the take file's tick at the rock beat's 100 BPM


def test_score_json_field_by_field(planned, tmp_path):
    song, kit, ss = planned
    hits = [Hit(s.time - 0.020, s.hitpoint, max(1, s.velocity - 5)) for s in ss]
    missed = 7
    del hits[missed]
    hits.append(Hit(ss[-1].time + 0.4, "tom1/head", 77))  # an extra after the last note
    take = _write_take(tmp_path / "take.mid", song, kit, hits, lead_in_beats=4)
    rc, out, err = cli("score", SONG, take, "--json")
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["song"] == str(SONG) and doc["take"] == str(take)
    assert doc["tempo"] == 100.0 and doc["song_tempo"] == 100.0
    assert doc["loops"] == 1 and doc["block"] is None and doc["pitch_map"] == "gm"
    assert doc["lead_in_s"] == pytest.approx(2.4) and doc["window_ms"] == 100.0
    s = doc["summary"]
    n = len(ss)
    assert (s["notes"], s["matched"], s["missed"], s["extra"]) == (n, n - 1, 1, 1)
    assert abs(s["mean_ms"] + 20) <= TICK_MS and s["sd_ms"] <= TICK_MS
    assert s["within_25ms"] == pytest.approx((n - 1) / n, abs=1e-4)
    assert s["velocity_diff_mean"] == pytest.approx(-5, abs=0.2)  # 128 was played as 127
    assert len(doc["notes"]) == n
    for i, (note, st) in enumerate(zip(doc["notes"], ss, strict=True)):
        assert note["time"] == pytest.approx(st.time, abs=1e-6)
        assert note["hitpoint"] == st.hitpoint and note["hand"] == st.limb
        assert (note["block"], note["step"]) == (st.block + 1, st.step)
        if i == missed:
            assert note["verdict"] == "missed" and note["error_ms"] is None
            assert note["hit_time"] is None and note["velocity_diff"] is None
        else:
            assert note["verdict"] == "on time"
            assert abs(note["error_ms"] + 20) <= TICK_MS / 2 + 1e-3
            assert note["hit_hitpoint"] == st.hitpoint
    assert [(e["hitpoint"], e["velocity"], e["pitch"]) for e in doc["extra"]] == [
        ("tom1/head", 77, 48)]
    assert set(doc["hands"]) <= {"RH", "LH", "RF", "LF", "?"} and "RH" in doc["hands"]
    assert sum(h["notes"] for h in doc["hands"].values()) == n
    assert doc["hands"]["?"]["extra"] == 1  # an extra hit has no written hand
    assert doc["hitpoints"]["tom1/head"]["extra"] == 1
    assert sum(h["notes"] for h in doc["hitpoints"].values()) == n


def test_score_text_and_a_narrow_window(planned, tmp_path):
    song, kit, ss = planned
    take = _write_take(tmp_path / "late.mid", song, kit,
                       [Hit(s.time + 0.040, s.hitpoint, s.velocity) for s in ss])
    rc, out, err = cli("score", SONG, take)
    assert rc == 0, err
    first = out.splitlines()[0]
    assert first.startswith(f"Rock beat at 100 BPM, take {take}: {len(ss)}/{len(ss)} notes")
    assert "0% within ±25 ms" in first and "mean +40.0 ms" in first
    assert "timing per hand (early left, late right):" in out
    rc, out, err = cli("score", SONG, take, "--window", "30", "--json")
    s = json.loads(out)["summary"]
    assert (s["matched"], s["missed"], s["extra"]) == (0, len(ss), len(ss))


def test_a_take_played_slower_is_graded_at_its_own_tempo(rock_song, tmp_path):
    song, kit = rock_song
    ss = planned_strokes(kit, song, 80)
    take = _write_take(tmp_path / "slow.mid", song, kit,
                       [Hit(s.time + 0.010, s.hitpoint, s.velocity) for s in ss], tempo=80)
    rc, out, err = cli("score", SONG, take, "--json")
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["tempo"] == 80.0 and doc["summary"]["matched"] == len(ss)
    assert abs(doc["summary"]["mean_ms"] - 10) <= 60_000 / 80 / 1920


def _other_kit(tmp_path: Path) -> Path:
    """The default kit with every part renamed: the same roles, other hitpoint ids."""
    text = (ROOT / "kits" / "default.toml").read_text()
    text = re.sub(r'^(id|parent) = "(?!root")([^"]+)"', r'\1 = "x-\2"', text, flags=re.MULTILINE)
    text = text.replace('name = "default"', 'name = "renamed"', 1)
    kit = tmp_path / "renamed.toml"
    kit.write_text(text)
    shutil.copytree(ROOT / "kits" / "default-sounds", tmp_path / "renamed-sounds")
    return kit


def test_score_a_take_played_on_another_kit(planned, tmp_path):
    song, kit, ss = planned
    other = _other_kit(tmp_path)
    # The file holds GM notes: read on the other kit they land on its x-... hitpoints.
    take = _write_take(tmp_path / "take.mid", song, kit,
                       [Hit(s.time, s.hitpoint, s.velocity) for s in ss])
    rc, out, err = cli("score", SONG, take, "--kit", other, "--json")
    assert rc == 0, err
    doc = json.loads(out)
    assert doc["kit"] == "renamed" and doc["summary"]["matched"] == len(ss)
    assert all(n["hit_hitpoint"] == "x-" + n["hitpoint"] for n in doc["notes"])


def test_score_errors_are_one_line(tmp_path):
    for args, want in ((["--window", "0"], "--window must be 1..1000 ms"),
                       ([], "file not found")):
        rc, _out, err = cli("score", SONG, tmp_path / "none.mid", *args)
        assert rc == 1 and "Traceback" not in err
        assert len(err.strip().splitlines()) == 1 and want in err, err
    bad = tmp_path / "bad.mid"
    bad.write_bytes(b"MThd nonsense")
    rc, _out, err = cli("score", SONG, bad)
    assert rc == 1 and err.startswith(f"drumtutor: {bad}: not a readable MIDI file"), err


# ---- record from a FIFO ---------------------------------------------------------------------


def _kit_writer(dev: Path, schedule: list[tuple[float, bytes]], lead: float,
                close_after: int | None = None):
    """A kit on the FIFO: opens it (returns when `record` opens it too), then sends each
    (time on the song's clock, bytes) when due, the count-in first."""
    fd = os.open(dev, os.O_WRONLY)
    t0 = time.monotonic() + lead
    try:
        for k, (t, data) in enumerate(schedule):
            if close_after is not None and k == close_after:
                return
            time.sleep(max(0.0, t0 + t - time.monotonic()))
            os.write(fd, data)
    finally:
        os.close(fd)


def _schedule(kit, ss):
    km = KitMap(kit)
    # running status after the first note-on, a clock byte among them, as a module sends
    out = []
    for k, s in enumerate(ss):
        body = bytes([km.pitch(s.hitpoint), min(127, s.velocity)])
        out.append((s.time, (bytes([0x99]) if k == 0 else b"") + body + b"\xf8"))
    return out


@pytest.fixture
def block1(rock_song):
    song, kit = rock_song
    return song, kit, planned_strokes(kit, song, 200, 0, 1)


def test_record_from_a_fifo_saves_and_scores_the_take(block1, tmp_path):
    _song, kit, ss = block1
    dev = tmp_path / "midiC9D0"
    os.mkfifo(dev)
    lead = 4 * 60 / 200  # the count-in: a bar of 4/4 at 200 BPM
    w = threading.Thread(target=_kit_writer, args=(dev, _schedule(kit, ss), lead))
    w.start()
    rc, out, err = cli("record", SONG, "--midi-in", dev, "--tempo", "200", "--block", "1")
    w.join(30)
    assert rc == 0, err
    assert "count-in: 1 2 3 4  go" in out
    assert out.splitlines()[2].startswith("Rock beat at 200 BPM: ")
    mid = Path(re.search(r"^take saved: (.+)$", out, re.MULTILINE).group(1))
    js = Path(re.search(r"^score saved: (.+)$", out, re.MULTILINE).group(1))
    home = Path(os.environ["DRUMTUTOR_HOME"])
    assert mid.parent == home / "data" / "takes" / "rock-beat" and js.parent == mid.parent
    # every hit sent was kept, on its hitpoint with its velocity, in order
    back = read_take(mid, kit)
    assert [(h.hitpoint, h.velocity) for h in back.hits] == [(s.hitpoint, s.velocity)
                                                             for s in ss]
    doc = json.loads(js.read_text())
    assert doc["tempo"] == 200.0 and doc["block"] == 1 and doc["port"] == str(dev)
    assert doc["score"]["summary"]["notes"] == len(ss)
    # the saved take grades the same offline
    rc, out2, err = cli("score", SONG, mid, "--json")
    again = json.loads(out2)
    assert again["block"] == 1 and again["tempo"] == 200.0
    assert again["summary"]["matched"] == doc["score"]["summary"]["matched"]
    rc, out3, err = cli("progress", SONG)
    assert rc == 0 and re.search(r"^\d{4}-\d\d-\d\d +#* +\d+% +#* 200 BPM +\(1 take", out3,
                                 re.MULTILINE), out3


def test_a_kit_unplugged_mid_take_keeps_the_take(block1, tmp_path):
    _song, kit, ss = block1
    dev = tmp_path / "midiC9D0"
    os.mkfifo(dev)
    w = threading.Thread(target=_kit_writer, args=(dev, _schedule(kit, ss), 1.2, 5))
    w.start()
    rc, out, err = cli("record", SONG, "--midi-in", dev, "--tempo", "200", "--block", "1",
                       "--json")
    w.join(30)
    assert rc == 0, err
    assert "the input went away" in err and "the take so far is kept" in err
    doc = json.loads(out)  # stdout is the JSON alone: the count-in went to stderr
    assert doc["ended"] == "gone" and "count-in" in err
    assert len(read_take(doc["take"], kit).hits) == 5


def test_record_errors_are_one_line(tmp_path):
    rc, _out, err = cli("record", SONG, "--midi-in", tmp_path / "midiC7D0")
    assert rc == 1 and err.strip() == f"drumtutor: {tmp_path / 'midiC7D0'}: no such MIDI device"
    if not rtmidi_available():
        rc, _out, err = cli("record", SONG, "--midi-in", "TD-17 MIDI 1")
        assert rc == 1 and "sequencer ports need python-rtmidi" in err
        assert len(err.strip().splitlines()) == 1


def test_midi_ports_says_what_it_looked_at():
    rc, out, err = cli("midi-ports")
    assert rc == 0, err
    if not any(Path("/dev/snd").glob("midiC*D*")) and not rtmidi_available():
        assert out.splitlines()[0] == ("no MIDI inputs found (looked at: raw MIDI devices "
                                       "/dev/snd/midiC*D*)")
        assert "python-rtmidi is not installed" in out
    rc, out, err = cli("midi-ports", "--json")
    doc = json.loads(out)
    assert set(doc) == {"raw", "sequencer", "looked_at", "notes"}


def test_progress_without_takes():
    rc, out, err = cli("progress")
    assert rc == 0 and err == "" and out.startswith("no takes yet (looked in ")


@pytest.mark.skipif(not rtmidi_available(),
                    reason="python-rtmidi is not installed: no ALSA sequencer to open "
                           "virtual ports on (the [midi] extra)")
def test_sequencer_virtual_port_records(default_kit):
    import mido

    from drumtutor.core.listen.ports import SequencerInput

    try:
        out = mido.open_output("drumtutor-test-kit", virtual=True)
    except Exception as exc:  # noqa: BLE001 - no sequencer device on this machine
        pytest.skip(f"the ALSA sequencer cannot open a virtual port here: {exc}")
    name = next(n for n in mido.get_input_names() if "drumtutor-test-kit" in n)
    inp = SequencerInput(name)
    try:
        out.send(mido.Message("note_on", channel=9, note=38, velocity=100))
        got = []
        for _ in range(100):
            got += inp.poll(0.05)
            if got:
                break
        assert got and got[0].pitch == 38 and got[0].velocity == 100
    finally:
        inp.close()
        out.close()


def _hostile_writer(dev: Path, burst: bytes):
    fd = os.open(dev, os.O_WRONLY)
    try:
        os.write(fd, burst)
    except BrokenPipeError:  # the recorder stopped reading: fine, that is the point
        pass
    finally:
        os.close(fd)


def test_record_survives_a_hostile_stream(tmp_path):
    dev = tmp_path / "midiC9D0"
    os.mkfifo(dev)
    burst = (bytes([0xF0]) + b"\x11" * (2 * MAX_SYSEX) + b"\xf7"  # a SysEx flood
             + bytes([0x99, 38]) + bytes([0x99, 38, 100])  # a message cut short
             + bytes([0x99]) + bytes([38, 90, 0xF8]) * 100_000  # 10^5 notes at once
             + bytes([0x99, 42]))  # and the stream ends mid-message
    w = threading.Thread(target=_hostile_writer, args=(dev, burst))
    w.start()
    # Four loops (6 s of song) leave the recorder far more time than reading 300 KB takes.
    rc, out, err = cli("record", SONG, "--midi-in", dev, "--tempo", "200", "--block", "1",
                       "--loops", "4", "--json", timeout=240)
    w.join(30)
    assert rc == 0, err
    assert "Traceback" not in err
    assert f"1 SysEx message(s) longer than {MAX_SYSEX} bytes skipped" in err
    assert "2 MIDI message(s) cut short and dropped" in err
    doc = json.loads(out)
    assert doc["ended"] == "gone"  # the writer closed its end
    assert doc["summary"]["extra"] >= 100_000 - doc["summary"]["notes"]

