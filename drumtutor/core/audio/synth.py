"""The project's own drum sounds, synthesised in numpy.

Every instrument takes a dynamic level 1 (soft), 2 (medium) or 3 (hard). A harder level is
not only louder: its pitch envelope is deeper, its noise share larger and its filters open
wider, so it sounds brighter, noisier and with more attack, the way a real drum does.

Everything is deterministic: noise comes from a generator seeded by the instrument's name
and level (crc32, not Python's salted ``hash``), so the same call gives the same samples.
Filters work in the frequency domain (zero-phase, on a zero-padded copy) and are applied to
the noise *before* its envelope, so nothing rings ahead of an onset.
"""
from __future__ import annotations

import zlib
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

RATE = 44100
LEVELS = (1, 2, 3)
# Peak of each level's sample, as a fraction of full scale: always headroom, never clipping.
LEVEL_PEAK = {1: 0.35, 2: 0.6, 3: 0.89}


def _rng(name: str, level: int) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(f"{name}:{level}".encode()))


def _t(duration: float, rate: int) -> np.ndarray:
    return np.arange(round(duration * rate), dtype=np.float64) / rate


def _shape(x: np.ndarray, rate: int, lo: float | None = None, hi: float | None = None,
           order: int = 2) -> np.ndarray:
    """Butterworth-like magnitude response (high-pass at ``lo``, low-pass at ``hi``)."""
    n = len(x)
    spec = np.fft.rfft(x, 2 * n)
    f = np.fft.rfftfreq(2 * n, 1.0 / rate)
    gain = np.ones_like(f)
    if lo is not None:
        with np.errstate(divide="ignore"):
            gain *= 1.0 / np.sqrt(1.0 + (lo / np.maximum(f, 1e-9)) ** (2 * order))
    if hi is not None:
        gain *= 1.0 / np.sqrt(1.0 + (f / hi) ** (2 * order))
    return np.fft.irfft(spec * gain, 2 * n)[:n]


def _decay(t: np.ndarray, tau: float, attack: float = 0.0005) -> np.ndarray:
    env = np.exp(-t / tau)
    if attack > 0:
        env *= np.minimum(1.0, t / attack)
    return env


def _sweep(t: np.ndarray, f_end: float, depth: float, tau: float) -> np.ndarray:
    """Phase of a sine whose frequency falls from ``f_end + depth`` to ``f_end``."""
    # Integral of f_end + depth * exp(-t/tau).
    return 2 * np.pi * (f_end * t + depth * tau * (1.0 - np.exp(-t / tau)))


def _finish(x: np.ndarray, rate: int, level: int) -> np.ndarray:
    """Remove DC and rumble, fade the last few ms to silence, set the level's peak."""
    x = _shape(x, rate, lo=25.0, order=2)
    fade = min(len(x), int(0.01 * rate))
    x[len(x) - fade:] *= np.linspace(1.0, 0.0, fade)
    peak = float(np.max(np.abs(x)))
    if peak > 0:
        x *= LEVEL_PEAK[level] / peak
    return x.astype(np.float32)


def _lev(level: int) -> float:
    """Level 1, 2, 3 -> 0, 0.5, 1 (the timbre parameter)."""
    if level not in LEVELS:
        raise ValueError(f"dynamic level must be 1, 2 or 3, not {level}")
    return (level - 1) / 2.0


def kick(level: int, rate: int = RATE) -> np.ndarray:
    x = _lev(level)
    rng = _rng("kick", level)
    t = _t(0.5, rate)
    body = np.sin(_sweep(t, 48.0, 50.0 + 150.0 * x, 0.028)) * _decay(t, 0.16 + 0.04 * x)
    click = _shape(rng.standard_normal(len(t)), rate, lo=800.0, hi=2500.0 + 6000.0 * x)
    click *= _decay(t, 0.004 + 0.002 * x, attack=0.0) * (0.06 + 0.3 * x)
    return _finish(body + click, rate, level)


def snare_head(level: int, rate: int = RATE) -> np.ndarray:
    x = _lev(level)
    rng = _rng("snare-head", level)
    t = _t(0.5, rate)
    body = (np.sin(_sweep(t, 185.0, 25.0 + 40.0 * x, 0.02)) * 1.0
            + np.sin(_sweep(t, 330.0, 30.0 * x, 0.02)) * 0.5) * _decay(t, 0.07)
    wires = _shape(rng.standard_normal(len(t)), rate, lo=1200.0, hi=3500.0 + 8000.0 * x)
    wires *= _decay(t, 0.10 + 0.06 * x) * (0.5 + 1.4 * x)
    return _finish(body + wires, rate, level)


