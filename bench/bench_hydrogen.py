"""Side by side with Hydrogen: ``GM_kit_demo1.h2song`` on GMRockKit rendered by Hydrogen's
``h2cli -d null`` and by ``drumtutor render-audio`` on the imported song and kit.

* onsets: both render the song on a copy of GMRockKit whose every sample is one impulse
  (in a private HOME's ~/.hydrogen), so each note's first sample is exact in both WAVs;
  every onset of ours is compared with Hydrogen's nearest;
* whole-process time and peak memory (``/usr/bin/time -v``) of each on the real kit, the
  song's pattern sequence repeated to ~25 s, ~3 min and ~30 min.

The song is rendered as written: its humanize settings (random timing and velocity) are
set to 0 in the copy both programs read. Needs ``h2cli`` (Debian: hydrogen) and
``hydrogen-data``; prints what it measured, asserts nothing.

    .venv/bin/python bench/bench_hydrogen.py [--quick]   (--quick: 25 s and 3 min only)
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import wave
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
H2_DATA = Path("/usr/share/hydrogen/data")
DEMO = H2_DATA / "demo_songs" / "GM_kit_demo1.h2song"
ROCK = H2_DATA / "drumkits" / "GMRockKit"
IMPULSE_KIT = "DTImpulse"


def available() -> str | None:
    """Why the comparison cannot run here, or None."""
    if shutil.which("h2cli") is None:
        return "h2cli is not installed (Debian package hydrogen)"
    if not DEMO.is_file() or not (ROCK / "drumkit.xml").is_file():
        return "hydrogen-data (GM_kit_demo1.h2song, GMRockKit) is not installed"
    return None


def straight(text: str, kit: str | None = None, repeat: int = 1) -> str:
    """The song as written (humanize 0), on ``kit``, its sequence repeated."""
    text = re.sub(r"<humanize_time>[^<]*<", "<humanize_time>0<", text)
    text = re.sub(r"<humanize_velocity>[^<]*<", "<humanize_velocity>0<", text)
    if kit:
        text = text.replace("<drumkit>GMRockKit</drumkit>", f"<drumkit>{kit}</drumkit>")
    a = text.index("<patternSequence>") + len("<patternSequence>")
    b = text.index("</patternSequence>")
    return text[:a] + text[a:b] * repeat + text[b:]


def impulse_kit(home: Path) -> Path:
    """GMRockKit with every sample replaced by one impulse (then silence)."""
    dst = home / ".hydrogen" / "data" / "drumkits" / IMPULSE_KIT
    dst.mkdir(parents=True, exist_ok=True)
    xml = (ROCK / "drumkit.xml").read_text()
    xml = xml.replace("<name>GMRockKit</name>", f"<name>{IMPULSE_KIT}</name>", 1)
    (dst / "drumkit.xml").write_text(xml)
    frames = np.zeros(64, "<i2")
    frames[0] = 16000
    for name in set(re.findall(r"<filename>([^<]+)</filename>", xml)):
        with wave.open(str(dst / name), "wb") as w:
            w.setnchannels(1)
            w.setsampwidth(2)
            w.setframerate(44100)
            w.writeframes(frames.tobytes())
    return dst


def run_timed(cmd: list[str], env: dict, cwd: Path) -> tuple[float, float, float]:
    """(wall s, user+sys CPU s, peak RSS MiB) of one process."""
    t0 = time.perf_counter()
    r = subprocess.run(["/usr/bin/time", "-v", *cmd], env=env, cwd=cwd, capture_output=True,
                       text=True, check=False)
    wall = time.perf_counter() - t0
    if r.returncode != 0:
        raise RuntimeError(f"{cmd[0]} failed ({r.returncode}): {r.stderr[-600:]}")

    def field(name: str) -> float:
        return float(next(line.split(":")[-1] for line in r.stderr.splitlines()
                          if name in line))
    cpu = field("User time (seconds)") + field("System time (seconds)")
    return wall, cpu, field("Maximum resident set size") / 1024


def drumtutor(args: list[str], env: dict, cwd: Path, timed: bool = False):
    exe = ROOT / ".venv" / "bin" / "drumtutor"
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "drumtutor.cli"]
    if timed:
        return run_timed([*cmd, *args], env, cwd)
    subprocess.run([*cmd, *args], env=env, cwd=cwd, check=True, capture_output=True)
    return None


def onsets(path: Path) -> np.ndarray:
    """Samples where a sound starts: a non-zero sample after a silent one (either channel)."""
    with wave.open(str(path)) as w:
        x = np.frombuffer(w.readframes(w.getnframes()), "<i2").reshape(-1, w.getnchannels())
    loud = np.any(x != 0, axis=1)
    return np.flatnonzero(loud & ~np.concatenate([[False], loud[:-1]]))


def compare_onsets(work: Path) -> dict:
    """Render the impulse song with both; every onset of ours against Hydrogen's nearest."""
    home = work / "home"
    impulse_kit(home)
    env = dict(os.environ, HOME=str(home), DRUMTUTOR_AUDIO="null")
    song = work / "impulse.h2song"
    song.write_text(straight(DEMO.read_text(), IMPULSE_KIT))
    subprocess.run(["h2cli", "-d", "null", "-s", str(song), "-o", str(work / "h2.wav")],
                   env=env, cwd=work, check=True, capture_output=True)
    drumtutor(["import", str(song), "-o", str(work / "impulse.toml")], env, work)
    drumtutor(["render-audio", str(work / "impulse.toml"), "-o", str(work / "ours.wav")], env,
              work)
    h2, ours = onsets(work / "h2.wav"), onsets(work / "ours.wav")
    near = np.array([int(np.min(np.abs(h2 - o))) for o in ours]) if len(h2) else np.array([])
    return {"h2": len(h2), "ours": len(ours), "worst_samples": int(near.max()) if len(near)
            else -1, "exact": int(np.sum(near == 0)), "within_1ms": int(np.sum(near <= 44)),
            "h2_unmatched": int(sum(1 for t in h2 if np.min(np.abs(ours - t)) > 44))}


