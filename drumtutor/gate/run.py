"""The motion gate's runner (is the motion good beyond the demos?): plays seeded (kit, groove) pairs and the
Groove MIDI Dataset's performances, measures every hand stroke with check-motion's posture
pass (drumtutor.core.motion.check.posture_pass, at 240 fps) and prints the share of clean
hand strokes, overall and by rule, with the worst cases written to a folder so each can be
reproduced with ``drumtutor check-motion SONG --kit KIT``.

``python -m drumtutor.gate --seed S --n N [--jobs J] [--gmd] [--json OUT] [--out DIR]``;
``make motion-gate SEED=S N=N``. Cases run in worker processes at low priority (the
machine is shared). A case whose performance cannot be built counts as a failed case
(reported, never dropped silently).

Pairs: generated pair ``k`` of seed ``S`` plays groove seed ``S + k`` on kit seed ``S + k``.
GMD: every ``*.mid`` of ``--gmd-dir`` imported with the project's importer onto the default
kit and onto ``--gmd-kits`` generated kits (kit seeds ``S + 100000 + j``), each trimmed to
its first ``--gmd-bars`` bars to fit the time (the output says which were trimmed).
"""
from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import sys
import tempfile
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from drumtutor.core.base.atomic import write_text_atomic
from drumtutor.core.base.errors import DrumtutorError
from drumtutor.core.formats import midi
from drumtutor.core.kit.files import save_kit
from drumtutor.core.motion.check import RULE_FIGURE, check_performance
from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.posture import RULES
from drumtutor.core.song.files import save_song
from drumtutor.gate.grooves import generate_groove
from drumtutor.gate.kits import default_kit, generate_kit

GMD_DIR = Path(__file__).resolve().parents[2].parent / "shared" / "testdata" / "gmd"
GMD_BARS = 4
GMD_KITS = 3
GMD_KIT_SEED = 100000
NICE = 10
WORST_PER_RULE = 2
WORST_CASES = 12


@dataclass(frozen=True)
class Case:
    """What to play: a generated pair (``seed``), or a GMD file on the default kit
    (``kit_seed`` None) or on a generated kit."""

    kind: str  # "pair" | "gmd"
    seed: int | None = None
    gmd: str | None = None
    kit_seed: int | None = None
    bars: int | None = None

    @property
    def name(self) -> str:
        if self.kind == "pair":
            return f"pair-{self.seed}"
        kit = "default" if self.kit_seed is None else f"kit{self.kit_seed}"
        return f"gmd-{Path(self.gmd).stem}-{kit}"


def make(case: Case):
    """(kit, song, notes) of a case: built afresh, the same every time."""
    if case.kind == "pair":
        gk = generate_kit(case.seed)
        gg = generate_groove(case.seed, gk.kit)
        return gk.kit, gg.song, {"kit": gk.describe(), "groove": gg.describe(),
                                 "refused_notes": gg.filtered}
    gk = None if case.kit_seed is None else generate_kit(case.kit_seed)
    kit = default_kit() if gk is None else gk.kit
    song, report = midi.read(case.gmd, kit)
    bars = len(song.blocks)
    trimmed = case.bars is not None and bars > case.bars
    if trimmed:
        song.blocks = song.blocks[:case.bars]
    return kit, song, {"kit": "default" if gk is None else gk.describe(),
                       "bars": bars, "trimmed_to": case.bars if trimmed else None,
                       "import_reported": report.reported}


def run_case(case: Case) -> dict:
    """Plays one case and measures it; never raises (a failure is a result)."""
    t0 = time.perf_counter()
    out = {"case": case.name, "kind": case.kind, "seed": case.seed, "gmd": case.gmd,
           "kit_seed": case.kit_seed}
    try:
        kit, song, notes = make(case)
        out.update(notes)
        perf = Performance.build(kit, song)
        t1 = time.perf_counter()
        checks, _ = check_performance(perf)
    except (DrumtutorError, ValueError, RuntimeError, KeyError, IndexError) as exc:
        out.update(error=f"{type(exc).__name__}: {exc}", strokes=[], seconds=0.0)
        return out
    hand = [c for c in checks if c.limb in ("RH", "LH") and c.rules is not None]
    out.update(
        seconds=round(time.perf_counter() - t0, 3), build_s=round(t1 - t0, 3),
        length_s=round(perf.length, 3), tempo=perf.tempo,
        strokes=[{"time": round(c.time, 4), "limb": c.limb, "hitpoint": c.hitpoint,
                  "kind": c.kind, "rules": c.rules,
                  "figures": {r: getattr(c, RULE_FIGURE[r][0]) for r in c.rules}}
                 for c in hand])
    return out


def _init_worker() -> None:
    os.nice(NICE)


