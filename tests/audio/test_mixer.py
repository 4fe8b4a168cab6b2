from __future__ import annotations

import numpy as np
import pytest

from drumtutor.core.audio.mixer import MAX_VOICES, Events, Mixer, VoiceBank

from .helpers import RATE, S, constant, impulse, onsets


def bank_one(sound=None, **settings) -> VoiceBank:
    b = VoiceBank(RATE)
    b.add_hitpoint("snare/head", [(1, 128, sound or impulse())], **settings)
    return b


def test_onsets_land_on_round_time_times_rate():
    tempo = 97.0
    step = 60.0 / tempo / 8  # a 1/32 note
    times = []
    for col in range(64):
        for third in (-1, 0, 1):  # triplet offsets: +-1/3 of a 1/32 step
            t = (col + third / 3.0) * step
            if t >= 0 and (col + third) % 5 == 0:
                times.append(t)
    times += [0.5 * k + 1e-9 for k in range(3)] + [1.0 / 3.0, 2.0 / 3.0, 1.23456789]
    times = sorted(set(times))
    b = bank_one()
    out = Mixer(b).render(b.events([S(t, "snare/head") for t in times]))
    assert onsets(out[:, 0]) == sorted({round(t * RATE) for t in times})
    assert onsets(out[:, 1]) == onsets(out[:, 0])


def test_onsets_at_48k():
    b = VoiceBank(48000)
    b.add_hitpoint("k/p", [(1, 128, impulse(rate=48000))])
    times = [0.0, 0.125, 1 / 3, 0.7071]
    out = Mixer(b).render(b.events([S(t, "k/p") for t in times]))
    assert onsets(out[:, 0]) == [round(t * 48000) for t in times]


def test_layer_follows_velocity_and_nearest_when_no_range_holds_it():
    b = VoiceBank(RATE)
    soft, med, hard = impulse(0.1), impulse(0.2), impulse(0.3)
    b.add_hitpoint("s/h", [(10, 50, soft), (51, 95, med), (96, 120, hard)])
    for v, amp in [(10, 0.1), (50, 0.1), (51, 0.2), (95, 0.2), (96, 0.3), (120, 0.3),
                   (3, 0.1), (127, 0.3)]:
        out = Mixer(b).render(b.events([S(0.0, "s/h", v)]))
        assert out[0, 0] == pytest.approx(amp * v / 128.0, rel=1e-6), v


def test_gain_is_velocity_force_and_volume():
    b = bank_one(force=80.0, volume=0.5)
    out = Mixer(b).render(b.events([S(0.0, "snare/head", 64)]))
    assert out[0, 0] == pytest.approx(64 / 128 * 0.8 * 0.5, rel=1e-6)
    b.set_row("snare/head", volume=1.0)
    out = Mixer(b).render(b.events([S(0.0, "snare/head", 64)]))
    assert out[0, 0] == pytest.approx(64 / 128 * 0.8, rel=1e-6)


def test_mute_and_solo():
    b = VoiceBank(RATE)
    b.add_hitpoint("a/x", [(1, 128, impulse(0.5))])
    b.add_hitpoint("b/x", [(1, 128, impulse(0.5))])
    strokes = [S(0.0, "a/x"), S(0.01, "b/x")]
    a_on, b_on = 0, round(0.01 * RATE)

    def heard():
        return onsets(Mixer(b).render(b.events(strokes), length=1000)[:, 0])

    assert heard() == [a_on, b_on]
    b.set_row("a/x", mute=True)
    assert heard() == [b_on]
    b.set_row("a/x", mute=False)
    b.set_row("b/x", solo=True)
    assert heard() == [b_on]
    b.set_row("a/x", solo=True)
    assert heard() == [a_on, b_on]
    b.set_row("b/x", mute=True)  # mute wins over solo
    assert heard() == [a_on]


def test_pan_balance_law():
    b = bank_one(pan=0.5)
    out = Mixer(b).render(b.events([S(0.0, "snare/head", 128)]))
    assert out[0, 0] == pytest.approx(0.5) and out[0, 1] == pytest.approx(1.0)


def test_33rd_voice_steals_the_oldest_with_a_fade():
    """32 voices ring (each a distinct constant level); the 33rd, silent for its first
    samples, makes the oldest fade out over ~3 ms: no jump, and then exactly it is gone."""
    b = VoiceBank(RATE)
    levels = [0.001 * (k + 1) for k in range(MAX_VOICES)]
    for k, lv in enumerate(levels):
        b.add_hitpoint(f"v{k}/x", [(1, 128, constant(lv, 20000))])
    b.add_hitpoint("new/x", [(1, 128, constant(0.5, 20000, lead=1000))])
    strokes = [S(k * 10 / RATE, f"v{k}/x") for k in range(MAX_VOICES)]
    t33 = 2000
    strokes.append(S(t33 / RATE, "new/x"))
    m = Mixer(b)
    out = m.render(b.events(strokes))[:, 0].astype(np.float64)
    before = out[t33 - 1]
    assert before == pytest.approx(sum(levels), rel=1e-5)
    fade = m.steal_fade
    assert fade == round(0.003 * RATE)
    # During the fade the sum falls linearly by the oldest voice's level: no click.
    jumps = np.abs(np.diff(out[t33 - 5:t33 + fade + 5]))
    assert jumps.max() <= levels[0] / fade * 1.01 + 1e-9
    # After it, exactly the oldest (levels[0]) is missing; all 31 others still sound.
    assert out[t33 + fade + 10] == pytest.approx(sum(levels) - levels[0], rel=1e-5)
    # A 34th steals the next oldest.
    strokes.append(S(4000 / RATE, "new/x"))
    m.reset()
    out = m.render(b.events(strokes))[:, 0].astype(np.float64)
    assert out[4000 + fade + 10 - 1] == pytest.approx(sum(levels[2:]) + 0.5, rel=1e-5)