def snare_rim(level: int, rate: int = RATE) -> np.ndarray:
    """Soft is a cross-stick click; hard becomes a rim shot, with shell ring and wires."""
    x = _lev(level)
    rng = _rng("snare-rim", level)
    t = _t(0.3, rate)
    knock = (np.sin(2 * np.pi * 480.0 * t) * 0.8 + np.sin(2 * np.pi * 1650.0 * t) * 0.6
             * (0.4 + x)) * _decay(t, 0.025)
    ring = np.sin(2 * np.pi * 920.0 * t) * _decay(t, 0.06) * 0.5 * x
    crack = _shape(rng.standard_normal(len(t)), rate, lo=2000.0, hi=4000.0 + 10000.0 * x)
    crack *= _decay(t, 0.006 + 0.03 * x, attack=0.0) * (0.3 + 1.2 * x)
    return _finish(knock + ring + crack, rate, level)


def _tom(name: str, f0: float, duration: float, level: int, rate: int) -> np.ndarray:
    x = _lev(level)
    rng = _rng(name, level)
    t = _t(duration, rate)
    tau = duration / 6.0
    body = np.sin(_sweep(t, f0, f0 * (0.12 + 0.35 * x), 0.05)) * _decay(t, tau)
    body += np.sin(_sweep(t, 1.59 * f0, f0 * 0.3 * x, 0.05)) * _decay(t, tau * 0.5) * 0.3
    stick = _shape(rng.standard_normal(len(t)), rate, lo=600.0, hi=2000.0 + 7000.0 * x)
    stick *= _decay(t, 0.008 + 0.01 * x, attack=0.0) * (0.1 + 0.5 * x)
    return _finish(body + stick, rate, level)


def tom1(level: int, rate: int = RATE) -> np.ndarray:
    return _tom("tom1", 210.0, 0.6, level, rate)


def tom2(level: int, rate: int = RATE) -> np.ndarray:
    return _tom("tom2", 165.0, 0.7, level, rate)


def tom3(level: int, rate: int = RATE) -> np.ndarray:
    return _tom("tom3", 130.0, 0.8, level, rate)


def floortom1(level: int, rate: int = RATE) -> np.ndarray:
    return _tom("floortom1", 92.0, 0.9, level, rate)


# Inharmonic partials shared by the metal sounds (ratios of a bright cymbal-like spectrum).
_HAT_FREQS = (317.0, 465.0, 563.0, 797.0, 823.0, 1219.0, 3150.0, 4470.0, 5660.0, 7440.0)


def _metal(t: np.ndarray, freqs: tuple[float, ...] | np.ndarray, tilt: float,
           rng: np.random.Generator) -> np.ndarray:
    """Sum of sines with random phases; ``tilt`` > 0 favours the high partials."""
    out = np.zeros_like(t)
    phases = rng.uniform(0, 2 * np.pi, len(freqs))
    for f, ph in zip(freqs, phases):
        out += np.sin(2 * np.pi * f * t + ph) * (f / 1000.0) ** tilt
    return out / max(1, len(freqs))


def _hihat(name: str, duration: float, tau: float, level: int, rate: int,
           cut: float = 1.0) -> np.ndarray:
    x = _lev(level)
    rng = _rng(name, level)
    t = _t(duration, rate)
    metal = _metal(t, _HAT_FREQS, -0.3 + 0.6 * x, rng) * 2.0
    noise = rng.standard_normal(len(t)) * (0.3 + 0.7 * x)
    sig = _shape(metal + noise, rate, lo=5500.0 * cut, hi=(7000.0 + 9000.0 * x) * cut, order=2)
    return _finish(sig * _decay(t, tau * (1.0 + 0.3 * x), attack=0.0003), rate, level)


def hihat_closed(level: int, rate: int = RATE) -> np.ndarray:
    return _hihat("hihat-closed", 0.2, 0.03, level, rate)


def hihat_open(level: int, rate: int = RATE) -> np.ndarray:
    return _hihat("hihat-open", 1.0, 0.22, level, rate)


def hihat_pedal(level: int, rate: int = RATE) -> np.ndarray:
    """The foot "chick": the two cymbals clap shut; darker and shorter than a stick stroke."""
    x = _lev(level)
    rng = _rng("hihat-pedal", level)
    t = _t(0.2, rate)
    chick = _hihat("hihat-pedal-metal", 0.2, 0.018, level, rate, cut=0.7).astype(np.float64)
    thud = _shape(rng.standard_normal(len(t)), rate, lo=300.0, hi=1500.0 + 2000.0 * x)
    thud *= _decay(t, 0.01) * 0.15
    return _finish(chick + thud, rate, level)


