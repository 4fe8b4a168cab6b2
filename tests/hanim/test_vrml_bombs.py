"""Humanoid files that once ran past 60 s or into gigabytes (the hardening pass's
reproducers, at the tester's sizes): each refused in one line naming the file and place,
through the CLI as a user meets it."""
from __future__ import annotations

import subprocess
import sys

import pytest

from drumtutor.core.hanim.vrml import MAX_EXPANDED_NODES, expanded_nodes, load_vrml
from tests.conftest import ROOT

H = "#VRML V2.0 utf8\n"
HUMANOID = ('DEF HR Joint { name "HumanoidRoot" children [ DEF SAC Segment { name "sacrum" '
            'children [ %s ] } ] }\n'
            'Humanoid { name "h" version "1.1" humanoidBody [ USE HR ] joints [ USE HR ] '
            'segments [ USE SAC ] }\n')


def _check(path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "drumtutor.cli", "check", str(path)], cwd=ROOT,
                          capture_output=True, text=True, check=False, timeout=120)


def _refused(r: subprocess.CompletedProcess, name: str, words: str) -> None:
    assert r.returncode == 1, r.stdout + r.stderr
    line = (r.stdout + r.stderr).strip()
    assert "\n" not in line and name in line and words in line, line


def test_def_use_fan_out_is_measured_not_walked(tmp_path):
    """2.6 KB: 10 USEs a level, 9 levels (10^9 nodes once expanded)."""
    text = H + "DEF L0 Transform { children [ Shape { geometry Box { } } ] }\n"
    for i in range(1, 10):
        text += f"DEF L{i} Transform {{ children [ " + " ".join([f"USE L{i - 1}"] * 10) + " ] }\n"
    path = tmp_path / "fan.wrl"
    path.write_text(text + HUMANOID % "USE L9")
    _refused(_check(path), "fan.wrl", "DEF/USE and Inline expand to")


def test_an_inline_chain_that_doubles_at_each_file(tmp_path):
    """30 files, each inlining the next twice (2^30 copies of the last)."""
    for i in range(30):
        body = (f'Group {{ children [ Inline {{ url "f{i + 1}.wrl" }} '
                f'Inline {{ url "f{i + 1}.wrl" }} ] }}\n' if i < 29 else "Shape { }\n")
        (tmp_path / f"f{i}.wrl").write_text(H + body)
    top = tmp_path / "top.wrl"
    top.write_text(H + HUMANOID % 'Inline { url "f0.wrl" }')
    _refused(_check(top), "top.wrl", "expand to")


def test_a_ten_megabyte_string(tmp_path):
    path = tmp_path / "str.wrl"
    path.write_text(H + 'WorldInfo { title "' + "a" * 10_000_000 + '" }\n')
    _refused(_check(path), "str.wrl", "line 2, column 19: a string of 10000002 bytes")


def test_three_million_faces(tmp_path):
    path = tmp_path / "faces.wrl"
    path.write_text(H + "Shape { geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, "
                    "1 0 0, 0 1 0 ] } coordIndex [ " + "0 1 2 -1 " * 3_000_000 + "] } }\n")
    _refused(_check(path), "faces.wrl", "MiB of numbers")


def test_a_million_joints(tmp_path):
    path = tmp_path / "joints.wrl"
    path.write_text(H + 'DEF HR Joint { name "HumanoidRoot" children [\n'
                    + "".join(f'Joint {{ name "j{i}" }}\n' for i in range(10**6))
                    + "] }\nHumanoid { humanoidBody [ USE HR ] joints [ USE HR ] }\n")
    _refused(_check(path), "joints.wrl", f"more than {MAX_EXPANDED_NODES} nodes")


@pytest.mark.parametrize("rel", ["drumtutor/core/hanim/drummer/drummer.wrl",
                                 "../shared/testdata/hanim/nancy_h-anim.wrl",
                                 "../shared/testdata/hanim/dork-proto.wrl"])
def test_real_humanoids_are_far_below_the_limit(rel):
    path = ROOT / rel
    if not path.exists():
        pytest.skip(f"{rel} is absent")
    n = expanded_nodes(load_vrml(path).roots)
    assert 100 < n < MAX_EXPANDED_NODES / 10