def side_by_side(work: Path, repeats: list[int]) -> list[dict]:
    """Whole-process time and peak memory of both on the real GMRockKit."""
    env = dict(os.environ, DRUMTUTOR_AUDIO="null")
    rows = []
    for rep in repeats:
        song = work / f"demo1-x{rep}.h2song"
        song.write_text(straight(DEMO.read_text(), None, rep))
        ours_song = work / f"demo1-x{rep}.toml"
        drumtutor(["import", str(song), "-o", str(ours_song)], env, work)
        h2_wall, h2_cpu, h2_mem = run_timed(["h2cli", "-d", "null", "-s", str(song), "-o",
                                             str(work / "h2.wav")], env, work)
        o_wall, o_cpu, o_mem = drumtutor(["render-audio", str(ours_song), "-o",
                                          str(work / "ours.wav")], env, work, timed=True)
        with wave.open(str(work / "ours.wav")) as w:
            secs = w.getnframes() / w.getframerate()
        rows.append({"repeat": rep, "seconds": secs, "h2_wall": h2_wall, "h2_cpu": h2_cpu,
                     "h2_mem": h2_mem, "ours_wall": o_wall, "ours_cpu": o_cpu,
                     "ours_mem": o_mem})
        for f in ("h2.wav", "ours.wav"):
            (work / f).unlink(missing_ok=True)
    return rows


def main() -> int:
    why = available()
    if why:
        print(f"skipped: {why}")
        return 0
    quick = "--quick" in sys.argv
    with tempfile.TemporaryDirectory(prefix="dt-h2-") as tmp:
        work = Path(tmp)
        c = compare_onsets(work)
        print(f"onsets, GM_kit_demo1 (impulse copy of GMRockKit): h2cli {c['h2']}, ours "
              f"{c['ours']}; ours within 1 ms of h2cli's: {c['within_1ms']}/{c['ours']} "
              f"(exact to the sample: {c['exact']}), worst {c['worst_samples']} samples; "
              f"h2cli onsets we do not play (notes the import reports): {c['h2_unmatched']}")
        reps = [1, 8] if quick else [1, 8, 78]
        for r in side_by_side(work, reps):
            print(f"{r['seconds']:7.1f} s of audio: h2cli {r['h2_wall']:6.2f} s "
                  f"(CPU {r['h2_cpu']:.2f} s) {r['h2_mem']:4.0f} MiB | drumtutor render-audio "
                  f"{r['ours_wall']:5.2f} s (CPU {r['ours_cpu']:.2f} s) {r['ours_mem']:4.0f} MiB"
                  f" | time ratio {r['ours_wall'] / r['h2_wall']:.3f}, CPU ratio "
                  f"{r['ours_cpu'] / max(r['h2_cpu'], 1e-9):.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
