from __future__ import annotations

import hashlib
import math

import numpy as np
import pytest

from drumtutor.core.audio.mixer import Mixer, VoiceBank
from drumtutor.core.audio.render import render, render_events
from drumtutor.core.audio.schedule import Score
from drumtutor.core.song.model import Block, Note, RowSettings, Song
from drumtutor.core.timeline.strokes import strokes

from .conftest import impulse_amp, make_impulse_kit
from .helpers import onsets


def song_of(blocks: list[dict[tuple[str, int], tuple[int, int]]], tempo: float = 100.0,
            length: int = 32) -> Song:
    return Song(title="t", tempo=tempo, blocks=[
        Block(length=length, notes={k: Note(v, o) for k, (v, o) in b.items()}) for b in blocks])


TRIPLETS = {
    ("snare/head", 8): (110, 0), ("snare/head", 9): (60, 1), ("snare/head", 11): (60, -1),
    ("kick/pedal", 0): (120, 0), ("kick/pedal", 13): (90, 1), ("hihat/bow", 4): (40, 0),
    ("hihat/bow", 20): (100, -1), ("hihat/bow", 21): (100, 1), ("ride/bow", 31): (70, 1),
    ("tom1/head", 16): (80, 0), ("floortom1/head", 17): (80, -1),
}


@pytest.mark.parametrize("tempo", [100.0, 97.0, 133.0, 200.0, 37.5])
@pytest.mark.parametrize("rate", [44100, 48000])
def test_every_onset_lands_on_round_time_times_rate(tmp_path, tempo, rate):
    """Triplet offsets, several blocks, tempos where t x rate falls on .5: the rendered
    impulses sit exactly on round(stroke.time x rate) of the timeline's strokes."""
    impulse_kit = make_impulse_kit(tmp_path, rate)
    song = song_of([TRIPLETS, TRIPLETS, {("crash1/edge", 0): (127, 0)}], tempo)
    bank = VoiceBank.from_kit(impulse_kit, song, rate)
    assert bank.errors == []
    r = render(bank, Score.from_song(impulse_kit, song))
    assert r.song_start == 0
    ss = strokes(impulse_kit, song)
    expected = sorted({round(s.time * rate) for s in ss})
    assert onsets(r.audio[:, 0]) == expected
    # And what sounds there is the file of the level the velocity picks, at its gain.
    for s in ss:
        layer = bank.layer_for(s.hitpoint, s.velocity)
        ref = next(r for r in impulse_kit.hitpoints() if r.id == s.hitpoint)
        lv = next(lv for lv in ref.hitpoint.levels if lv.vmin <= s.velocity <= lv.vmax)
        assert bank.sounds[layer.sound].path.name == lv.sound
    one = [s for s in ss if sum(1 for o in ss if round(o.time * rate) == round(s.time * rate)) == 1]
    for s in one:
        amp = impulse_amp(bank.sounds[bank.layer_for(s.hitpoint, s.velocity).sound].path.name)
        got = r.audio[round(s.time * rate), 0]
        assert got == pytest.approx(amp * s.velocity / 128.0, rel=1e-5), s


def test_tempo_override_moves_every_onset(impulse_kit):
    song = song_of([TRIPLETS], 120.0)
    bank = VoiceBank.from_kit(impulse_kit, song, 44100)
    for tempo in (60.0, 119.0, 180.0):
        r = render(bank, Score.from_song(impulse_kit, song), tempo)
        assert onsets(r.audio[:, 0]) == sorted(
            {round(s.time * 44100) for s in strokes(impulse_kit, song, tempo)})
        assert len(r.audio) >= round(song.duration(tempo) * 44100)


@pytest.mark.parametrize("velocity,level", [(1, 1), (50, 1), (51, 2), (95, 2), (96, 3), (128, 3)])
def test_layer_follows_velocity_in_the_default_kit_ranges(impulse_kit, velocity, level):
    song = song_of([{("snare/head", 0): (velocity, 0)}])
    bank = VoiceBank.from_kit(impulse_kit, song, 44100)
    r = render(bank, Score.from_song(impulse_kit, song))
    assert r.audio[0, 0] == pytest.approx(
        impulse_amp(f"snare-head-{level}.wav") * velocity / 128, rel=1e-5)


def test_row_volume_mute_solo_and_force(impulse_kit):
    notes = {("snare/head", 0): (128, 0), ("kick/pedal", 8): (128, 0)}
    song = song_of([notes])
    k_on = round(strokes(impulse_kit, song)[1].time * 44100)
    score = Score.from_song(impulse_kit, song)

    def out():
        bank = VoiceBank.from_kit(impulse_kit, song, 44100)
        return render(bank, score).audio[:, 0]

    base = out()
    snare, kick = base[0], base[k_on]
    song.rows["snare/head"] = RowSettings(volume=0.25)
    assert out()[0] == pytest.approx(snare * 0.25)
    song.rows["snare/head"] = RowSettings(mute=True)
    assert onsets(out()) == [k_on]
    song.rows["snare/head"] = RowSettings()
    song.rows["kick/pedal"] = RowSettings(solo=True)
    assert onsets(out()) == [k_on]
    song.rows.clear()
    impulse_kit.hitpoint_ref("kick/pedal").hitpoint.force = 50.0
    assert out()[k_on] == pytest.approx(kick * 0.5)


