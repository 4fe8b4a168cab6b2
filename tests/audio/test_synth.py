from __future__ import annotations

import wave
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.audio import synth
from drumtutor.core.audio.samples import load_sound

ROOT = Path(__file__).resolve().parents[2]
SOUNDS = ROOT / "kits" / "default-sounds"
EXPECTED_STEMS = [
    "kick", "snare-head", "snare-rim", "tom1", "tom2", "tom3", "floortom1", "hihat-closed",
    "hihat-open", "hihat-pedal", "ride-bow", "ride-bell", "crash",
]
DURATIONS = {"kick": 0.5, "snare-head": 0.5, "snare-rim": 0.3, "tom1": 0.6, "tom2": 0.7,
             "tom3": 0.8, "floortom1": 0.9, "hihat-closed": 0.2, "hihat-open": 1.0,
             "hihat-pedal": 0.2, "ride-bow": 1.5, "ride-bell": 1.5, "crash": 1.8}


def centroid(x: np.ndarray, rate: int = 44100) -> float:
    power = np.abs(np.fft.rfft(x.astype(np.float64))) ** 2
    f = np.fft.rfftfreq(len(x), 1.0 / rate)
    return float((power * f).sum() / power.sum())


@pytest.fixture(scope="module")
def sounds() -> dict[str, np.ndarray]:
    return synth.default_sounds()


def test_exact_set_of_sounds(sounds):
    assert list(sounds) == [f"{s}-{lv}" for s in EXPECTED_STEMS for lv in (1, 2, 3)]


@pytest.mark.parametrize("stem", EXPECTED_STEMS)
def test_duration_peak_dc_and_brightness(sounds, stem):
    cents = []
    peaks = []
    for lv in (1, 2, 3):
        x = sounds[f"{stem}-{lv}"]
        assert x.dtype == np.float32 and x.ndim == 1
        assert len(x) == round(DURATIONS[stem] * 44100)
        peak = float(np.max(np.abs(x)))
        assert 0.2 < peak < 0.9, "headroom below full scale, never clipping"
        assert abs(float(x.mean())) < 1e-3 * 1.0, "no DC offset"
        assert abs(float(x[-1])) < 1e-6, "tail fades to silence"
        cents.append(centroid(x))
        peaks.append(peak)
    assert cents[0] < cents[1] < cents[2], f"{stem}: harder must be brighter {cents}"
    assert peaks[0] < peaks[1] < peaks[2]


def test_levels_differ_in_timbre_not_only_level(sounds):
    # Scaled to the same peak, soft and hard differ a lot: not one sample at three gains.
    for stem in EXPECTED_STEMS:
        a, c = sounds[f"{stem}-1"], sounds[f"{stem}-3"]
        a = a / np.max(np.abs(a))
        c = c / np.max(np.abs(c))
        assert float(np.max(np.abs(a - c))) > 0.2, stem


def test_deterministic():
    assert np.array_equal(synth.snare_head(3), synth.snare_head(3))
    assert np.array_equal(synth.crash(2), synth.crash(2))


def test_bad_level():
    with pytest.raises(ValueError):
        synth.kick(4)


def test_click_accent_louder_and_higher():
    acc, norm = synth.click(True), synth.click(False)
    assert np.max(np.abs(acc)) > np.max(np.abs(norm))
    assert centroid(acc) > centroid(norm)
    assert len(acc) == len(norm) == round(0.03 * 44100)


def test_committed_wavs_match_the_generator(sounds):
    """kits/default-sounds holds exactly the generated files, mono 44.1 kHz 16-bit."""
    names = sorted(p.name for p in SOUNDS.glob("*.wav"))
    assert names == sorted(f"{k}.wav" for k in sounds)
    total = 0
    for stem, x in sounds.items():
        path = SOUNDS / f"{stem}.wav"
        total += path.stat().st_size
        with wave.open(str(path)) as w:
            assert (w.getnchannels(), w.getsampwidth(), w.getframerate()) == (1, 2, 44100)
            assert w.getnframes() == len(x)
        decoded = load_sound(path, 44100).data[:, 0]
        assert np.max(np.abs(decoded - x)) < 2.0 / 32768
    assert total < 4_000_000
