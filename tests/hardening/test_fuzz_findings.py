"""``make fuzz`` counts a slow or swelling input as a finding, as it does an exception
(the fuzzer that counted only exceptions missed every hang of the hardening pass)."""
from __future__ import annotations

import json
import subprocess
import sys

from tests.conftest import ROOT


def _fuzz(tmp_path, *extra: str) -> tuple[subprocess.CompletedProcess, dict]:
    out = tmp_path / "fuzz"
    r = subprocess.run([sys.executable, "scripts/fuzz.py", "--reader", "midi", "--runs", "30",
                        "--seconds", "60", "--out", str(out), *extra], cwd=ROOT,
                       capture_output=True, text=True, check=False, timeout=300)
    return r, json.loads((out / "summary-midi.json").read_text())


def test_inputs_over_the_time_bound_are_kept_and_fail_the_run(tmp_path):
    r, s = _fuzz(tmp_path, "--slow-seconds", "0")  # every input is "slow" at a bound of 0
    assert r.returncode == 1, r.stdout + r.stderr
    assert s["slow"] == s["inputs"] >= 30 and s["memory"] == 0
    assert len(list((tmp_path / "fuzz" / "slow-midi").iterdir())) >= 1
    assert f"{s['inputs']} inputs, 0 unexpected exceptions, {s['slow']} slow" in r.stdout


def test_a_clean_run_reports_its_slowest_input_and_peak(tmp_path):
    r, s = _fuzz(tmp_path)
    assert r.returncode == 0, r.stdout + r.stderr
    assert s["slow"] == 0 and s["memory"] == 0 and s["unexpected"] == 0
    assert 0 < s["slowest_s"] < 5 and s["peak_mib"] > 0
    assert "0 slow (> 5 s), 0 memory (> 500 MiB)" in r.stdout