def cases_for(seed: int, n: int, gmd: bool, gmd_dir: Path = GMD_DIR, gmd_kits: int = GMD_KITS,
              gmd_bars: int | None = GMD_BARS) -> list[Case]:
    out = [Case("pair", seed=seed + k) for k in range(n)]
    if gmd:
        files = sorted(str(p) for p in Path(gmd_dir).glob("*.mid"))
        if not files:
            raise DrumtutorError("no *.mid files", gmd_dir)
        for f in files:
            out.append(Case("gmd", gmd=f, bars=gmd_bars))
            out += [Case("gmd", gmd=f, kit_seed=seed + GMD_KIT_SEED + j, bars=gmd_bars)
                    for j in range(gmd_kits)]
    return out


def run_cases(cases: list[Case], jobs: int = 1, progress=None) -> list[dict]:
    if jobs <= 1:
        results = []
        for c in cases:
            results.append(run_case(c))
            if progress:
                progress(len(results), len(cases))
        return results
    with multiprocessing.get_context("fork").Pool(jobs, initializer=_init_worker) as pool:
        results = []
        for r in pool.imap(run_case, cases, chunksize=1):
            results.append(r)
            if progress:
                progress(len(results), len(cases))
        return results


def aggregate(results: list[dict]) -> dict:
    """Shares of clean hand strokes overall and by rule, by kind of case."""
    def share(rs):
        strokes = [s for r in rs for s in r["strokes"]]
        n = len(strokes)
        by = Counter(rule for s in strokes for rule in s["rules"])
        clean = sum(not s["rules"] for s in strokes)
        return {"cases": len(rs), "failed_cases": sum("error" in r for r in rs),
                "hand_strokes": n, "clean": clean,
                "clean_share": round(clean / n, 6) if n else 1.0,
                "by_rule": {rule: by.get(rule, 0) for rule in RULES},
                "by_rule_share": {rule: round(by.get(rule, 0) / n, 6) if n else 0.0
                                  for rule in RULES}}
    out = {"all": share(results)}
    for kind in ("pair", "gmd"):
        rs = [r for r in results if r["kind"] == kind]
        if rs:
            out[kind] = share(rs)
    gd = [r for r in results if r["kind"] == "gmd" and r.get("kit_seed") is None]
    if gd:
        out["gmd_default_kit"] = share(gd)
    return out


def worst(results: list[dict]) -> list[dict]:
    """The worst strokes: for each rule breached, the stroke furthest past its bound and,
    while fewer than WORST_CASES are picked, the next (up to WORST_PER_RULE; each case
    once); then the cases with the most unclean strokes up to WORST_CASES; then every case
    that failed to build."""
    picked: dict[str, dict] = {}
    for rule in RULES:
        sign = RULE_FIGURE[rule][1]
        cands = [(sign * (s["figures"].get(rule) or 0.0), r, s) for r in results
                 for s in r["strokes"] if rule in s["rules"]]
        cands.sort(key=lambda t: -t[0])
        n = 0
        for _, r, s in cands:
            if r["case"] in picked:
                continue
            picked[r["case"]] = {"case": r["case"], "rule": rule, "value": s["figures"][rule],
                                 "time": s["time"], "limb": s["limb"], "hitpoint": s["hitpoint"],
                                 "result": r}
            n += 1
            if n >= WORST_PER_RULE or len(picked) >= WORST_CASES:
                break
    for r in sorted(results, key=lambda r: -sum(bool(s["rules"]) for s in r["strokes"])):
        if len(picked) >= WORST_CASES:
            break
        bad = [s for s in r["strokes"] if s["rules"]]
        if bad and r["case"] not in picked:
            s = bad[0]
            picked[r["case"]] = {"case": r["case"], "rule": "most unclean strokes",
                                 "value": len(bad), "time": s["time"], "limb": s["limb"],
                                 "hitpoint": s["hitpoint"], "result": r}
    for r in results:
        if "error" in r and r["case"] not in picked:
            picked[r["case"]] = {"case": r["case"], "rule": "failed", "value": r["error"],
                                 "time": None, "limb": None, "hitpoint": None, "result": r}
    return list(picked.values())


def write_case(case: Case, folder: Path) -> tuple[Path, Path]:
    """The case's kit and song as the project's files in ``folder``: (song, kit)."""
    kit, song, _ = make(case)
    folder.mkdir(parents=True, exist_ok=True)
    kit_path = folder / f"{case.name}-kit.toml"
    song_path = folder / f"{case.name}.toml"
    sounds = default_kit().sounds_dir  # every generated kit plays the default kit's sounds
    save_kit(kit, kit_path, source_dir=sounds)
    save_song(song, song_path, kit)
    return song_path, kit_path


def _case_of(r: dict) -> Case:
    if r["kind"] == "pair":
        return Case("pair", seed=r["seed"])
    return Case("gmd", gmd=r["gmd"], kit_seed=r["kit_seed"], bars=r.get("trimmed_to"))


