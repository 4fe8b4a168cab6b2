from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pytest

from drumtutor.core.audio import output as output_mod
from drumtutor.core.audio.mixer import VoiceBank
from drumtutor.core.audio.output import NO_DEVICE_NOTICE, AudioOutput
from drumtutor.core.audio.render import render
from drumtutor.core.audio.schedule import Score
from drumtutor.core.audio.transport import Transport
from drumtutor.core.timeline.strokes import strokes

from .helpers import onsets
from .test_render import song_of

RATE = 44100


def stream(tr: Transport, frames: int, seed: int = 0, lo: int = 64, hi: int = 3000) -> np.ndarray:
    """Pull ``frames`` frames from the transport in irregular blocks, as a device does."""
    rng = np.random.default_rng(seed)
    chunks, n = [], 0
    while n < frames:
        k = min(int(rng.integers(lo, hi)), frames - n)
        chunks.append(tr.render_raw(k))
        n += k
    return np.concatenate(chunks)


@pytest.fixture()
def rock(default_kit):
    notes = {("kick/pedal", 0): (110, 0), ("snare/head", 8): (100, 0), ("snare/head", 9): (50, 1),
             ("hihat/edge", 4): (90, 0), ("hihat/bow", 12): (90, 0), ("tom1/head", 27): (120, -1),
             ("crash1/edge", 16): (100, 0), ("ride/bell", 30): (70, 1)}
    song = song_of([notes, {("kick/pedal", 0): (90, 0), ("snare/head", 16): (127, 0)}], 113.0)
    bank = VoiceBank.from_kit(default_kit, song, RATE)
    return bank, Score.from_song(default_kit, song), song


@pytest.mark.parametrize("metronome,count_in", [(False, False), (True, False), (True, True)])
def test_live_stream_equals_offline_render(rock, metronome, count_in):
    bank, score, _ = rock
    off = render(bank, score, metronome=metronome, count_in=count_in).audio
    tr = Transport(bank, score, metronome=metronome, count_in=count_in, output=False)
    tr.play()
    live = stream(tr, len(off) + 5000)
    assert np.array_equal(live[: len(off)], off)
    assert not live[len(off):].any()
    assert not tr.playing  # it stopped at the song's end
    assert tr.position_seconds() == pytest.approx(score.length_ticks * 60 / (113 * 24))


def test_loop_block_streams_seamlessly(rock):
    """The transport looping block 1 gives, sample by sample, the offline render of the
    block looped K times (the passes join without a gap)."""
    bank, score, _ = rock
    k = 4
    off = render(bank, score, block=0, loops=k).audio
    tr = Transport(bank, score, output=False)
    tr.loop_block(0)
    tr.play()
    # Up to where pass k (the first one the offline render lacks) begins.
    n = round(k * 32 * 3 * (60.0 / (113 * 24)) * RATE)
    live = stream(tr, n, seed=3)
    assert np.array_equal(live, off[:n])
    assert tr.playing  # a loop goes on


def test_position_follows_the_stream_and_folds_in_a_loop(rock):
    bank, score, _ = rock
    tr = Transport(bank, score, output=False)
    tr.loop_block(1)
    tr.play()
    block_s = 32 * 3 * 60 / (113 * 24)
    tr.render_raw(round(1.5 * block_s * RATE))
    assert tr.position_seconds() == pytest.approx(block_s + 0.5 * block_s, abs=1 / RATE)


