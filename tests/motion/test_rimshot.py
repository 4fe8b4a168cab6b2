"""A rimshot backbeat (none of the demos has one): the left hand crosses the rim where it
comes from, the tip well inside on the head, and plays clean -- it went 115 mm into the
snare shell and its forearm 99 mm into the torso when the rim's one hitpoint, right of the
middle, was struck with the tip just inside it."""
from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np

from drumtutor.core.kit.files import load_kit
from drumtutor.core.motion.rig import RIMSHOT_TIP_TO_CONTACT, rim_error
from tests.conftest import ROOT

SONG = """format_version = 2
title = "Rimshot backbeat"
kit = "{kit}"
meter = "4/4"
tempo = {tempo}

[[blocks]]
length = 32
[blocks.notes]
"kick/pedal" = ["0:110", "16:105", "20:90"]
"snare/rim" = ["8:120", "24:120"]
"snare/head" = ["14:30", "30:30"]
"hihat/bow" = ["0:95", "4:70", "8:95", "12:70", "16:95", "20:70", "24:95", "28:70"]
"""


def test_rim_error_is_the_distance_to_the_rim_circle():
    c, n = np.zeros(3), np.array([0.0, 1.0, 0.0])
    rim = np.array([0.0, 0.01, -0.178])
    assert rim_error(np.array([0.178, 0.01, 0.0]), c, n, rim) < 1e-12  # another place on it
    assert abs(rim_error(np.array([0.0, 0.01, -0.15]), c, n, rim) - 0.028) < 1e-9
    assert abs(rim_error(np.array([0.178, 0.04, 0.0]), c, n, rim) - 0.03) < 1e-9


def test_a_rimshot_backbeat_plays_clean(tmp_path):
    song = tmp_path / "rim.toml"
    song.write_text(SONG.format(kit=(ROOT / "kits" / "default.toml").as_posix(), tempo=100))
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check-motion", str(song), "--json"],
                       cwd=ROOT, capture_output=True, text=True, check=False,
                       env={**os.environ, "DRUMTUTOR_CACHE": "off"})
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    rims = [s for s in out["strokes"] if s["hitpoint"] == "snare/rim"]
    assert len(rims) == 2
    for s in rims:
        assert s["tip_error_m"] < 0.002
        assert s["collision_mm"] is None or s["collision_mm"] < 5.0, s
        assert s["clean"], s["rules"]
    assert out["summary"]["max_penetration_mm"] < 5.0
    kit = load_kit(ROOT / "kits" / "default.toml")
    radius = kit.part("snare").diameter / 2
    assert RIMSHOT_TIP_TO_CONTACT < 0.8 * radius  # the tip lands on the head, not past it