def test_hard_case_many_strokes_inside_one_fade_never_overflows():
    b = bank_one(constant(0.01, 5000))
    strokes = [S(k / RATE, "snare/head") for k in range(200)]
    m = Mixer(b)
    ev = b.events(strokes)
    out = np.zeros((6000, 2), np.float32)
    e = 0
    for a in range(0, 6000, 7):
        e = m.mix_into(out[a:a + 7], a, ev, e)
        assert m.state.playing() <= MAX_VOICES
    assert np.isfinite(out).all()
    # Playing voices plus those still fading out from a steal.
    assert np.max(out) <= 0.01 * 2 * MAX_VOICES * 1.0001


def choke_bank(choke_fade_s=0.008):
    b = VoiceBank(RATE)
    closes = b.group_id("hihat:closes")
    b.add_hitpoint("hihat/edge", [(1, 128, constant(0.5, 40000))], off_by=closes)
    b.add_hitpoint("hihat/bow", [(1, 128, constant(0.25, 600, lead=500))], group=closes)
    b.add_hitpoint("hihat/pedal", [(1, 128, constant(0.25, 600, lead=500))], group=closes)
    b.add_hitpoint("kick/pedal", [(1, 128, constant(0.25, 600, lead=500))])
    return b


@pytest.mark.parametrize("closer", ["hihat/bow", "hihat/pedal"])
def test_hihat_choke(closer):
    b = choke_bank()
    m = Mixer(b)
    out = m.render(b.events([S(0.0, "hihat/edge"), S(1000 / RATE, closer)]))[:, 0]
    fade = m.choke_fade
    assert out[999] == pytest.approx(0.5)
    assert np.all(np.abs(np.diff(out[990:1000 + fade])) <= 0.5 / fade * 1.01)
    assert out[1000 + fade + 1] == 0.0  # the open hat is gone; the closer is still silent
    assert len(out) == 40000  # rendered length still covers the tail it would have had


def test_kick_does_not_choke_the_hihat():
    b = choke_bank()
    out = Mixer(b).render(b.events([S(0.0, "hihat/edge"), S(1000 / RATE, "kick/pedal")]))[:, 0]
    assert out[1000 + 300] == pytest.approx(0.5)


def test_block_by_block_equals_one_call():
    rng = np.random.default_rng(1)
    b = VoiceBank(RATE)
    for k in range(6):
        b.add_hitpoint(f"p{k}/x", [(1, 64, constant(0.01 * (k + 1), 3000 + 500 * k)),
                                   (65, 128, impulse(0.2, 900))])
    closes = b.group_id("g")
    b.voices["p0/x"].off_by = closes
    b.voices["p1/x"].group = closes
    strokes = sorted((S(float(t), f"p{int(k)}/x", int(v)) for t, k, v in zip(
        rng.uniform(0, 2, 300), rng.integers(0, 6, 300), rng.integers(1, 129, 300))),
        key=lambda s: s.time)
    ev = b.events(strokes)
    m = Mixer(b)
    whole = m.render(ev)
    for block in (1, 17, 256, 4096):
        assert np.array_equal(m.render(ev, block=block), whole), block
    # Irregular blocks, as a sound device asks for them.
    m.reset()
    out = np.zeros_like(whole)
    a, e = 0, 0
    while a < len(out):
        n = int(rng.integers(1, 2000))
        e = m.mix_into(out[a:a + n], a, ev, e)
        a += n
    assert np.array_equal(out, whole)


def test_late_event_starts_part_way_in():
    b = bank_one(constant(0.25, 100))
    m = Mixer(b)
    out = np.zeros((50, 2), np.float32)
    ev = b.events([S(-10 / RATE, "snare/head", 128)])
    m.mix_into(out, 0, ev)
    assert np.allclose(out[:, 0], 0.25)
    assert m.state.pos[m.state.state != 0][0] == 60


def test_events_concat_and_shift():
    b = bank_one()
    ev = b.events([S(0.0, "snare/head"), S(0.5, "snare/head")])
    two = Events.concat([ev, ev.shifted(RATE)])
    assert list(two.onset) == [0, RATE // 2, RATE, RATE + RATE // 2]
    assert len(Events.concat([])) == 0