def test_tempo_change_while_playing_keeps_the_place_and_the_ringing_voices(default_kit):
    """At 120 BPM, then 60 BPM from a point between two strokes: the crash that rings on is
    untouched (no gap, no click), and every later stroke lands at its new-tempo spacing."""
    notes = {("crash1/edge", 0): (120, 0)}
    notes.update({("snare/head", s): (100, 0) for s in range(4, 32, 4)})
    song = song_of([notes], 120.0)
    bank = VoiceBank.from_kit(default_kit, song, RATE)
    score = Score.from_song(default_kit, song)
    tr = Transport(bank, score, output=False)
    tr.play()
    step120 = 60 / 120 / 8
    change = round(6 * step120 * RATE)  # halfway between the strokes on steps 4 and 8
    a = stream(tr, change)
    tr.set_tempo(60.0)
    b = stream(tr, round(2.0 * RATE), seed=1)
    live = np.concatenate([a, b])
    off120 = render(bank, score).audio
    # Until the 120 BPM render's next stroke, exactly that render: the crash rings through.
    next_at = change + round(2 * step120 * RATE)
    assert np.array_equal(live[:next_at], off120[:next_at])
    # From there until the next stroke at 60 BPM, only what already rang, unbroken.
    rang = song_of([{("crash1/edge", 0): (120, 0), ("snare/head", 4): (100, 0)}], 120.0)
    crash_only = render(bank, Score.from_song(default_kit, rang)).audio
    # The place in the music carries over: the clock read change/RATE s at 120 BPM, so it
    # reads twice that at 60 BPM; step 8 (1.0 s at 60 BPM) follows from there.
    u_change = change / RATE * 2
    next60 = change + round(1.0 * RATE) - round(u_change * RATE)
    assert np.allclose(live[next_at:next60], crash_only[next_at:next60], atol=1e-6)
    # The following strokes: step 8, 12, ... at 60 BPM spacing from the change point.
    imp = VoiceBank(RATE)
    from .helpers import impulse

    imp.add_hitpoint("snare/head", [(1, 128, impulse())])
    imp.add_hitpoint("crash1/edge", [(1, 128, impulse())])
    tr2 = Transport(imp, score, output=False)
    tr2.play()
    a2 = stream(tr2, change)
    tr2.set_tempo(60.0)
    b2 = stream(tr2, round(3.0 * RATE), seed=1)
    got = onsets(np.concatenate([a2, b2])[:, 0])
    expect = [round(s.time * RATE) for s in strokes(default_kit, song, 120.0) if s.tick <= 12]
    expect += [change + round(s.time * RATE) - round(u_change * RATE)
               for s in strokes(default_kit, song, 60.0) if s.tick > 18]
    expect = [e for e in expect if e < len(a2) + len(b2)]
    assert got == expect  # none repeated, none dropped
    assert tr2.tempo == 60.0


def test_stop_fades_and_seek_jumps(default_kit):
    song = song_of([{("crash1/edge", 0): (128, 0), ("snare/head", 16): (100, 0)}], 100.0)
    bank = VoiceBank.from_kit(default_kit, song, RATE)
    score = Score.from_song(default_kit, song)
    tr = Transport(bank, score, output=False)
    tr.play()
    a = stream(tr, 10000)
    tr.stop()
    b = tr.render_raw(2000)
    fade = round(0.003 * RATE)
    assert not b[fade:].any()
    # The stop is a linear fade of what would have played: no click.
    off = render(bank, score).audio
    assert np.array_equal(a, off[:10000])
    ramp = (fade - np.arange(fade)) / fade
    assert np.allclose(b[:fade, 0], off[10000:10000 + fade, 0] * ramp, atol=1e-6)
    assert tr.position_seconds() == pytest.approx(10000 / RATE)
    tr.seek(0.5)
    assert tr.position_seconds() == 0.5
    tr.play()
    tr.render_raw(441)
    assert tr.position_seconds() == pytest.approx(0.51)


