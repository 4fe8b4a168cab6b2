"""Audio benchmarks: the mixing kernel's speed (numba, live stream; numpy, files) on a dense
32-voice song, and the whole process of ``drumtutor render-audio`` (time and peak memory,
from ``/usr/bin/time -v`` when present, else ``getrusage``) on the rock demo repeated to
25 s, 3 min and 30 min.

    .venv/bin/python bench/bench_audio.py
"""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

from drumtutor.core.audio.mixer import Mixer, VoiceBank
from drumtutor.core.audio.render import render_events
from drumtutor.core.audio.schedule import Score
from drumtutor.core.kit.files import load_kit
from drumtutor.core.song.files import load_song
from drumtutor.core.song.model import Block, Note, Song


def dense_song(kit, minutes: float = 3.0, tempo: float = 200.0) -> Song:
    """Every hitpoint on every 1/32 step: far more strokes than 32 voices can hold, so the
    mixer runs full all the time and steals on nearly every stroke."""
    hids = [r.id for r in kit.hitpoints()]
    notes = {(h, s): Note(40 + (s * 7 + i * 13) % 88, 0) for i, h in enumerate(hids)
             for s in range(32)}
    bar_s = 32 * 60.0 / tempo / 8
    n = max(1, round(minutes * 60 / bar_s))
    return Song(title="dense", tempo=tempo, blocks=[Block(32, notes=dict(notes)) for _ in range(n)])


def bench_kernel() -> None:
    kit = load_kit(ROOT / "kits" / "default.toml")
    song = dense_song(kit)
    bank = VoiceBank.from_kit(kit, song, 44100)
    ev, _, _ = render_events(bank, Score.from_song(kit, song))
    mixer = Mixer(bank)
    mixer.render(ev, length=1000)  # compile, or load the numba cache
    best = float("inf")
    for _ in range(3):
        t0 = time.perf_counter()
        out = mixer.render(ev)
        best = min(best, time.perf_counter() - t0)
    t0 = time.perf_counter()
    Mixer(bank, engine="numpy").render(ev, block=32768)
    np_s = time.perf_counter() - t0
    audio_s = len(out) / 44100
    # Count how full the voice array was, sampled along the song (block by block).
    mixer.reset()
    full, blocks, e = 0, 0, 0
    buf = np.zeros((4410, 2), np.float32)
    for a in range(0, len(out), 4410):
        buf[:] = 0
        e = mixer.mix_into(buf, a, ev, e)
        full += mixer.state.playing() == 32
        blocks += 1
    print(f"mixing kernel, dense song: {len(ev)} strokes, {audio_s:.1f} s of stereo audio "
          f"in {best * 1000:.1f} ms = {audio_s / best:.0f}x real time "
          f"(32 voices playing in {100 * full / blocks:.0f}% of 100 ms blocks); "
          f"numpy mixer (files): {np_s * 1000:.0f} ms = {audio_s / np_s:.0f}x real time")


def block_costs_ms(bank, engine: str, ev, block: int, seconds: float) -> np.ndarray:
    """Milliseconds each ``block``-frame call of the live mixer took over ``seconds``."""
    m = Mixer(bank, engine=engine)
    if engine == "numba":
        m.warm()
    buf = np.zeros((block, 2), np.float32)
    e, costs = 0, []
    for a in range(0, int(44100 * seconds), block):
        buf[:] = 0
        t0 = time.perf_counter()
        e = m.mix_into(buf, a, ev, e)
        costs.append(time.perf_counter() - t0)
    return np.array(costs) * 1000


def bench_live_block(buffer_ms: float = 30.0, seconds: float = 20.0) -> None:
    """Each engine's cost per block of the live stream (the device's 30 ms buffer), on the
    dense 32-voice song, against the block's duration: the numpy mixer must keep up
    while the compiled kernel loads in the background (docs/decisions/0013)."""
    kit = load_kit(ROOT / "kits" / "default.toml")
    song = dense_song(kit, minutes=0.5)
    bank = VoiceBank.from_kit(kit, song, 44100)
    ev, _, _ = render_events(bank, Score.from_song(kit, song))
    block = int(44100 * buffer_ms / 1000)
    for engine in ("numpy", "numba"):
        c = block_costs_ms(bank, engine, ev, block, seconds)
        print(f"live stream, {engine} engine, {block}-frame blocks ({buffer_ms:g} ms), dense "
              f"song: median {np.median(c):.2f} ms, 99th percentile {np.percentile(c, 99):.2f} "
              f"ms, worst {c.max():.2f} ms (load average {os.getloadavg()[0]:.1f})")


