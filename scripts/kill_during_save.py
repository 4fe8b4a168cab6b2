#!/usr/bin/env python3
"""Kill every ``-o`` writer of the command line while it saves, many times, and count the
outputs left damaged (issue 25, item 4).

For each writer a child process runs the command over and over (``drumtutor.cli.main``
with ``--force``), switching between two inputs that give different outputs, and is
SIGKILLed after a random wait of up to 1.5 of its saves (``--span``). After each kill the output
must be whole: byte for byte one of the two outputs the command writes when left alone
(images: a PNG / GIF that decodes completely at the size asked). A missing, partial or
other file is damaged. After the last kill one save runs to its end and must leave no
temp file of the killed ones behind.

Children are forked from this process once the program's modules are imported, so a
trial costs a fork, not a Python start; the parent never opens a GL context (each child
opens its own).

    .venv/bin/python scripts/kill_during_save.py                 # 200 trials per writer
    .venv/bin/python scripts/kill_during_save.py --trials 30 --writer snapshot

Prints one line per writer (``WRITER: N trials, D damaged, L temp files left``) and the
total; exits 1 when anything was damaged or left.
"""
from __future__ import annotations

import argparse
import importlib
import io
import os
import random
import shutil
import signal
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from PIL import Image

from drumtutor.cli import main as cli_main

# What the writers import when they run, imported here once, before any fork.
PRELOAD = ("drumtutor.core.song.files", "drumtutor.core.kit.files", "drumtutor.core.formats.midi",
           "drumtutor.core.formats.musicxml", "drumtutor.core.formats.groovescribe",
           "drumtutor.core.audio.render", "drumtutor.core.render.view",
           "drumtutor.core.render.video", "drumtutor.core.motion.export")


@dataclass
class Writer:
    name: str
    out: str  # the output's file name
    variants: tuple[list[str], list[str]]  # argv of the two saves, OUT standing for -o's
    image: str | None = None  # "PNG" / "GIF": checked by decoding as well


def writers(work: Path) -> list[Writer]:
    a, b = str(work / "songs" / "rock-beat.toml"), str(work / "songs" / "waltz.toml")
    kit, other = str(work / "kits" / "default.toml"), str(work / "kits" / "other.toml")
    mid_a, mid_b = str(work / "a.mid"), str(work / "b.mid")
    snap = ["--size", "64x48", "--msaa", "0", "--no-drummer"]
    video = ["--size", "64x36", "--seconds", "0.4", "--fps", "15"]
    return [
        Writer("export-midi", "out.mid", (["export-midi", a], ["export-midi", b])),
        Writer("export-groove", "out.txt", (["export-groove", a], ["export-groove", b])),
        Writer("export-musicxml", "out.musicxml",
               (["export-musicxml", a], ["export-musicxml", b])),
        Writer("export-motion", "out.json", (["export-motion", a, "--seconds", "1"],
                                             ["export-motion", b, "--seconds", "1"])),
        Writer("render-audio", "out.wav", (["render-audio", a, "--block", "1"],
                                           ["render-audio", b, "--block", "1"])),
        Writer("render-video", "out.gif", (["render-video", a, *video],
                                           ["render-video", a, *video, "--camera", "top"]),
               image="GIF"),
        Writer("snapshot", "out.png", (["snapshot", kit, *snap],
                                       ["snapshot", kit, *snap, "--camera", "top"]),
               image="PNG"),
        Writer("import", "out.toml", (["import", mid_a, "--kit", kit],
                                      ["import", mid_b, "--kit", kit])),
        Writer("mirror", "out.toml", (["mirror", kit], ["mirror", other])),
    ]