def test_null_backend_runs_at_real_time_pace_and_says_so_once(rock, monkeypatch):
    monkeypatch.setenv("DRUMTUTOR_AUDIO", "null")
    output_mod.reset_notice()
    said: list[str] = []
    bank, score, _ = rock
    tr = Transport(bank, score, notify=said.append)
    try:
        # Real-time pace, told without a wall-clock bound that a loaded machine breaks: the
        # position reaches 0.5 s (waited for, generously) and never sooner than 0.5 s after
        # play() less what the device renders ahead (a few periods): a backend that renders
        # as fast as it can would be there at once. Slower than real time is what a loaded
        # machine does, so it is not a failure here.
        t0 = time.monotonic()
        tr.play()
        assert tr.output.silent and tr.output.backend.lower() == "null"
        pos = _position_reaching(tr, 0.5)
        assert time.monotonic() - t0 >= pos - 0.15, (pos, time.monotonic() - t0)
        assert _position_reaching(tr, pos + 0.2) > pos  # and it goes on playing
    finally:
        tr.close()
    tr2 = Transport(bank, score, notify=said.append)
    tr2.play()
    tr2.close()
    assert said == [NO_DEVICE_NOTICE]


def _position_reaching(tr, seconds: float, timeout: float = 30.0) -> float:
    """The transport's position once it is at least ``seconds`` (polled, bounded)."""
    deadline = time.monotonic() + timeout
    while (pos := tr.position_seconds()) < seconds:
        assert time.monotonic() < deadline, f"the position stays at {pos} s"
        time.sleep(0.01)
    return pos