def bench_live_contended(buffer_ms: float = 30.0, seconds: float = 10.0) -> None:
    """The same blocks while another thread runs pure Python without a pause (as Textual
    laying out and painting): each engine's block, called as the audio callback calls it,
    waits for the GIL. numpy's mixer makes hundreds of calls a block and waits at each;
    a compiled kernel (numba's, or the one built ahead of time: drumtutor/core/compiled/aot.py) is one
    call. A block that takes longer than its duration is a gap in the sound."""
    import threading

    from drumtutor.core.compiled import aot

    kit = load_kit(ROOT / "kits" / "default.toml")
    song = dense_song(kit, minutes=0.5)
    bank = VoiceBank.from_kit(kit, song, 44100)
    ev, _, _ = render_events(bank, Score.from_song(kit, song))
    block = int(44100 * buffer_ms / 1000)
    engines = ["numpy", "numba"] + (["ahead of time"] if aot.kernel("mix_block") is not None else [])
    stop = threading.Event()

    def busy() -> None:
        x = 0
        while not stop.is_set():
            for i in range(1000):
                x += i * i

    t = threading.Thread(target=busy, daemon=True)
    t.start()
    try:
        for engine in engines:
            c = block_costs_ms(bank, "auto" if engine == "ahead of time" else engine, ev,
                               block, seconds)
            print(f"live stream against a busy Python thread, {engine}: median "
                  f"{np.median(c):.2f} ms, 99th percentile {np.percentile(c, 99):.2f} ms, "
                  f"worst {c.max():.2f} ms; {int((c > buffer_ms).sum())} of {len(c)} blocks "
                  f"over their {buffer_ms:g} ms (load average {os.getloadavg()[0]:.1f})")
    finally:
        stop.set()
        t.join()


def long_demo(folder: Path, target_s: float = 180.0) -> Path:
    """The rock demo, its blocks repeated to about ``target_s`` seconds."""
    src = (ROOT / "songs" / "rock-beat.toml").read_text()
    head, sep, rest = src.partition("[[blocks]]")
    song, _ = load_song(ROOT / "songs" / "rock-beat.toml")
    reps = max(1, round(target_s / song.duration()))
    text = head.replace('kit = "../kits/default.toml"',
                        f'kit = "{(ROOT / "kits" / "default.toml").as_posix()}"')
    text += (sep + rest.rstrip() + "\n\n") * reps
    path = folder / f"rock-{target_s:.0f}s.toml"
    path.write_text(text)
    return path


def timed_run(cmd: list[str], env: dict) -> tuple[float, float]:
    """(wall seconds, peak RSS MiB) of one whole process."""
    gnu_time = Path("/usr/bin/time")
    if gnu_time.exists():
        t0 = time.perf_counter()
        r = subprocess.run([str(gnu_time), "-v", *cmd], check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.PIPE, text=True, env=env, cwd=ROOT)
        wall = time.perf_counter() - t0
        kib = next(int(line.split(":")[1]) for line in r.stderr.splitlines()
                   if "Maximum resident set size" in line)
        return wall, kib / 1024
    import resource

    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, env=env, cwd=ROOT)
    wall = time.perf_counter() - t0
    return wall, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024


def bench_cli() -> None:
    exe = ROOT / ".venv" / "bin" / "drumtutor"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "drumtutor.cli"]
    env = dict(os.environ, DRUMTUTOR_AUDIO="null")
    with tempfile.TemporaryDirectory() as tmp:
        for target in (25.0, 180.0, 1800.0):
            song_path = long_demo(Path(tmp), target)
            song, _ = load_song(song_path)
            out = Path(tmp) / "out.wav"
            runs = [timed_run([*cmd, "render-audio", str(song_path), "-o", str(out)], env)
                    for _ in range(3 if target < 1000 else 1)]
            wall = sorted(w for w, _ in runs)
            peak = max(m for _, m in runs)
            print(f"drumtutor render-audio (whole process), rock demo repeated to "
                  f"{song.duration():.0f} s: best {wall[0]:.2f} s, median "
                  f"{wall[len(wall) // 2]:.2f} s = {song.duration() / wall[0]:.0f}x real time, "
                  f"peak RSS {peak:.0f} MiB ({out.stat().st_size / 1e6:.1f} MB WAV)")
            out.unlink()


if __name__ == "__main__":
    bench_kernel()
    bench_live_block()
    bench_live_contended()
    bench_cli()
