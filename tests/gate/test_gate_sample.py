"""The motion gate's ratchet: a fixed seeded sample (two generated pairs and, where
../shared/testdata/gmd is there, one GMD groove's first two bars on the default kit) run
through ``python -m drumtutor.gate`` as a user runs it; its shares of clean hand strokes,
and of strokes breaching each rule, must be no worse than tests/gate/baseline.json. Today's
imperfect motion passes; any regression fails. About 10 s of one core.

After an improvement, write the new figures into the baseline (and commit it with the
change):  .venv/bin/python tests/gate/test_gate_sample.py --update
"""
from __future__ import annotations

import json
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
BASELINE = Path(__file__).with_name("baseline.json")
GMD_FILE = (ROOT.parent / "shared" / "testdata" / "gmd"
            / "gmd_drummer1__session1__101_dance-disco_120_beat_4-4.mid")
SEED, N, GMD_BARS = 5, 2, 2
EPS = 1e-9


def run_sample(work: Path) -> dict:
    """The gate's JSON for the sample, its worst cases written under ``work``."""
    gmd_dir = work / "gmd"
    gmd_dir.mkdir()
    args = [sys.executable, "-m", "drumtutor.gate", "--seed", str(SEED), "--n", str(N),
            "--json", str(work / "gate.json"), "--out", str(work / "cases")]
    if GMD_FILE.is_file():
        (gmd_dir / GMD_FILE.name).symlink_to(GMD_FILE)
        args += ["--gmd", "--gmd-dir", str(gmd_dir), "--gmd-kits", "0", "--gmd-bars",
                 str(GMD_BARS)]
    r = subprocess.run(args, capture_output=True, text=True, timeout=600, cwd=ROOT, check=False)
    assert r.returncode == 0, r.stdout + r.stderr
    doc = json.loads((work / "gate.json").read_text())
    doc["stdout"] = r.stdout
    return doc


def _figures(doc: dict) -> dict:
    f = doc["figures"]
    return {part: {"hand_strokes": f[part]["hand_strokes"], "clean_share": f[part]["clean_share"],
                   "by_rule_share": f[part]["by_rule_share"]}
            for part in ("pair", "gmd") if part in f}


@pytest.fixture(scope="module")
def sample(tmp_path_factory) -> dict:
    return run_sample(tmp_path_factory.mktemp("gate"))


def test_the_sample_is_no_worse_than_the_baseline(sample):
    doc = sample
    base = json.loads(BASELINE.read_text())
    now = _figures(doc)
    assert doc["figures"]["all"]["failed_cases"] == 0
    for part, b in base["figures"].items():
        if part == "gmd" and not GMD_FILE.is_file():
            continue
        got = now[part]
        assert got["hand_strokes"] > 0
        assert got["clean_share"] >= b["clean_share"] - EPS, (
            f"{part}: clean hand strokes {got['clean_share']:.4f} < baseline "
            f"{b['clean_share']:.4f}")
        worse = {r: (got["by_rule_share"][r], v) for r, v in b["by_rule_share"].items()
                 if got["by_rule_share"][r] > v + EPS}
        assert not worse, f"{part}: rules breached more often than the baseline: {worse}"
    # The printed report names what it measured.
    assert "clean hand strokes, all:" in doc["stdout"]
    assert "hand strokes breaching each rule" in doc["stdout"]


def test_a_worst_case_reproduces_with_check_motion(sample):
    """The worst case's files, played by ``drumtutor check-motion SONG --kit KIT``, show
    the same breach at the same time (the kit's file rounds positions to its digits: the
    figure within 1 %)."""
    w = next(w for w in sample["worst"] if w["time"] is not None)
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check-motion", w["song"],
                        "--kit", w["kit"], "--json", "--strict"],
                       capture_output=True, text=True, timeout=300, cwd=ROOT, check=False)
    assert r.returncode == 1, r.stderr  # --strict: it breaches
    strokes = json.loads(r.stdout)["strokes"]
    s = min((s for s in strokes if s["limb"] == w["limb"] and s["hitpoint"] == w["hitpoint"]),
            key=lambda s: abs(s["time"] - w["time"]))
    assert abs(s["time"] - w["time"]) < 1e-3
    assert w["rule"] in s["rules"]
    from drumtutor.core.motion.check import RULE_FIGURE

    value = s[RULE_FIGURE[w["rule"]][0]]
    assert abs(value - w["value"]) <= 0.01 * abs(w["value"]) + 1e-6


def _update() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        doc = run_sample(Path(tmp))
    data = {"_comment": "tests/gate/test_gate_sample.py: shares of the fixed sample; "
                        "regenerate with `.venv/bin/python tests/gate/test_gate_sample.py "
                        "--update` after an improvement",
            "sample": {"seed": SEED, "n": N, "gmd": GMD_FILE.name, "gmd_bars": GMD_BARS},
            "figures": _figures(doc)}
    BASELINE.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(json.dumps(data["figures"], indent=1))


if __name__ == "__main__":
    if sys.argv[1:] != ["--update"]:
        sys.exit("usage: test_gate_sample.py --update")
    _update()
