"""Strokes to audio: the voice bank (what each hitpoint sounds like) and the mixer.

Gain of a stroke (linear amplitude, documented curve)::

    gain = velocity / 128  x  force / 100  x  row volume

The curve is deliberately linear in velocity: the dynamic levels already change the timbre
and the level of the sample, and the velocity scales within a level, as SPEC §5 asks.
A muted row is silent; when any row is soloed, every row that is not soloed is silent too
(mute wins over solo, as on a mixing desk).

Pan (optional, ``spread``): a hitpoint is placed from the *drummer's* point of view, from
its x in the kit (H-Anim: +X is the drummer's left); a balance law keeps centre at unity on
both channels.

Onsets are exact: a stroke at ``time`` seconds starts on sample ``round(time * rate)``
(Python's ``round``, half to even). A grace note (``Stroke.grace`` >= 1) keeps its main
note's tick and its own earlier time: the event holds that ``lead`` (seconds), so a loop
pass placed by ticks still puts it at tick x tick length - lead.

Hi-hat states (``Stroke.hihat``): a stick hitpoint of a hi-hat sounds

* ``closed``: the part's closed sound (its bow's levels), and chokes what rings open;
* ``open``: the part's open sound (its edge's levels), ringing until a closed stroke or the
  pedal chokes it;
* ``half``: the open sound with a short envelope (full for ``HALF_HOLD_S``, then an
  exponential decay of ``HALF_DECAY_S``, gone by ``HALF_END_S``): the sizzle of half-closed
  cymbals. It chokes what rings open (the cymbals close on it) and is itself choked by the
  next closed stroke.

A stroke without a state sounds as its hitpoint always did (bow closed, edge open).
"""
from __future__ import annotations

import threading
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from drumtutor.core.audio.samples import Sound, load_sound
from drumtutor.core.audio.voices import VoiceState
from drumtutor.core.base.errors import AudioError

MAX_VOICES = 32
STEAL_FADE_S = 0.003
CHOKE_FADE_S = 0.008
PAN_HALF_WIDTH_M = 0.6  # a hitpoint this far to one side is panned fully (times spread)

# Mute groups as data: per part role, the hitpoint names that ring open and are choked by
# any other hitpoint of the same part (a hi-hat's closed bow stroke or its pedal chick).
CHOKED_BY_SIBLINGS: dict[str, frozenset[str]] = {
    "hihat": frozenset({"edge", "open"}),
}
HIHAT_STATES = ("open", "half", "closed")
HALF_HOLD_S = 0.045
HALF_DECAY_S = 0.06
HALF_END_S = 0.35


@dataclass(frozen=True)
class Layer:
    """One dynamic level: velocities vmin..vmax play bank sound ``sound``."""

    vmin: int
    vmax: int
    sound: int


@dataclass
class HitpointVoice:
    hitpoint: str
    layers: tuple[Layer, ...]
    force: float = 100.0
    volume: float = 1.0
    mute: bool = False
    solo: bool = False
    pan: float = 0.0
    group: int = -1
    off_by: int = -1
    ignore_solo: bool = False  # the metronome keeps clicking when a row is soloed
    row: str | None = None  # the row whose volume/mute/solo it follows (None: its own)


def onsets_for(times: np.ndarray, rate: int) -> np.ndarray:
    """The one rounding rule: sample = round(time x rate), half to even (as Python's round)."""
    return np.rint(np.asarray(times, np.float64) * rate).astype(np.int64)


