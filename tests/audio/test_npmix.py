"""The numpy mixer (files) and the numba kernel (live stream) give the same samples bit for
bit, and a streamed WAV is byte for byte the whole-render WAV; a file render never loads
numba."""
from __future__ import annotations

import subprocess
import sys
import wave
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.audio.mixer import MAX_VOICES, Mixer, VoiceBank
from drumtutor.core.audio.render import render, render_to_wav, write_wav
from drumtutor.core.audio.schedule import Score
from drumtutor.core.song.files import load_song

from .helpers import RATE, S, constant, impulse

ROOT = Path(__file__).resolve().parents[2]


def busy_bank(seed: int = 3) -> tuple[VoiceBank, list]:
    """Random strokes on voices with long and short sounds, a choke group and many more
    strokes than voices, so steals, chokes and fades (also fades shortened) all happen."""
    rng = np.random.default_rng(seed)
    b = VoiceBank(RATE)
    for k in range(8):
        noise = rng.uniform(-0.3, 0.3, 1500 + 700 * k).astype(np.float32)
        from drumtutor.core.audio.samples import sound_from_array
        b.add_hitpoint(f"p{k}/x", [(1, 64, sound_from_array(noise, RATE)),
                                   (65, 128, impulse(0.2, 900))])
    closes = b.group_id("g")
    b.voices["p0/x"].off_by = closes
    b.voices["p1/x"].off_by = closes
    b.voices["p2/x"].group = closes
    n = 600
    strokes = sorted((S(float(t), f"p{int(k)}/x", int(v)) for t, k, v in zip(
        rng.uniform(0, 1.5, n), rng.integers(0, 8, n), rng.integers(1, 129, n))),
        key=lambda s: s.time)
    # A burst far denser than the voice limit: more strokes than slots inside one fade.
    strokes += [S(1.6 + k / RATE, "p3/x", 30) for k in range(3 * MAX_VOICES)]
    return b, strokes


def mixed_in_blocks(m: Mixer, ev, frames: int, seed: int) -> np.ndarray:
    """``frames`` samples mixed by ``m`` in random blocks of 1-2999 frames."""
    out = np.zeros((frames, 2), np.float32)
    rng = np.random.default_rng(seed)
    a = e = 0
    while a < len(out):
        n = int(rng.integers(1, 3000))
        e = m.mix_into(out[a:a + n], a, ev, e)
        a += n
    return out


@pytest.mark.parametrize("seed", [3, 11])
def test_numpy_mixer_equals_the_kernel_bit_for_bit(seed):
    b, strokes = busy_bank(seed)
    ev = b.events(strokes)
    fast = Mixer(b).render(ev)
    slow = Mixer(b, engine="numpy").render(ev)
    assert slow.dtype == np.float32 and np.abs(fast).max() > 0.1
    assert np.array_equal(fast, slow)
    # Block by block, irregular blocks, the state carried over.
    assert np.array_equal(mixed_in_blocks(Mixer(b, engine="numpy"), ev, len(fast), seed), fast)


def test_numpy_mixer_choke_and_state():
    b = VoiceBank(RATE)
    closes = b.group_id("hihat:closes")
    b.add_hitpoint("hihat/edge", [(1, 128, constant(0.5, 4000))], off_by=closes)
    b.add_hitpoint("hihat/bow", [(1, 128, constant(0.25, 600, lead=500))], group=closes)
    m = Mixer(b, engine="numpy")
    out = m.render(b.events([S(0.0, "hihat/edge"), S(1000 / RATE, "hihat/bow")]))[:, 0]
    assert out[999] == pytest.approx(0.5)
    assert out[1000 + m.choke_fade + 1] == 0.0
    assert m.state.playing() == 0


@pytest.mark.parametrize("name", ["rock-beat", "shuffle"])
def test_streamed_wav_is_the_whole_render_byte_for_byte(tmp_path, name):
    song, kit = load_song(ROOT / "songs" / f"{name}.toml")
    bank = VoiceBank.from_kit(kit, song, 44100, spread=0.5)
    score = Score.from_song(kit, song)
    whole = tmp_path / "whole.wav"
    write_wav(whole, render(bank, score, metronome=True, count_in=True))
    streamed = tmp_path / "streamed.wav"
    # A block size that does not divide anything, so blocks cut through sounds.
    w = render_to_wav(streamed, bank, score, metronome=True, count_in=True, block_frames=7919)
    assert streamed.read_bytes() == whole.read_bytes()
    assert w.nbytes == whole.stat().st_size
    with wave.open(str(streamed)) as r:
        assert r.getnframes() == w.frames and r.getframerate() == 44100


def test_failed_stream_leaves_the_old_file(tmp_path):
    song, kit = load_song(ROOT / "songs" / "rock-beat.toml")
    bank = VoiceBank.from_kit(kit, song, 44100)
    out = tmp_path / "out.wav"
    out.write_bytes(b"the user's file")

    def boom(done, total):
        raise RuntimeError("stop")

    with pytest.raises(RuntimeError):
        render_to_wav(out, bank, Score.from_song(kit, song), progress=boom)
    assert out.read_bytes() == b"the user's file"
    assert [p.name for p in tmp_path.iterdir()] == ["out.wav"]


def test_render_audio_cli_does_not_load_numba(tmp_path):
    code = ("import sys; from drumtutor.cli import main; "
            f"rc = main(['render-audio', {str(ROOT / 'songs' / 'rock-beat.toml')!r}, '-o', "
            f"{str(tmp_path / 'o.wav')!r}]); "
            "assert rc == 0; assert 'numba' not in sys.modules, 'numba loaded'")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       check=False)
    assert r.returncode == 0, r.stderr
