"""Flams, drags and hi-hat states as they sound: grace notes on their exact sample (also in
loop passes), open/half/closed hi-hat strokes playing the right sounds and choking as a
drummer expects."""
from __future__ import annotations

import numpy as np
import pytest

from drumtutor.core.audio.mixer import HALF_END_S, VoiceBank
from drumtutor.core.audio.render import render, render_events
from drumtutor.core.audio.schedule import Score
from drumtutor.core.song.model import Block, Note, Song
from drumtutor.core.timeline.strokes import strokes

from .conftest import impulse_amp
from .helpers import onsets

RATE = 44100


def song_with(notes: dict, tempo: float = 100.0, blocks: int = 1) -> Song:
    return Song(title="t", tempo=tempo,
                blocks=[Block(32, notes=dict(notes)) for _ in range(blocks)])


GRACES = {("snare/head", 8): Note(110, grace="flam"), ("tom1/head", 16): Note(100, grace="drag"),
          ("kick/pedal", 0): Note(100), ("snare/head", 24): Note(90, offset=1, grace="flam"),
          ("hihat/bow", 4): Note(80)}


@pytest.mark.parametrize("tempo", [60.0, 100.0, 173.0])
def test_grace_notes_sound_at_their_own_time(impulse_kit, tempo):
    song = song_with(GRACES, tempo, blocks=2)
    bank = VoiceBank.from_kit(impulse_kit, song, RATE)
    r = render(bank, Score.from_song(impulse_kit, song))
    ss = strokes(impulse_kit, song)
    graces = [s for s in ss if s.grace]
    assert len(graces) == 2 * 4  # a flam's one and a drag's two, twice
    assert onsets(r.audio[:, 0]) == sorted({round(s.time * RATE) for s in ss})
    # A flam's grace note is 30 ms early, softer, the file of its own velocity's level.
    flam = next(s for s in graces if s.step == 8)
    main = next(s for s in ss if s.step == 8 and not s.grace and s.hitpoint == "snare/head")
    assert round((main.time - flam.time) * RATE) == round(0.030 * RATE)
    amp = impulse_amp(bank.sounds[bank.layer_for("snare/head", flam.velocity).sound].path.name)
    assert r.audio[round(flam.time * RATE), 0] == pytest.approx(amp * flam.velocity / 128, rel=1e-5)


def test_grace_notes_in_loop_passes(impulse_kit):
    song = song_with(GRACES, 120.0, blocks=2)
    bank = VoiceBank.from_kit(impulse_kit, song, RATE)
    ev, start, _ = render_events(bank, Score.from_song(impulse_kit, song), block=1, loops=4)
    ss = strokes(impulse_kit, song, block=1, loops=4)
    assert sorted(ev.onset - start) == sorted(round(s.time * RATE) for s in ss)
    assert np.all(np.diff(ev.onset) >= 0)


def open_close(kit, notes, tempo=120.0):
    song = song_with(notes, tempo)
    bank = VoiceBank.from_kit(kit, song, RATE)
    return bank, render(bank, Score.from_song(kit, song)).audio[:, 0]


def test_hihat_state_picks_the_sound(impulse_kit):
    """Impulse kit: the amplitude tells the file. A bow stroke tagged open plays the open
    sample; an edge stroke tagged closed plays the closed one; untagged they are as before."""
    cases = [("hihat/bow", None, "hihat-closed-2.wav"), ("hihat/bow", "open", "hihat-open-2.wav"),
             ("hihat/edge", None, "hihat-open-2.wav"), ("hihat/edge", "closed",
                                                         "hihat-closed-2.wav"),
             ("hihat/bow", "half", "hihat-open-2.wav")]
    for hid, state, name in cases:
        _, out = open_close(impulse_kit, {(hid, 0): Note(80, hihat=state)})
        assert out[0] == pytest.approx(impulse_amp(name) * 80 / 128, rel=1e-5), (hid, state)


def ring_length(x: np.ndarray, start: int) -> int:
    loud = np.flatnonzero(np.abs(x[start:]) > 1e-4)
    return int(loud[-1]) + 1 if len(loud) else 0


def test_open_half_closed_ring_and_choke(default_kit):
    beat = RATE // 2  # a quarter at 120 BPM
    _, opened = open_close(default_kit, {("hihat/bow", 0): Note(100, hihat="open")})
    _, half = open_close(default_kit, {("hihat/bow", 0): Note(100, hihat="half")})
    _, closed = open_close(default_kit, {("hihat/bow", 0): Note(100, hihat="closed")})
    ring = {k: ring_length(v, 0) for k, v in (("open", opened), ("half", half),
                                              ("closed", closed))}
    assert ring["open"] > beat  # an open hat rings past the next beat
    assert ring["half"] <= round(HALF_END_S * RATE) < ring["open"]
    assert ring["half"] > round(0.1 * RATE)  # but it is a sizzle, not a chick
    # The first 45 ms of a half-open stroke are the open sound itself.
    n = round(0.045 * RATE)
    assert np.allclose(half[:n], opened[:n], atol=1e-7)
    # A closed stroke, a half-open one or the pedal a beat later chokes an open hat:
    # after the choke fade only the closer's own sound is left.
    fade = round(0.008 * RATE)
    for closer in (Note(90, hihat="closed"), Note(90, hihat="half"), Note(90)):
        hid = "hihat/pedal" if closer.hihat is None else "hihat/bow"
        _, both = open_close(default_kit, {("hihat/bow", 0): Note(100, hihat="open"),
                                           (hid, 8): closer})
        _, alone = open_close(default_kit, {(hid, 8): closer})
        after = slice(beat + fade + 1, beat + fade + 20000)
        m = min(len(alone), len(both)) - beat - fade - 1
        assert np.allclose(both[after][:m], alone[after][:m], atol=1e-6), (hid, closer)
    # An open stroke does not choke a ringing open hat; a kick does not either.
    _, twice = open_close(default_kit, {("hihat/bow", 0): Note(100, hihat="open"),
                                        ("kick/pedal", 8): Note(100)})
    assert np.abs(twice[beat + 20000:beat + 22000]).max() > 1e-3


def test_state_voices_follow_their_rows(default_kit):
    from drumtutor.core.song.model import RowSettings

    song = song_with({("hihat/bow", 0): Note(100, hihat="open"), ("snare/head", 8): Note(100)})
    song.rows["hihat/bow"] = RowSettings(mute=True)
    bank = VoiceBank.from_kit(default_kit, song, RATE)
    assert not bank.audible("hihat/bow#open")
    ev, _, _ = render_events(bank, Score.from_song(default_kit, song))
    assert len(ev) == 1
    bank.set_row("hihat/bow", mute=False, volume=0.5)
    assert bank.audible("hihat/bow#open") and bank.voices["hihat/bow#half"].volume == 0.5