@dataclass
class Events:
    """Sorted, ready-to-mix events (parallel arrays). ``time`` is the event's time in
    seconds on its own clock, ``tick`` its song position in ticks (-1 when unknown)."""

    onset: np.ndarray
    sound: np.ndarray
    gain_l: np.ndarray
    gain_r: np.ndarray
    group: np.ndarray
    off_by: np.ndarray
    time: np.ndarray
    tick: np.ndarray
    lead: np.ndarray  # seconds before its tick (a grace note); 0 for every other event

    @classmethod
    def empty(cls) -> Events:
        return cls(np.zeros(0, np.int64), np.zeros(0, np.int32), np.zeros(0, np.float32),
                   np.zeros(0, np.float32), np.zeros(0, np.int32), np.zeros(0, np.int32),
                   np.zeros(0, np.float64), np.zeros(0, np.int64), np.zeros(0, np.float64))

    @classmethod
    def build(cls, rate: int, rows: Sequence[tuple]) -> Events:
        """From rows (time, sound, gain_l, gain_r, group, off_by, tick[, lead])."""
        if not rows:
            return cls.empty()
        a = list(zip(*rows))
        time = np.asarray(a[0], np.float64)
        lead = np.asarray(a[7], np.float64) if len(a) > 7 else np.zeros(len(time), np.float64)
        ev = cls(onsets_for(time, rate), np.asarray(a[1], np.int32),
                 np.asarray(a[2], np.float32), np.asarray(a[3], np.float32),
                 np.asarray(a[4], np.int32), np.asarray(a[5], np.int32), time,
                 np.asarray(a[6], np.int64), lead)
        return ev.sorted()

    def __len__(self) -> int:
        return int(self.onset.shape[0])

    def sorted(self) -> Events:
        return self.take(np.argsort(self.onset, kind="stable"))

    def take(self, idx: np.ndarray) -> Events:
        return Events(*(getattr(self, f)[idx] for f in self.__dataclass_fields__))

    def shifted(self, samples: int) -> Events:
        """The same events ``samples`` later (integer shift: every gap kept exactly)."""
        ev = self.take(np.arange(len(self)))
        ev.onset = ev.onset + np.int64(samples)
        return ev

    def at_ticks(self, ticks: np.ndarray, tick_s: float, rate: int) -> Events:
        """The events placed at ``ticks``: time = tick x tick_s (less a grace note's lead),
        onset rounded from it."""
        ticks = np.asarray(ticks, np.int64)
        return self.at(ticks, ticks * tick_s, rate)

    def at(self, ticks: np.ndarray, times: np.ndarray, rate: int) -> Events:
        """The events placed at ``ticks`` whose grid times are ``times`` (from a tempo
        map; less a grace note's lead), onsets rounded from them."""
        ev = self.take(np.arange(len(self)))
        ev.tick = np.asarray(ticks, np.int64)
        ev.time = np.asarray(times, np.float64)
        if ev.lead.any():
            ev.time = ev.time - ev.lead
        ev.onset = onsets_for(ev.time, rate)
        return ev.sorted() if ev.lead.any() else ev

    @staticmethod
    def concat(parts: Iterable[Events]) -> Events:
        parts = [p for p in parts if len(p)]
        if not parts:
            return Events.empty()
        fields = Events.__dataclass_fields__
        return Events(*(np.concatenate([getattr(p, f) for p in parts]) for f in fields)).sorted()