def test_hihat_mute_groups_come_from_the_kit(default_kit):
    bank = VoiceBank.from_kit(default_kit, None, 44100)
    edge, bow, pedal = (bank.voices[h] for h in ("hihat/edge", "hihat/bow", "hihat/pedal"))
    assert edge.off_by >= 0 and bow.group == pedal.group == edge.off_by
    assert edge.group == -1 and bow.off_by == -1
    for h in ("kick/pedal", "snare/head", "ride/bow", "crash1/edge"):
        assert bank.voices[h].group == bank.voices[h].off_by == -1


def test_hihat_choke_in_a_real_render(default_kit):
    """An open hat rings on; a closed-hat stroke a beat later silences it within ~8 ms."""
    tempo = 120.0
    open_only = song_of([{("hihat/edge", 0): (100, 0)}], tempo)
    choked = song_of([{("hihat/edge", 0): (100, 0), ("hihat/pedal", 8): (100, 0)}], tempo)
    pedal_only = song_of([{("hihat/pedal", 8): (100, 0)}], tempo)
    outs = {}
    for name, song in (("open", open_only), ("choked", choked), ("pedal", pedal_only)):
        bank = VoiceBank.from_kit(default_kit, song, 44100)
        outs[name] = render(bank, Score.from_song(default_kit, song)).audio[:, 0]
    t = round(0.5 * 44100)
    fade = round(0.008 * 44100)
    assert np.array_equal(outs["choked"][:t], outs["open"][:t])
    after = slice(t + fade + 1, t + 20000)
    n = min(len(outs["pedal"]), t + 20000)
    # After the fade only the pedal's own sound is left.
    assert np.allclose(outs["choked"][after][: n - t - fade - 1], outs["pedal"][after][: n - t - fade - 1], atol=1e-7)
    assert np.abs(outs["open"][after]).max() > 0.01


def test_first_step_minus_third_gets_a_pre_roll(impulse_kit):
    song = song_of([{("snare/head", 0): (100, -1), ("kick/pedal", 0): (100, 0)}])
    bank = VoiceBank.from_kit(impulse_kit, song, 44100)
    r = render(bank, Score.from_song(impulse_kit, song))
    ss = strokes(impulse_kit, song)
    assert ss[0].time < 0
    pre = -round(ss[0].time * 44100)
    assert r.song_start == pre
    assert onsets(r.audio[:, 0]) == [0, pre]


def test_looped_block_equals_the_sum_of_shifted_passes(default_kit):
    """At 120 BPM a bar is 88200 samples: K loops of a block are K copies of one pass,
    each shifted by a bar, tails overlapping, sample by sample."""
    notes = {("kick/pedal", 0): (110, 0), ("snare/head", 8): (100, 0), ("snare/head", 27): (60, 1),
             ("hihat/bow", 0): (90, 0), ("hihat/bow", 16): (90, 0), ("tom2/head", 30): (120, -1),
             ("crash1/edge", 24): (100, 0)}
    song = song_of([{("kick/pedal", 0): (100, 0)}, notes], 120.0)
    bank = VoiceBank.from_kit(default_kit, song, 44100)
    score = Score.from_song(default_kit, song)
    one = render(bank, score, block=1, loops=1).audio.astype(np.float64)
    k = 3
    looped = render(bank, score, block=1, loops=k).audio.astype(np.float64)
    period = 88200
    expect = np.zeros((max(len(looped), (k - 1) * period + len(one)), 2))
    for i in range(k):
        expect[i * period:i * period + len(one)] += one
    assert len(looped) == (k - 1) * period + len(one)
    assert np.allclose(looped, expect[: len(looped)], atol=2e-6)
    # Its onsets match the timeline's own looped strokes.
    imp = VoiceBank.from_kit(default_kit, song, 44100)
    ev, start, _ = render_events(imp, score, block=1, loops=k)
    ss = strokes(default_kit, song, block=1, loops=k)
    assert sorted(ev.onset - start) == sorted(round(s.time * 44100) for s in ss)


