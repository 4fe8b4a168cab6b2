"""Regenerate ``kits/default-sounds/*.wav`` from the project's synthesiser (deterministic).

    .venv/bin/python scripts/make_default_sounds.py [--out DIR]
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from drumtutor.core.audio.synth import RATE, default_sounds
from drumtutor.core.audio.wav import wav_bytes
from drumtutor.core.base.atomic import write_bytes_atomic

ROOT = Path(__file__).resolve().parent.parent


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "kits" / "default-sounds")
    args = ap.parse_args(argv)
    total = 0
    sounds = default_sounds(RATE)
    for stem, samples in sounds.items():
        data = wav_bytes(samples, RATE)
        write_bytes_atomic(args.out / f"{stem}.wav", data)
        total += len(data)
    print(f"wrote {len(sounds)} files, {total / 1e6:.2f} MB to {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
