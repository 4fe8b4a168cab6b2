"""Animations: frames of ``pose_at(t)`` encoded as H.264 MP4 (the ffmpeg binary that the
imageio-ffmpeg wheel ships) with the song's audio, or as a GIF (Pillow).

Frame k shows time k / fps and the audio's first sample is time 0, so a stroke's sound
starts on the frame that shows its impact.
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from drumtutor.core.base import limits
from drumtutor.core.base.atomic import write_error
from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.motion.pose import PoseSource
from drumtutor.core.render.camera import Camera
from drumtutor.core.render.view import KitView

Progress = Callable[[int, int], None]


@dataclass
class VideoResult:
    path: Path
    frames: int
    seconds: float       # length of the animation
    wall_s: float        # time it took
    audio: bool

    @property
    def speed(self) -> float:
        """Times real time (2.0: a 10 s song took 5 s)."""
        return self.seconds / self.wall_s if self.wall_s > 0 else math.inf


def frames(view: KitView, camera: Camera, pose_at: PoseSource, fps: float,
           count: int) -> Iterator[np.ndarray]:
    for k in range(count):
        yield view.render(camera, pose_at(k / fps))


def ffmpeg_exe() -> str:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise DrumtutorError("MP4 needs the imageio-ffmpeg package (pip install imageio-ffmpeg)"
                             ) from None
    return imageio_ffmpeg.get_ffmpeg_exe()


def encode_mp4(out: Path, frame_iter: Iterator[np.ndarray], width: int, height: int,
               fps: float, count: int, audio_wav: Path | None = None,
               progress: Progress | None = None) -> None:
    """Pipe raw RGB frames to ffmpeg: H.264, yuv420p (plays everywhere), AAC audio."""
    if width % 2 or height % 2:
        raise DrumtutorError(f"H.264 needs an even frame size, got {width}x{height}")
    tmp = out.with_name(f".{out.stem}.{os.getpid()}.tmp{out.suffix}")
    cmd = [ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y",
           "-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}",
           "-framerate", f"{fps:g}", "-i", "-"]
    if audio_wav is not None:
        cmd += ["-i", str(audio_wav)]
    cmd += ["-map", "0:v"] + (["-map", "1:a"] if audio_wav is not None else [])
    cmd += ["-c:v", "libx264", "-preset", "veryfast", "-crf", "20", "-pix_fmt", "yuv420p",
            "-movflags", "+faststart"]
    if audio_wav is not None:
        # -shortest: a clip cut with --seconds cuts its sound too.
        cmd += ["-c:a", "aac", "-b:a", "160k", "-shortest"]
    cmd += [str(tmp)]
    proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE)
    assert proc.stdin is not None
    try:
        for k, frame in enumerate(frame_iter):
            proc.stdin.write(frame.tobytes())
            if progress:
                progress(k + 1, count)
        proc.stdin.close()
        err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
        rc = proc.wait()
    except BrokenPipeError:
        err = proc.stderr.read().decode(errors="replace") if proc.stderr else ""
        rc = proc.wait()
    except BaseException:
        proc.kill()
        proc.wait()
        tmp.unlink(missing_ok=True)
        raise
    if rc != 0:
        tmp.unlink(missing_ok=True)
        line = err.strip().splitlines()[-1] if err.strip() else f"exit status {rc}"
        raise DrumtutorError(f"ffmpeg failed: {line}", str(out))
    os.replace(tmp, out)


def encode_gif(out: Path, frame_iter: Iterator[np.ndarray], fps: float, count: int,
               progress: Progress | None = None) -> None:
    from PIL import Image

    images = []
    for k, frame in enumerate(frame_iter):
        # Quantise as we go: a palette image is a third of the RGB one in memory.
        images.append(Image.fromarray(frame).quantize(colors=128, method=Image.Quantize.MEDIANCUT))
        if progress:
            progress(k + 1, count)
    if not images:
        raise DrumtutorError("nothing to write: the animation has no frames", str(out))
    tmp = out.with_name(f".{out.stem}.{os.getpid()}.tmp{out.suffix}")
    # GIF delays are whole centiseconds: spread the rounding so frame k still starts at
    # k / fps (15 fps alternates 60 and 70 ms instead of drifting at 60).
    ends = [round((k + 1) * 100.0 / fps) for k in range(len(images))]
    durations = [10 * (e - b) for b, e in zip([0, *ends[:-1]], ends, strict=True)]
    try:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=durations, loop=0, disposal=1)
        os.replace(tmp, out)
    except BaseException as exc:
        tmp.unlink(missing_ok=True)  # a full disk leaves no partial file behind
        if isinstance(exc, OSError):
            raise write_error(exc, out) from None
        raise


def song_audio(kit, song, wav_path: Path) -> float | None:
    """Render the song's audio to ``wav_path`` starting at song time 0; its length in
    seconds, or None when the audio package cannot render."""
    try:
        from drumtutor.core.audio.mixer import VoiceBank
        from drumtutor.core.audio.render import Rendered, render, write_wav
        from drumtutor.core.audio.schedule import Score
    except ImportError:
        return None
    bank = VoiceBank.from_kit(kit, song)
    rendered = render(bank, Score.from_song(kit, song))
    # Anything before song time 0 (a -1/3 offset on the first step) is cut so the
    # audio's first sample is the video's first frame.
    trimmed = Rendered(rendered.audio[rendered.song_start:], rendered.rate, 0)
    write_wav(wav_path, trimmed)
    return trimmed.seconds


def progress_bar(label: str = "render") -> Progress | None:
    """A one-line progress bar on stderr, only when stderr is a terminal."""
    if not sys.stderr.isatty():
        return None
    start = time.monotonic()

    def show(done: int, total: int) -> None:
        frac = done / total if total else 1.0
        bar = "#" * int(30 * frac)
        el = time.monotonic() - start
        eta = el / frac - el if frac > 0 else 0.0
        sys.stderr.write(f"\r{label} [{bar:<30}] {done}/{total} frames, {eta:4.0f} s left ")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()

    return show


def render_video(out: Path, view: KitView, camera: Camera, pose_at: PoseSource,
                 seconds: float, fps: float, kit=None, song=None,
                 progress: Progress | None = None, to_audio_end: bool = True) -> VideoResult:
    """Write ``seconds`` of animation to ``out`` (.mp4 with the song's audio when ``song``
    is given, or .gif). ``to_audio_end`` lengthens the clip to the end of the sound (the
    last cymbal's ring); otherwise it is cut at ``seconds``, sound too."""
    t0 = time.perf_counter()
    width, height = view.size
    suffix = out.suffix.lower()
    has_audio = False
    limits.check_seconds(seconds, limits.MAX_VIDEO_SECONDS, "the video", str(out))
    if suffix == ".gif":
        count = max(1, math.ceil(seconds * fps))
        # A GIF is assembled in memory (one byte a pixel a frame): refuse before rendering.
        if count * width * height > limits.MAX_GIF_PIXELS:
            raise limits.LimitError(
                f"a {seconds:g} s GIF of {width}x{height} at {fps:g} fps needs "
                f"{count * width * height / limits.MiB:.0f} MiB (at most "
                f"{limits.MAX_GIF_PIXELS / limits.MiB:.0f} MiB): make it shorter or smaller, "
                "or write .mp4", str(out))
        encode_gif(out, frames(view, camera, pose_at, fps, count), fps, count, progress)
    elif suffix == ".mp4":
        with tempfile.TemporaryDirectory(prefix="drumtutor-video-") as tmpdir:
            wav = Path(tmpdir) / "audio.wav"
            audio_s = song_audio(kit, song, wav) if song is not None else None
            has_audio = audio_s is not None
            if has_audio and to_audio_end:
                seconds = max(seconds, audio_s)
            count = max(1, math.ceil(seconds * fps))
            encode_mp4(out, frames(view, camera, pose_at, fps, count), width, height, fps,
                       count, wav if has_audio else None, progress)
    else:
        raise DrumtutorError("the video is written as .mp4 or .gif", str(out))
    return VideoResult(out, count, count / fps, time.perf_counter() - t0, has_audio)
