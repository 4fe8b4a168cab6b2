"""snapshot and render-video from the command line, on the real default kit and songs."""
from __future__ import annotations

import subprocess
import wave
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from drumtutor.cli import main

ROOT = Path(__file__).resolve().parents[2]
SONG = ROOT / "songs" / "rock-beat.toml"


def test_snapshot_kit_writes_png_of_the_size(tmp_path, kit_path, gl_ctx):
    out = tmp_path / "kit.png"
    assert main(["snapshot", str(kit_path), "-o", str(out), "--size", "200x120",
                 "--camera", "front", "--markers", "--msaa", "0"]) == 0
    im = Image.open(out)
    assert im.size == (200, 120) and im.mode == "RGB"
    assert np.asarray(im).std() > 10


def test_snapshot_song_at_a_time(tmp_path, gl_ctx):
    out = tmp_path / "song.png"
    assert main(["snapshot", str(SONG), "-o", str(out), "--at", "1.5", "--size", "160x90"]) == 0
    assert Image.open(out).size == (160, 90)


def test_snapshot_orbit_and_zoom_change_the_picture(tmp_path, kit_path, gl_ctx):
    base, turned = tmp_path / "a.png", tmp_path / "b.png"
    common = ["--size", "120x68", "--no-drummer", "--msaa", "0", "--camera", "front"]
    assert main(["snapshot", str(kit_path), "-o", str(base), *common]) == 0
    assert main(["snapshot", str(kit_path), "-o", str(turned), *common, "--orbit=-40,10",
                 "--zoom", "1.3"]) == 0
    a = np.asarray(Image.open(base)).astype(int)
    b = np.asarray(Image.open(turned)).astype(int)
    assert np.abs(a - b).mean() > 8


@pytest.mark.parametrize("args, words", [
    (["--size", "big"], "640x360"),
    (["--orbit", "left"], "degrees"),
    (["--zoom", "0"], "positive"),
    (["--at", "-1"], ">= 0"),
    (["--select", "gong"], "gong"),
])
def test_snapshot_bad_input_is_one_line(tmp_path, kit_path, capsys, args, words):
    rc = main(["snapshot", str(kit_path), "-o", str(tmp_path / "x.png"), *args])
    err = capsys.readouterr().err
    assert rc == 1 and words in err and len(err.strip().splitlines()) == 1


def test_snapshot_missing_file(tmp_path, capsys):
    assert main(["snapshot", str(tmp_path / "none.toml"), "-o", str(tmp_path / "x.png")]) == 1
    assert "no such file" in capsys.readouterr().err


def test_snapshot_without_gl_says_what_to_install(tmp_path, kit_path, capsys, monkeypatch):
    from drumtutor.core.render import context

    def no_gl():
        raise OSError("libEGL.so.1: cannot open shared object file")

    monkeypatch.setattr(context, "create_gl_context", no_gl)
    assert main(["snapshot", str(kit_path), "-o", str(tmp_path / "x.png")]) == 1
    assert "apt-get install libegl1" in capsys.readouterr().err


def test_render_video_gif(tmp_path, gl_ctx):
    out = tmp_path / "clip.gif"
    assert main(["render-video", str(SONG), "-o", str(out), "--size", "96x54", "--fps", "15",
                 "--seconds", "0.4"]) == 0
    im = Image.open(out)
    assert im.size == (96, 54)
    # Pillow merges identical frames (a still pose) and adds their durations: either
    # way the clip lasts 6 frames at 15 fps, to the GIF's centisecond.
    total = 0
    for k in range(im.n_frames):
        im.seek(k)
        total += im.info["duration"]
    assert abs(total - 6 * 1000 / 15) <= 10


def test_video_frames_follow_the_pose_source(tmp_path, gl_ctx, kit):
    from drumtutor.core.motion.pose import ScenePose
    from drumtutor.core.render.meshes import translate
    from drumtutor.core.render.video import render_video
    from drumtutor.core.render.view import KitView

    v = KitView(96, 54, ctx=gl_ctx)
    v.set_kit(kit)

    def pose_at(t):  # the crash rises 10 cm per frame
        return ScenePose(t, show_drummer=False,
                         part_transforms={"crash1": translate((0, t * 1.5, 0))})

    out = tmp_path / "moving.gif"
    res = render_video(out, v, v.preset("front"), pose_at, 0.4, 15)
    v.release()
    assert res.frames == 6 and Image.open(out).n_frames == 6


def test_render_video_mp4_with_audio(tmp_path, gl_ctx):
    import imageio_ffmpeg

    out = tmp_path / "clip.mp4"
    assert main(["render-video", str(SONG), "-o", str(out), "--size", "128x72",
                 "--fps", "15"]) == 0
    ffmpeg = imageio_ffmpeg.get_ffmpeg_exe()
    probe = subprocess.run([ffmpeg, "-hide_banner", "-i", str(out)], check=False,
                           capture_output=True, text=True).stderr
    assert "Video: h264" in probe and "yuv420p" in probe and "128x72" in probe
    assert "Audio: aac" in probe
    # The audio track decodes to sound, not silence.
    wav = tmp_path / "a.wav"
    subprocess.run([ffmpeg, "-v", "error", "-i", str(out), "-vn", str(wav)], check=True)
    with wave.open(str(wav)) as w:
        rate = w.getframerate()
        data = np.frombuffer(w.readframes(w.getnframes()), np.int16)
    assert np.abs(data).max() > 1000
    # The song's first strokes are at t = 0: the sound starts with the first frame (the
    # encoder's priming delay is compensated), not a frame or more later.
    first = np.argmax(np.abs(data) > 1000) / 2 / rate   # stereo: 2 samples per frame
    assert first < 1 / 30


def test_render_video_seconds_cuts_picture_and_sound(tmp_path, gl_ctx):
    import imageio_ffmpeg

    out = tmp_path / "cut.mp4"
    assert main(["render-video", str(SONG), "-o", str(out), "--size", "64x36",
                 "--fps", "15", "--seconds", "1"]) == 0
    probe = subprocess.run([imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-i", str(out)],
                           check=False, capture_output=True, text=True).stderr
    assert "Audio: aac" in probe
    duration = probe.split("Duration: ")[1].split(",")[0]
    _h, m, sec = duration.split(":")
    assert abs(float(sec) + 60 * int(m) - 1.0) < 0.15


def test_render_video_rejects_fast_gif(tmp_path, capsys):
    assert main(["render-video", str(SONG), "-o", str(tmp_path / "x.gif"), "--fps", "60"]) == 1
    assert "50 fps" in capsys.readouterr().err


def test_render_video_rejects_odd_mp4_size(tmp_path, capsys):
    assert main(["render-video", str(SONG), "-o", str(tmp_path / "x.mp4"),
                 "--size", "101x57"]) == 1
    assert "even" in capsys.readouterr().err