def test_no_alsa_noise_reaches_the_terminal():
    """Probing the real backends on a machine without a card prints nothing on fd 2."""
    code = (
        "import time\n"
        "from drumtutor.core.audio.output import AudioOutput\n"
        "import numpy as np\n"
        "out = AudioOutput(lambda n: np.zeros((n, 2), np.float32), notify=print)\n"
        "out.start(); time.sleep(0.2); out.close()\n"
    )
    env = {k: v for k, v in __import__("os").environ.items() if k != "DRUMTUTOR_AUDIO"}
    r = subprocess.run([sys.executable, "-c", code], check=False, capture_output=True, text=True,
                       env=env,
                       timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""
    assert r.stdout in ("", NO_DEVICE_NOTICE + "\n")


def test_output_survives_a_failing_source(monkeypatch):
    monkeypatch.setenv("DRUMTUTOR_AUDIO", "null")

    def bad(n):
        raise RuntimeError("boom")

    out = AudioOutput(bad)
    out.start()
    # The device thread calls the source when it gets the CPU: waited for, not slept on.
    deadline = time.monotonic() + 30
    while out.error is None and time.monotonic() < deadline:
        time.sleep(0.01)
    out.close()
    assert isinstance(out.error, RuntimeError)


def test_transport_is_safe_from_threads(rock):
    import threading

    bank, score, _ = rock
    tr = Transport(bank, score, output=False)
    tr.play()
    stop = threading.Event()

    def pull():
        while not stop.is_set():
            tr.render_raw(512)

    th = threading.Thread(target=pull)
    th.start()
    try:
        for bpm in (80, 140, 100, 60, 113):
            tr.set_tempo(bpm)
            tr.loop_block(1)
            tr.set_metronome(bpm > 90)
            tr.loop_block(None)
            tr.seek(0.2)
            tr.position_seconds()
    finally:
        stop.set()
        th.join()
    assert tr.tempo == 113


def test_loop_with_count_in_and_metronome_equals_offline(rock):
    bank, score, _ = rock
    off = render(bank, score, block=1, loops=2, metronome=True, count_in=True)
    tr = Transport(bank, score, metronome=True, count_in=True, output=False)
    tr.loop_block(1)
    tr.play()
    n = off.song_start + round(2 * 32 * 3 * (60.0 / (113 * 24)) * RATE)
    first = stream(tr, 1000)
    block_top = 32 * 3 * (60.0 / (113 * 24))
    assert tr.position_seconds() < block_top - 1.5  # counting in: a bar before the block's top
    live = np.concatenate([first, stream(tr, n - 1000, seed=5)])
    assert np.array_equal(live, off.audio[:n])


def test_rows_and_tempo_checks(rock):
    from drumtutor.core.base.errors import SongError
    from drumtutor.core.song.model import RowSettings

    bank, score, song = rock
    song.rows["snare/head"] = RowSettings(mute=True)
    bank.apply_rows(song)
    assert not bank.audible("snare/head") and bank.audible("kick/pedal")
    song.rows.clear()
    bank.apply_rows(song)
    assert bank.audible("snare/head")
    tr = Transport(bank, score, output=False)
    with pytest.raises(SongError):
        tr.set_tempo(0)
    tr.set_tempo(50)
    assert tr.tempo == 50


def test_place_is_kept_in_ticks_across_a_tempo_change(rock):
    bank, score, _ = rock
    tr = Transport(bank, score, output=False)
    tr.play()
    stream(tr, 30000)
    before = tr.position_ticks()
    tr.set_tempo(71.0)
    assert tr.position_ticks() == pytest.approx(before, abs=1e-6)
    stream(tr, 4410)
    # 0.1 s at 71 BPM is 0.1 * 71 / 60 * 24 ticks further on.
    assert tr.position_ticks() == pytest.approx(before + 0.1 * 71 / 60 * 24, abs=1e-3)


def test_set_song_swaps_the_sounds_and_fades_the_old_ones(rock, default_kit):
    bank, score, _ = rock
    tr = Transport(bank, score, output=False)
    tr.play()
    stream(tr, 20000)  # the open hi-hat from step 4 rings now
    other = song_of([{("kick/pedal", 0): (100, 0)}], 113.0)
    assert tr.set_song(default_kit, other) == []
    assert tr.score.block_steps == [32]
    fade = round(0.003 * RATE)
    tail = tr.render_raw(fade + 200)
    assert np.abs(tail[0]).max() > 0  # the old hi-hat, fading
    assert not tail[fade:].any()  # gone; the new song has nothing due before its end
    assert tr._tails == []
    t2 = Transport.for_song(default_kit, other, output=False)
    assert t2.bank.errors == [] and t2.tempo == 113.0


def test_set_song_drops_a_loop_on_a_block_that_is_gone(rock, default_kit):
    bank, score, _ = rock
    tr = Transport(bank, score, output=False)
    tr.loop_block(1)
    tr.play()
    stream(tr, 5000)
    tr.set_song(default_kit, song_of([{("kick/pedal", 0): (100, 0)}], 113.0))
    assert tr.looping is None and tr.playing
    stream(tr, 5000)


def test_an_idle_transport_holds_no_numba_and_plays_the_same_samples(tmp_path):
    """Where the kernel was not built ahead of time (drumtutor/core/compiled/aot.py), the live mixer
    starts on numpy and switches to numba's kernel once it has loaded in the background,
    at the first play; the samples are the kernel's either way (docs/decisions/0013)."""
    import subprocess
    import sys
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    code = (
        "import sys, numpy as np\n"
        "from drumtutor.core.song.files import load_song\n"
        "from drumtutor.core.audio.transport import Transport\n"
        "from drumtutor.core.audio import mixer as M\n"
        "from drumtutor.core.compiled import aot\n"
        "aot._loaded['mix_block'] = None\n"  # as in a checkout where it could not be built
        f"song, kit = load_song({str(root / 'songs' / 'rock-beat.toml')!r})\n"
        "t = Transport.for_song(kit, song, output=False)\n"
        "assert 'numba' not in sys.modules, 'numba loaded before playing'\n"
        "t.play()\n"
        "a = t.render(4096)\n"
        "assert M._KERNEL_READY.wait(60), 'kernel never loaded'\n"
        "b = t.render(44100)\n"
        "t2 = Transport.for_song(kit, song, output=False); t2._mixer.engine = 'numpy'\n"
        "t2.play(); c = t2.render(4096 + 44100)\n"
        "assert np.abs(c).max() > 0.01\n"
        "assert np.array_equal(np.concatenate([a, b]), c)\n"
        "assert 'numba' in sys.modules\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=root, capture_output=True, text=True,
                       check=False)
    assert r.returncode == 0, r.stderr
