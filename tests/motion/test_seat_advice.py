"""Where the legs cannot clear the kit, the program says what collides and what to change
(a snare head at 0.65 m over a 55 cm throne set 12 cm nearer: the thighs in its shell)."""
from __future__ import annotations

import json
import re
import subprocess
import sys

import pytest

from drumtutor.core.kit import ops
from drumtutor.core.kit.files import load_kit, save_kit
from drumtutor.core.motion.figure import default_figure
from drumtutor.core.motion.seat_advice import advise
from tests.conftest import ROOT


@pytest.fixture(scope="module")
def figure():
    return default_figure()


def _low_snare_kit():
    kit = load_kit(ROOT / "kits" / "default.toml")
    y = kit.hitpoint_world("snare/head")[1]
    ops.move_part(kit, "snare", "y", 0.65 - y)
    kit.throne_position = (0.0, 0.0, 0.0)
    kit.throne_height = 0.55
    assert abs(kit.hitpoint_world("snare/head")[1] - 0.65) < 1e-6
    return kit


def test_the_default_kit_seats_clear(figure):
    advice = advise(load_kit(ROOT / "kits" / "default.toml"), figure)
    assert advice.clear and advice.remedies == []
    assert advice.line() == "seated: the legs are clear of the kit"


def test_a_low_snare_names_the_collision_and_remedies_that_clear_it(figure):
    kit = _low_snare_kit()
    advice = advise(kit, figure)
    assert not advice.clear
    assert "thigh ~ snare/shell" in advice.pair and advice.depth > 0.02
    line = advice.line()
    assert "\n" not in line and "mm inside" in line
    back = re.search(r"move the throne (\d+) cm back", line)
    up = re.search(r"raise the snare (\d+) cm", line)
    assert back and up, line
    # each remedy, applied, seats the legs clear; a centimetre less does not
    cm = int(back.group(1))
    for n, clear in ((cm, True), (cm - 1, False)):
        k = _low_snare_kit()
        k.throne_position = (0.0, 0.0, -n / 100)
        assert advise(k, figure).clear is clear, n
    k = _low_snare_kit()
    ops.move_part(k, "snare", "y", int(up.group(1)) / 100)
    assert advise(k, figure).clear


def test_check_says_what_collides_and_what_to_change(tmp_path):
    """`drumtutor check` said ok on such a kit, and nothing told the user."""
    path = tmp_path / "low.toml"
    save_kit(_low_snare_kit(), path)
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check", str(path)], cwd=ROOT,
                       capture_output=True, text=True, check=False)
    assert r.returncode == 0 and "ok: kit" in r.stdout
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith(f"warning: {path}: seated, the legs cannot")
    assert "snare/shell" in lines[0] and "move the throne" in lines[0]
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check",
                        str(ROOT / "kits" / "default.toml")], cwd=ROOT, capture_output=True,
                       text=True, check=False)
    assert r.returncode == 0 and r.stderr == ""


def test_check_motion_says_it_in_its_table_and_json(tmp_path):
    kit = tmp_path / "low.toml"
    save_kit(_low_snare_kit(), kit)
    song = ROOT / "songs" / "rock-beat.toml"
    base = [sys.executable, "-m", "drumtutor.cli", "check-motion", str(song), "--kit", str(kit)]
    r = subprocess.run(base, cwd=ROOT, capture_output=True, text=True, check=False)
    assert r.returncode == 0, r.stderr
    assert "seated, the legs cannot clear the kit: " in r.stdout and "move the throne" in r.stdout
    r = subprocess.run([*base, "--json"], cwd=ROOT, capture_output=True, text=True, check=False)
    seating = json.loads(r.stdout)["summary"]["seating"]
    assert not seating["clear"] and seating["depth_mm"] > 20
    assert any(x.startswith("move the throne") for x in seating["remedies"])
