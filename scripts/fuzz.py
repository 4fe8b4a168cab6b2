"""``make fuzz``: coverage-guided fuzzing of every reader with atheris (libFuzzer).

    python scripts/fuzz.py [--reader kit|song|song+kit|vrml|sample|midi|hydrogen-kit|hydrogen-song|
                                     groovescribe|all]
                           [--runs N]
                           [--seconds S] [--out out/fuzz]

Each reader runs in its own process from a seed corpus (tests/hardening/fuzzing.py: the
checkout's real files and our own hostile ones; the corpus grows in OUT/corpus-READER as
libFuzzer finds new coverage). An input a reader refuses with the project's one-line error
is fine; any other exception is counted as *unexpected* and the input kept in
OUT/unexpected-READER/ (the run goes on). So is an input that takes longer than
--slow-seconds (5 s) or raises the process's peak memory by more than --memory-mib
(500 MiB): kept in OUT/slow-READER/ and OUT/memory-READER/, since a reader that hangs or
swells inside the limits is as much a finding as one that crashes. At the end each reader
prints one line:

    fuzz kit: 100000 inputs, 0 unexpected exceptions, 0 slow, 0 memory (99812 refused,
    188 accepted), 812 s

and the script exits 1 when any reader had a finding of any kind. Without atheris
(``pip install '.[fuzz]'``) it says so and mutates the seeds at random instead.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import random
import resource
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

READERS = ["kit", "song", "song+kit", "vrml", "sample", "midi", "hydrogen-kit", "hydrogen-song",
           "groovescribe"]


def _peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # KiB on Linux


def _child(reader: str, runs: int, seconds: int, out: Path, engine: str,
           slow_s: float = 5.0, memory_mib: float = 500.0) -> None:
    from tests.hardening import fuzzing

    counts = {fuzzing.OK: 0, fuzzing.REFUSED: 0, fuzzing.UNEXPECTED: 0}
    kinds: dict[str, int] = {}
    found = {"slow": 0, "memory": 0}
    slowest = [0.0]
    tag = reader.replace('+', '-')
    bad_dir = out / f"unexpected-{tag}"
    t0 = time.monotonic()
    ws = fuzzing.Workspace()
    fuzzing.prepare(reader, ws)
    target = fuzzing.TARGETS[reader]

    deadline = t0 + seconds

    def keep(kind: str, data: bytes) -> None:
        found[kind] += 1
        where = out / f"{kind}-{tag}"
        where.mkdir(parents=True, exist_ok=True)
        (where / hashlib.sha1(data).hexdigest()).write_bytes(data)

    def one(data: bytes) -> None:
        # The peak only grows, so an input is charged what it adds to the highest peak so
        # far: the first input that swells the reader is kept (later ones like it add
        # nothing new, which is what a finding needs).
        peak0, t = _peak_mib(), time.monotonic()
        result, exc = fuzzing.run_one(target, ws, data)
        took = time.monotonic() - t
        slowest[0] = max(slowest[0], took)
        if took > slow_s:
            keep("slow", data)
        if _peak_mib() - peak0 > memory_mib:
            keep("memory", data)
        counts[result] += 1
        n = sum(counts.values())
        if n % 1000 == 0:
            report(close=False)  # a killed run still leaves its counts
        if n >= runs or time.monotonic() > deadline:
            report()
            os._exit(0)  # libFuzzer's own exit skips atexit handlers
        if result == fuzzing.UNEXPECTED:
            name = f"{type(exc).__name__}: {str(exc)[:120]}"
            kinds[name] = kinds.get(name, 0) + 1
            bad_dir.mkdir(parents=True, exist_ok=True)
            (bad_dir / hashlib.sha1(data).hexdigest()).write_bytes(data)

    def report(close: bool = True) -> None:
        n = sum(counts.values())
        summary = {"reader": reader, "engine": engine, "inputs": n,
                   "unexpected": counts[fuzzing.UNEXPECTED], "refused": counts[fuzzing.REFUSED],
                   "accepted": counts[fuzzing.OK], "seconds": round(time.monotonic() - t0),
                   "slow": found["slow"], "memory": found["memory"],
                   "slowest_s": round(slowest[0], 2), "peak_mib": round(_peak_mib()),
                   "kinds": kinds}
        (out / f"summary-{reader.replace('+', '-')}.json").write_text(json.dumps(summary))
        if close:
            ws.close()

    corpus = out / f"corpus-{reader.replace('+', '-')}"
    corpus.mkdir(parents=True, exist_ok=True)
    for seed in fuzzing.seeds(reader):
        (corpus / hashlib.sha1(seed).hexdigest()).write_bytes(seed)

    if engine == "atheris":
        import atheris

        with atheris.instrument_imports(include=["drumtutor"]):
            import drumtutor.core.audio.samples
            import drumtutor.core.hanim.loader
            import drumtutor.core.kit.files
            import drumtutor.core.song.files  # noqa: F401
        # libFuzzer: -runs bounds the inputs, -max_total_time the seconds; inputs up to
        # 64 KiB (real kits and songs are a few KiB). An input over slow_s is a finding
        # (kept above); libFuzzer's own timeout only stops one that would never end.
        args = [sys.argv[0], f"-runs={runs + 10}", f"-max_total_time={seconds + 60}",
                "-max_len=65536",
                f"-timeout={max(60, int(slow_s * 4))}", "-rss_limit_mb=3072",
                "-print_final_stats=0",
                "-close_fd_mask=3", str(corpus)]
        atheris.Setup(args, one)
        atheris.Fuzz()
        return
    # Fallback: random mutation of the corpus (no coverage feedback).
    rng = random.Random(1)
    pool = [p.read_bytes() for p in corpus.iterdir()]
    deadline = time.monotonic() + seconds
    for _ in range(runs):
        if time.monotonic() > deadline:
            break
        data = bytearray(rng.choice(pool))
        for _ in range(rng.randint(1, 8)):
            how = rng.randrange(4)
            i = rng.randrange(len(data) + 1)
            if how == 0 and data:
                data[min(i, len(data) - 1)] = rng.randrange(256)
            elif how == 1:
                data[i:i] = bytes(rng.randrange(256) for _ in range(rng.randint(1, 8)))
            elif how == 2:
                del data[i:i + rng.randint(1, 64)]
            else:
                src = rng.choice(pool)
                j = rng.randrange(len(src) + 1)
                data[i:i] = src[j:j + rng.randint(1, 256)]
        one(bytes(data))
    report()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--reader", default="all", choices=[*READERS, "all"])
    ap.add_argument("--runs", type=int, default=100_000, help="inputs per reader (100000)")
    ap.add_argument("--seconds", type=int, default=3600, help="time limit per reader (3600)")
    ap.add_argument("--out", type=Path, default=ROOT / "out" / "fuzz")
    ap.add_argument("--slow-seconds", type=float, default=5.0,
                    help="an input taking longer is a finding (5)")
    ap.add_argument("--memory-mib", type=float, default=500.0,
                    help="an input raising the peak memory by more is a finding (500)")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    try:
        import atheris  # noqa: F401

        engine = "atheris"
    except ImportError:
        engine = "random"
        print("fuzz: atheris is not installed (pip install '.[fuzz]'): mutating the seeds at "
              "random instead, without coverage feedback", file=sys.stderr)
    if args.child:
        _child(args.reader, args.runs, args.seconds, args.out, engine, args.slow_seconds,
               args.memory_mib)
        return 0
    readers = READERS if args.reader == "all" else [args.reader]
    bad = False
    for reader in readers:
        summary = args.out / f"summary-{reader.replace('+', '-')}.json"
        summary.unlink(missing_ok=True)
        cmd = [sys.executable, str(Path(__file__).resolve()), "--child", "--reader", reader,
               "--runs", str(args.runs), "--seconds", str(args.seconds), "--out", str(args.out),
               "--slow-seconds", str(args.slow_seconds), "--memory-mib", str(args.memory_mib)]
        log = args.out / f"log-{reader.replace('+', '-')}.txt"
        with open(log, "wb") as fh:
            rc = subprocess.call(cmd, stdout=fh, stderr=subprocess.STDOUT,
                                 env={**os.environ, "DRUMTUTOR_AUDIO": "null"})
        try:
            s = json.loads(summary.read_text())
        except (OSError, ValueError):
            print(f"fuzz {reader}: the fuzzer stopped without a summary (exit {rc}; see {log})")
            bad = True
            continue
        print(f"fuzz {reader}: {s['inputs']} inputs, {s['unexpected']} unexpected exceptions, "
              f"{s['slow']} slow (> {args.slow_seconds:g} s), {s['memory']} memory "
              f"(> {args.memory_mib:g} MiB) ({s['refused']} refused, {s['accepted']} "
              f"accepted; slowest {s['slowest_s']} s, peak {s['peak_mib']} MiB), "
              f"{s['seconds']} s [{s['engine']}]", flush=True)
        for kind, n in sorted(s["kinds"].items(), key=lambda kv: -kv[1]):
            print(f"    {n} x {kind}")
        bad = bad or s["unexpected"] > 0 or s["slow"] > 0 or s["memory"] > 0
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