def test_metronome_and_count_in(impulse_kit):
    tempo = 90.0
    song = song_of([{("kick/pedal", 0): (100, 0), ("kick/pedal", 16): (100, 0)}] * 2, tempo)
    bank = VoiceBank.from_kit(impulse_kit, song, 44100)
    score = Score.from_song(impulse_kit, song)
    beat = 60.0 / tempo
    r = render(bank, score, metronome=True, count_in=True)
    bar = round(4 * beat * 44100)
    assert r.song_start == bar
    clicks_at = [round(j * beat * 44100) for j in range(4)]  # the count-in bar
    clicks_at += [bar + round(j * beat * 44100) for j in range(8)]  # one per beat after
    kicks = [bar + round(s.time * 44100) for s in strokes(impulse_kit, song)]
    starts = [i for i in range(1, len(r.audio)) if r.audio[i, 0] != 0 and r.audio[i - 1, 0] == 0]
    starts = ([0] if r.audio[0, 0] != 0 else []) + starts
    assert set(kicks) <= set(starts) and set(clicks_at) <= set(starts)
    # Accent on each bar's first beat: louder click.
    acc = np.abs(r.audio[bar:bar + 1300, 0]).max()
    plain = np.abs(r.audio[bar + round(beat * 44100) + 50:bar + round(beat * 44100) + 1300, 0]).max()
    assert acc > plain > 0
    # Without the metronome nothing but the kicks.
    r2 = render(bank, score)
    assert onsets(r2.audio[:, 0]) == [round(s.time * 44100) for s in strokes(impulse_kit, song)]


def test_render_covers_the_whole_song_and_the_tails(default_kit):
    song = song_of([{("crash1/edge", 31): (128, 0)}], 150.0)
    bank = VoiceBank.from_kit(default_kit, song, 44100)
    r = render(bank, Score.from_song(default_kit, song))
    last = round(strokes(default_kit, song)[-1].time * 44100)
    crash_len = bank.sounds[bank.layer_for("crash1/edge", 128).sound].frames
    assert len(r.audio) == last + crash_len
    assert math.isclose(r.seconds, (last + crash_len) / 44100)


def test_deterministic_bytes_through_the_cli(tmp_path):
    from drumtutor.cli import main

    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    a, b = tmp_path / "a.wav", tmp_path / "b.wav"
    song = root / "songs" / "shuffle.toml"
    assert main(["render-audio", str(song), "-o", str(a), "--metronome"]) == 0
    assert main(["render-audio", str(song), "-o", str(b), "--metronome"]) == 0
    assert hashlib.sha256(a.read_bytes()).digest() == hashlib.sha256(b.read_bytes()).digest()
    import wave

    with wave.open(str(a)) as w:
        assert (w.getnchannels(), w.getsampwidth(), w.getframerate()) == (2, 2, 44100)


def test_cli_bad_input_is_one_line(tmp_path, capsys):
    from drumtutor.cli import main

    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    song = str(root / "songs" / "rock-beat.toml")
    assert main(["render-audio", song, "-o", str(tmp_path / "x.wav"), "--block", "99"]) == 1
    assert main(["render-audio", song, "-o", str(tmp_path / "x.wav"), "--tempo", "500"]) == 1
    assert main(["render-audio", str(tmp_path / "none.toml"), "-o", str(tmp_path / "x.wav")]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 3 and all(line.startswith("drumtutor: ") for line in err)
    assert not (tmp_path / "x.wav").exists()


def test_mixer_events_and_render_agree(default_kit):
    song = song_of([TRIPLETS], 111.0)
    bank = VoiceBank.from_kit(default_kit, song, 44100)
    ev, start, _ = render_events(bank, Score.from_song(default_kit, song))
    assert start == 0
    assert np.array_equal(Mixer(bank).render(ev), render(bank, Score.from_song(default_kit, song)).audio)


def test_progress_reports_and_changes_nothing(default_kit):
    song = song_of([TRIPLETS] * 3, 90.0)
    bank = VoiceBank.from_kit(default_kit, song, 44100)
    score = Score.from_song(default_kit, song)
    seen: list[tuple[int, int]] = []
    a = render(bank, score, progress=lambda d, t: seen.append((d, t)))
    assert np.array_equal(a.audio, render(bank, score).audio)
    assert seen[-1][0] == seen[-1][1] == len(a.audio) and len(seen) > 3


def test_output_stage_is_linear_below_the_knee_and_never_clips():
    from drumtutor.core.audio.render import KNEE, MASTER_GAIN, to_output

    x = np.linspace(-4, 4, 20001, dtype=np.float32)[:, None].repeat(2, axis=1)
    y = to_output(x)[:, 0].astype(np.float64)
    assert np.abs(y).max() <= 1.0
    assert np.all(np.diff(y) >= 0)  # monotonic: no fold-over
    mid = np.abs(x[:, 0] * MASTER_GAIN) < 1.1
    assert np.all(np.diff(y[mid]) > 0)  # and still rising well past the knee
    lin = np.abs(x[:, 0] * MASTER_GAIN) <= KNEE
    assert np.allclose(y[lin], x[lin, 0] * MASTER_GAIN, atol=1e-7)
    assert np.array_equal(y, -y[::-1])  # symmetric


def test_demo_songs_render_without_errors_or_clipping():
    from drumtutor.core.audio.render import to_output
    from drumtutor.core.song.files import load_song

    root = __import__("pathlib").Path(__file__).resolve().parents[2]
    for path in sorted((root / "songs").glob("*.toml")):
        song, kit = load_song(path)
        bank = VoiceBank.from_kit(kit, song, 44100, spread=0.5)
        assert bank.errors == [], path
        out = to_output(render(bank, Score.from_song(kit, song)).audio)
        assert np.isfinite(out).all() and np.abs(out).max() < 1.0, path