def _cymbal_partials(name: str, n: int, lo: float, hi: float) -> np.ndarray:
    """A fixed set of partials per cymbal (same for every level: one cymbal, three strokes)."""
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    return np.sort(np.exp(rng.uniform(np.log(lo), np.log(hi), n)))


def ride_bow(level: int, rate: int = RATE) -> np.ndarray:
    x = _lev(level)
    rng = _rng("ride-bow", level)
    t = _t(1.5, rate)
    partials = _cymbal_partials("ride", 40, 350.0, 9000.0)
    wash = _metal(t, partials, -0.2 + 0.7 * x, rng) * _decay(t, 0.5 + 0.2 * x)
    ping = _shape(rng.standard_normal(len(t)), rate, lo=3000.0, hi=6000.0 + 9000.0 * x)
    ping *= _decay(t, 0.02 + 0.02 * x, attack=0.0) * (0.05 + 0.25 * x)
    return _finish(wash * 3.0 + ping, rate, level)


def ride_bell(level: int, rate: int = RATE) -> np.ndarray:
    x = _lev(level)
    rng = _rng("ride-bell", level)
    t = _t(1.5, rate)
    f0 = 640.0
    ratios = (1.0, 2.02, 2.74, 3.96, 5.43, 7.1)
    tone = np.zeros_like(t)
    for i, r in enumerate(ratios):
        # Hard strokes wake the upper modes of the bell.
        tone += np.sin(2 * np.pi * f0 * r * t) * (0.45 + 0.5 * x) ** i * _decay(t, 0.6 / (1 + 0.3 * i))
    wash = _metal(t, _cymbal_partials("ride", 40, 350.0, 9000.0), 0.5 * x, rng)
    wash *= _decay(t, 0.5) * (0.5 + 1.5 * x)
    return _finish(tone + wash, rate, level)


def crash(level: int, rate: int = RATE) -> np.ndarray:
    x = _lev(level)
    rng = _rng("crash", level)
    t = _t(1.8, rate)
    noise = _shape(rng.standard_normal(len(t)), rate, lo=400.0 + 800.0 * x, hi=5000.0 + 11000.0 * x)
    metal = _metal(t, _cymbal_partials("crash", 60, 250.0, 11000.0), -0.2 + 0.8 * x, rng) * 4.0
    env = _decay(t, 0.40 + 0.12 * x, attack=0.002 - 0.0015 * x)
    return _finish((noise + metal) * env, rate, level)


@dataclass(frozen=True)
class Instrument:
    """One instrument of the default kit: its file stem and its synthesiser."""

    stem: str
    make: Callable[[int, int], np.ndarray]


INSTRUMENTS: tuple[Instrument, ...] = (
    Instrument("kick", kick),
    Instrument("snare-head", snare_head),
    Instrument("snare-rim", snare_rim),
    Instrument("tom1", tom1),
    Instrument("tom2", tom2),
    Instrument("tom3", tom3),
    Instrument("floortom1", floortom1),
    Instrument("hihat-closed", hihat_closed),
    Instrument("hihat-open", hihat_open),
    Instrument("hihat-pedal", hihat_pedal),
    Instrument("ride-bow", ride_bow),
    Instrument("ride-bell", ride_bell),
    Instrument("crash", crash),
)


def default_sounds(rate: int = RATE) -> dict[str, np.ndarray]:
    """Every default-kit sound, ``"kick-1": samples`` ..., in a stable order."""
    return {f"{ins.stem}-{lv}": ins.make(lv, rate) for ins in INSTRUMENTS for lv in LEVELS}


def click(accent: bool, rate: int = RATE) -> np.ndarray:
    """The metronome's click: a short pitched blip, higher and louder on the first beat.
    It starts at full height (cosine phase), so its onset is its first sample."""
    t = _t(0.03, rate)
    f = 2000.0 if accent else 1300.0
    x = np.cos(2 * np.pi * f * t) * _decay(t, 0.006, attack=0.0)
    x += np.cos(2 * np.pi * 2.0 * f * t) * _decay(t, 0.003, attack=0.0) * 0.3
    fade = int(0.003 * rate)
    x[len(x) - fade:] *= np.linspace(1.0, 0.0, fade)
    peak = float(np.max(np.abs(x)))
    return (x * ((0.8 if accent else 0.55) / peak)).astype(np.float32)
