from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.audio import samples
from drumtutor.core.audio.mixer import VoiceBank
from drumtutor.core.audio.samples import load_sound
from drumtutor.core.base.errors import AudioError
from drumtutor.core.kit.files import load_kit

ROOT = Path(__file__).resolve().parents[2]
SNARE = ROOT / "kits" / "default-sounds" / "snare-head-3.wav"


def ffmpeg() -> str | None:
    try:
        import imageio_ffmpeg

        return imageio_ffmpeg.get_ffmpeg_exe()
    except Exception:  # noqa: BLE001 - any failure means: no encoder, skip
        return None


@pytest.mark.parametrize("suffix,codec,tol", [(".flac", "flac", 1e-4), (".ogg", "libvorbis", 0.1),
                                              (".mp3", "libmp3lame", 0.1)])
def test_flac_ogg_mp3_decode_to_the_mixer_layout(tmp_path, suffix, codec, tol):
    exe = ffmpeg()
    if exe is None:
        pytest.skip("no ffmpeg to encode the test files")
    out = tmp_path / f"snare{suffix}"
    r = subprocess.run([exe, "-hide_banner", "-loglevel", "error", "-y", "-i", str(SNARE),
                        "-c:a", codec, str(out)], check=False, capture_output=True)
    if r.returncode != 0:
        pytest.skip(f"ffmpeg cannot encode {codec}")
    ref = load_sound(SNARE, 44100).data
    snd = load_sound(out, 44100)
    assert snd.data.dtype == np.float32 and snd.data.shape[1] == 2
    assert np.array_equal(snd.data[:, 0], snd.data[:, 1])  # mono on both channels
    # Lossy codecs pad and shift a little: compare energy, not samples.
    n = min(len(ref), len(snd.data))
    assert abs(len(snd.data) - len(ref)) < 0.1 * 44100
    e_ref = float(np.sum(ref[:n, 0] ** 2))
    e = float(np.sum(snd.data[:n, 0] ** 2))
    assert abs(e - e_ref) / e_ref < max(tol, 1e-4) * 3


def test_resampled_to_48k():
    s44 = load_sound(SNARE, 44100)
    s48 = load_sound(SNARE, 48000)
    assert abs(s48.frames - s44.frames * 48000 / 44100) <= 2
    assert 0.8 < np.abs(s48.data).max() / np.abs(s44.data).max() < 1.2


def test_stereo_file_keeps_its_channels(tmp_path):
    from drumtutor.core.audio.wav import wav_bytes

    x = np.zeros((100, 2), np.float32)
    x[0] = (0.5, -0.25)
    p = tmp_path / "st.wav"
    p.write_bytes(wav_bytes(x, 44100))
    d = load_sound(p, 44100).data
    assert d[0, 0] == pytest.approx(0.5, abs=1e-4) and d[0, 1] == pytest.approx(-0.25, abs=1e-4)


def test_cache_by_path_mtime_and_rate(tmp_path):
    p = tmp_path / "a.wav"
    shutil.copy(SNARE, p)
    a = load_sound(p, 44100)
    assert load_sound(p, 44100) is a
    assert load_sound(p, 48000) is not a
    shutil.copy(ROOT / "kits" / "default-sounds" / "hihat-closed-1.wav", p)
    os.utime(p, ns=(a.path.stat().st_mtime_ns + 10**9,) * 2)
    b = load_sound(p, 44100)
    assert b is not a and b.frames != a.frames
    samples.clear_cache()
    assert load_sound(p, 44100) is not b


@pytest.mark.parametrize("content,name,words", [
    (b"RIFF\x10\x00\x00\x00WAVEjunkjunkjunk", "bad.wav", "cannot decode"),
    (b"\x00" * 400, "bad.mp3", "cannot decode"),
    (b"hello", "bad.aiff", "unsupported sound format .aiff"),
])
def test_bad_files_are_clear_errors(tmp_path, content, name, words):
    p = tmp_path / name
    p.write_bytes(content)
    with pytest.raises(AudioError) as exc:
        load_sound(p, 44100, "hitpoint snare/head")
    assert str(exc.value) == f"{p}: hitpoint snare/head: {exc.value.message}"
    assert words in exc.value.message


def test_missing_file_and_bad_rate(tmp_path):
    with pytest.raises(AudioError, match="not found"):
        load_sound(tmp_path / "nope.wav", 44100)
    with pytest.raises(AudioError, match="44100 or 48000"):
        load_sound(SNARE, 22050)


def test_a_corrupt_sound_is_reported_and_the_rest_of_the_kit_loads(tmp_path):
    kit_path = tmp_path / "k.toml"
    shutil.copy(ROOT / "kits" / "default.toml", kit_path)
    shutil.copytree(ROOT / "kits" / "default-sounds", tmp_path / "k-sounds")
    (tmp_path / "k-sounds" / "snare-head-2.wav").write_bytes(b"RIFF garbage, not a wave")
    (tmp_path / "k-sounds" / "crash-1.wav").unlink()
    kit = load_kit(kit_path)
    bank = VoiceBank.from_kit(kit, None, 44100)
    msgs = sorted(str(e) for e in bank.errors)
    assert len(msgs) == 2
    assert "crash-1.wav: hitpoint crash1/edge: sound file not found" in msgs[0]
    assert "snare-head-2.wav: hitpoint snare/head: cannot decode" in msgs[1]
    # The snare keeps its two good levels; a medium stroke plays the nearest one.
    assert len(bank.voices["snare/head"].layers) == 2
    assert bank.sounds[bank.layer_for("snare/head", 70).sound].path.name == "snare-head-1.wav"
    assert all(len(bank.voices[h].layers) == 3 for h in ("kick/pedal", "tom1/head", "ride/bell"))


def test_cli_warns_and_renders_the_rest(tmp_path, capsys):
    from drumtutor.cli import main

    kit_path = tmp_path / "k.toml"
    shutil.copy(ROOT / "kits" / "default.toml", kit_path)
    shutil.copytree(ROOT / "kits" / "default-sounds", tmp_path / "k-sounds")
    (tmp_path / "k-sounds" / "kick-3.wav").write_bytes(b"broken")
    song = (ROOT / "songs" / "rock-beat.toml").read_text().replace(
        'kit = "../kits/default.toml"', 'kit = "k.toml"')
    (tmp_path / "s.toml").write_text(song)
    assert main(["render-audio", str(tmp_path / "s.toml"), "-o", str(tmp_path / "o.wav")]) == 0
    err = capsys.readouterr().err
    assert "kick-3.wav: hitpoint kick/pedal: cannot decode" in err
    assert (tmp_path / "o.wav").stat().st_size > 1000