@dataclass
class VoiceBank:
    """Every hitpoint's dynamic levels, decoded at ``rate``, plus row settings."""

    rate: int
    sounds: list[Sound] = field(default_factory=list)
    voices: dict[str, HitpointVoice] = field(default_factory=dict)
    errors: list[AudioError] = field(default_factory=list)
    groups: dict[str, int] = field(default_factory=dict)
    _derived: dict[str, int] = field(default_factory=dict)
    _packed: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    # Held while sounds are added and while they are packed: the audio thread packs every
    # block while another thread may add the metronome's clicks (a pack made while one was
    # added must not be kept, or an event names a sound past its end).
    lock: threading.RLock = field(default_factory=threading.RLock, repr=False, compare=False)

    # --- building -----------------------------------------------------------------------
    def add_sound(self, sound: Sound) -> int:
        if sound.rate != self.rate:
            raise ValueError(f"sound at {sound.rate} Hz in a {self.rate} Hz bank")
        with self.lock:
            self.sounds.append(sound)
            self._packed = None
            return len(self.sounds) - 1

    def group_id(self, name: str) -> int:
        return self.groups.setdefault(name, len(self.groups))

    def add_hitpoint(self, hitpoint: str, levels: Sequence[tuple[int, int, Sound]],
                     **settings: Any) -> HitpointVoice:
        layers = tuple(Layer(int(lo), int(hi), self.add_sound(s)) for lo, hi, s in levels)
        hv = HitpointVoice(hitpoint, layers, **settings)
        self.voices[hitpoint] = hv
        return hv

    @classmethod
    def from_kit(cls, kit: Any, song: Any = None, rate: int = 44100,
                 spread: float = 0.0) -> VoiceBank:
        """Load every dynamic level of every hitpoint of ``kit``; row settings from ``song``
        (``song.rows[hid]`` with volume, mute, solo). A sound that cannot be loaded is an
        ``AudioError`` in ``bank.errors``; its level is left out and the rest loads."""
        bank = cls(rate)
        rows = getattr(song, "rows", None) or {}
        cache: dict[str, Sound] = {}
        for ref in kit.hitpoints():
            hid, part, hp = ref.id, ref.part, ref.hitpoint
            levels: list[tuple[int, int, Sound]] = []
            for lv in hp.levels:
                path = kit.sound_path(lv.sound)
                try:
                    snd = cache.get(str(path)) or load_sound(path, rate, f"hitpoint {hid}")
                except AudioError as exc:
                    bank.errors.append(exc)
                    continue
                cache[str(path)] = snd
                levels.append((lv.vmin, lv.vmax, snd))
            row = rows.get(hid)
            pan = 0.0
            if spread:
                x = float(np.asarray(kit.hitpoint_world(hid))[0])
                pan = float(np.clip(-x / PAN_HALF_WIDTH_M, -1.0, 1.0)) * spread
            group, off_by = bank._mute_groups(part, hp)
            bank.add_hitpoint(
                hid, levels, force=float(getattr(hp, "force", 100.0)),
                volume=float(getattr(row, "volume", 1.0)) if row is not None else 1.0,
                mute=bool(getattr(row, "mute", False)), solo=bool(getattr(row, "solo", False)),
                pan=pan, group=group, off_by=off_by)
        for part in {ref.part.id: ref.part for ref in kit.hitpoints()}.values():
            if getattr(getattr(part, "spec", None), "role", None) == "hihat":
                bank._add_hihat_states(part)
        return bank

    def _add_hihat_states(self, part: Any) -> None:
        """The voices ``HID#open``, ``HID#half``, ``HID#closed`` of each stick hitpoint of a
        hi-hat part: they reuse the part's own open and closed sounds (see the module's
        doc) and follow the hitpoint's row and force."""
        from drumtutor.core.kit.catalog import STICK_KINDS

        choked = CHOKED_BY_SIBLINGS["hihat"]
        own = {hp.name: self.voices.get(f"{part.id}/{hp.name}") for hp in part.hitpoints}
        own = {n: v for n, v in own.items() if v is not None and v.layers}
        open_src = next((v for n, v in own.items() if n in choked), None)
        closed_src = next((v for n, v in own.items() if n not in choked
                           and part.hitpoint(n).kind in STICK_KINDS), None)
        closer = self.group_id(f"{part.id}:closes")
        for hp in part.hitpoints:
            hv = own.get(hp.name)
            if hv is None or hp.kind not in STICK_KINDS:
                continue
            opened = (open_src or hv).layers
            half = tuple(Layer(ly.vmin, ly.vmax, self._half_open(ly.sound)) for ly in opened)
            for state, layers, group, off_by in (
                    ("open", opened, -1, closer), ("half", half, closer, closer),
                    ("closed", (closed_src or hv).layers, closer, -1)):
                self.voices[f"{hv.hitpoint}#{state}"] = HitpointVoice(
                    f"{hv.hitpoint}#{state}", layers, force=hv.force, volume=hv.volume,
                    mute=hv.mute, solo=hv.solo, pan=hv.pan, group=group, off_by=off_by,
                    row=hv.hitpoint)

    def _half_open(self, sound: int) -> int:
        """A half-open version of bank sound ``sound`` (made once per sound)."""
        key = f"half:{sound}"
        if key in self._derived:
            return self._derived[key]
        src = self.sounds[sound]
        n = min(src.frames, round(HALF_END_S * self.rate))
        t = np.arange(n) / self.rate
        env = np.exp(-np.maximum(t - HALF_HOLD_S, 0.0) / HALF_DECAY_S)
        if n == round(HALF_END_S * self.rate):  # cut short: the last 5 ms fade to zero
            ramp = max(1, int(0.005 * self.rate))
            env[-ramp:] *= np.linspace(1.0, 0.0, ramp)
        data = np.ascontiguousarray(src.data[:n] * env[:, None].astype(np.float32), np.float32)
        data.flags.writeable = False
        idx = self.add_sound(Sound(src.path, src.rate, data))
        self._derived[key] = idx
        return idx

    def voice_for(self, hitpoint: str, hihat: str | None = None) -> str:
        """The voice a stroke on ``hitpoint`` plays: its hi-hat state's when it has one."""
        if hihat:
            key = f"{hitpoint}#{hihat}"
            if key in self.voices:
                return key
        return hitpoint

    def _mute_groups(self, part: Any, hp: Any) -> tuple[int, int]:
        role = getattr(getattr(part, "spec", None), "role", None)
        choked = CHOKED_BY_SIBLINGS.get(role or "")
        if choked is None:
            return -1, -1
        closer = self.group_id(f"{part.id}:closes")
        if hp.name in choked:
            return -1, closer
        return closer, -1

    def apply_rows(self, song: Any) -> None:
        """Take every row's volume, mute and solo from ``song.rows`` (after an edit)."""
        rows = getattr(song, "rows", None) or {}
        for hid, hv in self.voices.items():
            if hv.ignore_solo:
                continue
            row = rows.get(hv.row or hid)
            hv.volume = float(getattr(row, "volume", 1.0)) if row is not None else 1.0
            hv.mute = bool(getattr(row, "mute", False))
            hv.solo = bool(getattr(row, "solo", False))

    def set_row(self, hitpoint: str, *, volume: float | None = None, mute: bool | None = None,
                solo: bool | None = None) -> None:
        self.voices[hitpoint]  # KeyError for a hitpoint the bank does not hold
        for hid, hv in self.voices.items():
            if hid != hitpoint and hv.row != hitpoint:
                continue
            if volume is not None:
                hv.volume = float(volume)
            if mute is not None:
                hv.mute = bool(mute)
            if solo is not None:
                hv.solo = bool(solo)

    # --- queries ------------------------------------------------------------------------
    def audible(self, hitpoint: str) -> bool:
        hv = self.voices.get(hitpoint)
        if hv is None or hv.mute:
            return False
        if hv.ignore_solo:
            return True
        any_solo = any(v.solo for v in self.voices.values())
        return hv.solo or not any_solo

    def layer_for(self, hitpoint: str, velocity: int) -> Layer | None:
        """The level whose range holds ``velocity``; else the nearest range (first wins)."""
        hv = self.voices.get(hitpoint)
        if hv is None or not hv.layers:
            return None
        for layer in hv.layers:
            if layer.vmin <= velocity <= layer.vmax:
                return layer
        return min(hv.layers, key=lambda ly: max(ly.vmin - velocity, velocity - ly.vmax))

    def gain(self, hitpoint: str, velocity: int) -> float:
        hv = self.voices[hitpoint]
        return velocity / 128.0 * hv.force / 100.0 * hv.volume

    def packed(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(offsets, lengths, data float32[N, 2]) of all sounds, laid end to end."""
        packed = self._packed
        if packed is not None:  # every block: no lock once packed
            return packed
        with self.lock:
            if self._packed is None:
                lens = np.array([s.frames for s in self.sounds], np.int64)
                offs = (np.concatenate([[0], np.cumsum(lens)[:-1]]).astype(np.int64)
                        if len(lens) else np.zeros(0, np.int64))
                data = (np.concatenate([s.data for s in self.sounds]) if self.sounds
                        else np.zeros((1, 2), np.float32))
                self._packed = (offs, lens, np.ascontiguousarray(data, np.float32))
            return self._packed

    def events(self, strokes: Iterable[Any], tick_s: float | None = None,
               seconds_of: Callable[[int], float] | None = None) -> Events:
        """Events of the audible strokes (anything with ``.time``, ``.hitpoint``,
        ``.velocity``). ``tick_s``: the tick's length, to number each stroke's tick;
        ``seconds_of``: a tick's grid time (the tempo map), for a grace note's lead."""
        rows = []
        for s in strokes:
            hid = self.voice_for(s.hitpoint, getattr(s, "hihat", None))
            if not self.audible(hid):
                continue
            layer = self.layer_for(hid, int(s.velocity))
            if layer is None:
                continue
            hv = self.voices[hid]
            g = self.gain(hid, int(s.velocity))
            gl = g * min(1.0, 1.0 - hv.pan)
            gr = g * min(1.0, 1.0 + hv.pan)
            tick = getattr(s, "tick", None)
            if tick is None:
                tick = round(float(s.time) / tick_s) if tick_s else -1
            lead = 0.0
            if getattr(s, "grace", 0) and tick_s and tick >= 0:
                grid = seconds_of(tick) if seconds_of is not None else tick * tick_s
                lead = grid - float(s.time)  # how long before its main note
            rows.append((float(s.time), layer.sound, gl, gr, hv.group, hv.off_by, tick, lead))
        return Events.build(self.rate, rows)


_KERNEL_READY = threading.Event()
_KERNEL_LOCK = threading.Lock()
_kernel_loading = False


def load_kernel_in_background(bank: VoiceBank) -> None:
    """Import numba and load the compiled mixing kernel on a thread of its own (~0.3 s,
    ~90 MiB: docs/decisions/0013), so an "auto" mixer switches to it when it is ready.
    Called when the live stream is first started, not before: an app that is not
    playing never holds numba."""
    global _kernel_loading
    from drumtutor.core.compiled import aot

    if aot.kernel("mix_block") is not None:
        return  # built ahead of time: no numba to load (drumtutor/core/compiled/aot.py)
    with _KERNEL_LOCK:
        if _kernel_loading:
            return
        _kernel_loading = True

    def load():
        try:
            from drumtutor.core.audio.kernel import mix_block  # noqa: F401

            Mixer(bank, engine="numba").warm()  # the bank's own array types: one compile
            _KERNEL_READY.set()
        except Exception:  # noqa: BLE001, S110 - the numpy engine goes on mixing, just slower
            pass

    # Not a daemon: a process that exits while numba is loading waits for it, rather than
    # tearing the interpreter down under a thread inside LLVM (a crash at exit).
    threading.Thread(target=load, name="mixer-kernel", daemon=False).start()


class Mixer:
    """Mixes events from a bank, block by block; the voice state survives between blocks.

    ``engine``: "numba" (the compiled kernel, for the live stream), "numpy" (the same
    samples bit for bit without loading numba, for files: see ``drumtutor.core.audio.npmix``) or
    "auto" (the kernel compiled ahead of time, ``drumtutor.core.compiled.aot``, when it was built; else
    numpy until ``load_kernel_in_background`` has the kernel ready, then numba: all give
    the same samples and share the voice state, so the switch is seamless)."""

    def __init__(self, bank: VoiceBank, max_voices: int = MAX_VOICES,
                 steal_fade_s: float = STEAL_FADE_S, choke_fade_s: float = CHOKE_FADE_S,
                 engine: str = "numba"):
        if engine not in ("numba", "numpy", "auto"):
            raise ValueError(f"unknown mixing engine {engine!r}")
        self.bank = bank
        self.engine = engine
        self.max_voices = max_voices
        self.steal_fade = max(1, round(steal_fade_s * bank.rate))
        self.choke_fade = max(1, round(choke_fade_s * bank.rate))
        self.state = VoiceState.new(max_voices)

    def reset(self) -> None:
        self.state = VoiceState.new(self.max_voices)

    def warm(self) -> None:
        """Run the kernel once on nothing, so numba's compiled code is loaded (~0.2 s the
        first time in a process) before a real-time caller needs it. An "auto" mixer's
        kernel loads in the background instead (``load_kernel_in_background``)."""
        if self.engine == "auto":
            load_kernel_in_background(self.bank)
            return
        state, self.state = self.state, VoiceState.new(self.max_voices)
        try:
            self.mix_into(np.zeros((1, 2), np.float32), 0, Events.empty())
        finally:
            self.state = state

    def mix_into(self, out: np.ndarray, start: int, events: Events, e0: int = 0) -> int:
        """Add samples [start, start + len(out)) to ``out``; returns the next event index."""
        offs, lens, data = self.bank.packed()
        st = self.state
        if self.engine == "auto":
            from drumtutor.core.compiled import aot

            compiled = aot.kernel("mix_block")
            if compiled is not None and out.flags.c_contiguous and out.dtype == np.float32:
                return int(compiled(
                    out, int(start), events.onset, events.sound, events.gain_l,
                    events.gain_r, events.group, events.off_by, int(e0), offs, lens, data,
                    st.state, st.sound, st.pos, st.seq, st.off_by, st.fade_left,
                    st.fade_scale, st.gain_l, st.gain_r, st.counters, int(self.max_voices),
                    int(self.steal_fade), int(self.choke_fade)))
        if self.engine == "numpy" or (self.engine == "auto" and not _KERNEL_READY.is_set()):
            from drumtutor.core.audio.npmix import mix_block as np_mix

            return np_mix(out, int(start), events.onset, events.sound, events.gain_l,
                          events.gain_r, events.group, events.off_by, int(e0), offs, lens,
                          data, st, self.max_voices, self.steal_fade, self.choke_fade)
        from drumtutor.core.audio.kernel import mix_block  # numba: loaded only when asked for

        return int(mix_block(
            out, np.int64(start), events.onset, events.sound, events.gain_l, events.gain_r,
            events.group, events.off_by, np.int64(e0), offs, lens, data,
            st.state, st.sound, st.pos, st.seq, st.off_by, st.fade_left, st.fade_scale,
            st.gain_l, st.gain_r, st.counters,
            np.int64(self.max_voices), np.int64(self.steal_fade), np.int64(self.choke_fade)))

    def end_of(self, events: Events) -> int:
        """The sample after the last sound of ``events`` has ended (its tail included)."""
        if not len(events):
            return 0
        _, lens, _ = self.bank.packed()
        return int(np.max(events.onset + lens[events.sound]))

    def render(self, events: Events, length: int | None = None, block: int = 0) -> np.ndarray:
        """The whole of ``events`` from sample 0, tails included, as float32[n, 2].
        ``block`` > 0 mixes in blocks of that size (same result, used for progress)."""
        self.reset()
        n = self.end_of(events) if length is None else int(length)
        out = np.zeros((max(n, 0), 2), np.float32)
        if block <= 0:
            self.mix_into(out, 0, events)
            return out
        e = 0
        for a in range(0, n, block):
            e = self.mix_into(out[a:a + block], a, events, e)
        return out