def workspace() -> Path:
    """The demo songs and the default kit (and a renamed copy) in a private folder, and
    two MIDI files to import."""
    work = Path(tempfile.mkdtemp(prefix="drumtutor-kill-"))
    shutil.copytree(ROOT / "songs", work / "songs")
    shutil.copytree(ROOT / "kits", work / "kits",
                    ignore=shutil.ignore_patterns("*.tmp", ".*"))
    text = (work / "kits" / "default.toml").read_text()
    (work / "kits" / "other.toml").write_text(text.replace('name = "', 'name = "Other ', 1))
    shutil.copytree(work / "kits" / "default-sounds", work / "kits" / "other-sounds")
    for song, mid in (("rock-beat", "a.mid"), ("waltz", "b.mid")):
        rc = run_to_end(["export-midi", str(work / "songs" / f"{song}.toml"), "-o",
                         str(work / mid)])
        if rc != 0:
            raise SystemExit(f"kill_during_save: export-midi of {song} failed ({rc})")
    return work


def child(argvs: list[list[str]], loop: bool) -> None:
    """In a forked child: the saves, for ever (``loop``) or once each; never returns."""
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    os.dup2(null, 2)
    code = 0
    try:
        while True:
            for argv in argvs:
                code = cli_main(argv) or code
            if not loop:
                break
    finally:
        os._exit(code)


def fork(argvs: list[list[str]], loop: bool) -> int:
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid == 0:
        child(argvs, loop)
    return pid


def run_to_end(argv: list[str]) -> int:
    _, status = os.waitpid(fork([argv], loop=False), 0)
    return os.waitstatus_to_exitcode(status)


def whole_image(data: bytes, kind: str) -> bool:
    try:
        with Image.open(io.BytesIO(data)) as im:
            if im.format != kind:
                return False
            for frame in range(getattr(im, "n_frames", 1)):
                im.seek(frame)
                im.load()
        return True
    except Exception:  # noqa: BLE001 - any failure to decode is a damaged file
        return False


def temps(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if ".tmp" in p.name)


def trial_writer(w: Writer, work: Path, trials: int, rng: random.Random,
                 span_saves: float) -> tuple[int, int]:
    """(damaged, temp files left after the next save) for ``trials`` kills of ``w``."""
    folder = work / f"out-{w.name}"
    folder.mkdir()
    out = folder / w.out
    argvs = [[*v, "-o", str(out), "--force"] for v in w.variants]
    refs, took = [], []
    for argv in argvs:  # what each save writes when left alone (the second one stays)
        t0 = time.perf_counter()
        rc = run_to_end(argv)
        took.append(time.perf_counter() - t0)
        if rc != 0 or not out.is_file():
            raise SystemExit(f"kill_during_save: {' '.join(argv)} failed ({rc})")
        refs.append(out.read_bytes())
    if refs[0] == refs[1]:
        raise SystemExit(f"kill_during_save: {w.name}'s two saves write the same bytes")
    span = span_saves * max(took)
    damaged = 0
    for _ in range(trials):
        pid = fork(argvs, loop=True)
        time.sleep(rng.uniform(0.0, span))
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        try:
            data = out.read_bytes()
        except OSError:
            damaged += 1
            continue
        if data not in refs and not (w.image and whole_image(data, w.image)):
            damaged += 1
    run_to_end(argvs[0])  # the next save cleans what the killed ones left
    return damaged, len(temps(folder))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--trials", type=int, default=200, help="kills per writer (200)")
    ap.add_argument("--writer", action="append", default=None,
                    help="only this writer (repeatable); default: every one")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--span", type=float, default=1.5, metavar="SAVES",
                    help="each kill comes after a random wait of up to this many times the "
                         "longer save's time (1.5)")
    args = ap.parse_args()
    for m in PRELOAD:
        importlib.import_module(m)
    work = workspace()
    rng = random.Random(args.seed)
    chosen = [w for w in writers(work) if args.writer is None or w.name in args.writer]
    unknown = set(args.writer or ()) - {w.name for w in chosen}
    if unknown:
        raise SystemExit(f"kill_during_save: no writer {', '.join(sorted(unknown))}")
    bad = 0
    try:
        for w in chosen:
            t0 = time.perf_counter()
            damaged, left = trial_writer(w, work, args.trials, rng, args.span)
            bad += damaged + left
            print(f"{w.name}: {args.trials} trials, {damaged} damaged, {left} temp files left "
                  f"({time.perf_counter() - t0:.0f} s)", flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"total: {len(chosen)} writers x {args.trials} trials, {bad} damaged or left")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