def report(results: list[dict], agg: dict, worst_cases: list[dict], out_dir: Path,
           seconds: float, file=sys.stdout) -> None:
    a = agg["all"]
    p = lambda x: f"{x * 100:.2f} %"
    print(f"motion gate: {a['cases']} cases ({agg.get('pair', {}).get('cases', 0)} generated "
          f"pairs, {agg.get('gmd', {}).get('cases', 0)} GMD), {a['hand_strokes']} hand strokes, "
          f"{seconds:.0f} s", file=file)
    trimmed = [r for r in results if r.get("trimmed_to")]
    if trimmed:
        print(f"GMD: {len(trimmed)} performances trimmed to their first "
              f"{trimmed[0]['trimmed_to']} bars (of {min(r['bars'] for r in trimmed)}.."
              f"{max(r['bars'] for r in trimmed)})", file=file)
    if a["failed_cases"]:
        print(f"FAILED cases (not built): {a['failed_cases']}", file=file)
    for key, label in (("all", "all"), ("pair", "generated pairs"), ("gmd", "GMD, all kits"),
                       ("gmd_default_kit", "GMD, default kit")):
        if key in agg:
            s = agg[key]
            print(f"clean hand strokes, {label}: {s['clean']} / {s['hand_strokes']} = "
                  f"{p(s['clean_share'])}", file=file)
    print("hand strokes breaching each rule (all cases):", file=file)
    for rule in RULES:
        print(f"  {rule:<19} {a['by_rule'][rule]:6d}  {p(a['by_rule_share'][rule]):>8}", file=file)
    print(f"worst cases (written to {out_dir}; reproduce with drumtutor check-motion SONG "
          f"--kit KIT):", file=file)
    for w in worst_cases:
        r = w["result"]
        song = w.get("song", "?")
        kit = w.get("kit", "?")
        at = "" if w["time"] is None else f" at {w['time']:.3f} s ({w['limb']} on {w['hitpoint']})"
        print(f"  {w['rule']:<20} {w['value']}{at}", file=file)
        print(f"      {song} --kit {kit}", file=file)
        if "error" in r:
            print(f"      {r['error']}", file=file)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m drumtutor.gate", description=__doc__.split(
        "\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--n", type=int, default=20, help="generated (kit, groove) pairs")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes")
    ap.add_argument("--gmd", action="store_true", help="also every GMD file")
    ap.add_argument("--gmd-dir", default=str(GMD_DIR))
    ap.add_argument("--gmd-kits", type=int, default=GMD_KITS,
                    help="generated kits each GMD file plays on besides the default")
    ap.add_argument("--gmd-bars", type=int, default=GMD_BARS,
                    help="trim GMD performances to their first N bars (0: whole)")
    ap.add_argument("--json", metavar="OUT", help="write the figures and every case as JSON")
    ap.add_argument("--out", metavar="DIR", help="folder for the worst cases (default: a new "
                                                 "temporary folder, named in the output)")
    args = ap.parse_args(argv)
    if args.n < 0 or args.jobs < 1:
        print("error: --n must be >= 0 and --jobs >= 1", file=sys.stderr)
        return 2
    try:
        cases = cases_for(args.seed, args.n, args.gmd, Path(args.gmd_dir), args.gmd_kits,
                          args.gmd_bars or None)
    except DrumtutorError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    out_dir = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix="motion-gate-"))
    t0 = time.perf_counter()

    def progress(done, total):
        if done % 25 == 0 or done == total:
            print(f"  {done}/{total} cases, {time.perf_counter() - t0:.0f} s", file=sys.stderr)

    results = run_cases(cases, args.jobs, progress)
    agg = aggregate(results)
    worst_cases = worst(results)
    for w in worst_cases:
        try:
            song, kit = write_case(_case_of(w["result"]), out_dir)
            w["song"], w["kit"] = str(song), str(kit)
        except DrumtutorError as exc:
            w["song"] = w["kit"] = f"(not written: {exc})"
    seconds = time.perf_counter() - t0
    report(results, agg, worst_cases, out_dir, seconds)
    if args.json:
        doc = {"seed": args.seed, "n": args.n, "gmd": args.gmd, "gmd_bars": args.gmd_bars,
               "gmd_kits": args.gmd_kits, "seconds": round(seconds, 1), "figures": agg,
               "worst": [{k: v for k, v in w.items() if k != "result"} for w in worst_cases],
               "cases": [{k: v for k, v in r.items() if k != "strokes"} | {
                   "hand_strokes": len(r["strokes"]),
                   "clean": sum(not s["rules"] for s in r["strokes"]),
                   "by_rule": dict(Counter(x for s in r["strokes"] for x in s["rules"]))}
                   for r in results]}
        write_text_atomic(Path(args.json), json.dumps(doc, indent=1) + "\n")
    return 0
