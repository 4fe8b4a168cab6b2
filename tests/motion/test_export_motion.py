"""``drumtutor export-motion`` (issue 9, item 8): the BVH read back by our own small
reader reproduces the JSON's joint positions; frame counts and times; the stick tip lies
on the hitpoint at an impact frame; bad options give one line."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from drumtutor.cli import main

ROOT = Path(__file__).resolve().parents[2]
SONG = ROOT / "songs" / "rock-beat.toml"
NANCY = ROOT.parent / "shared" / "testdata" / "hanim" / "nancy_h-anim.wrl"


def read_bvh(path: Path) -> dict:
    """A minimal BVH reader: joints (name, parent, offset, channels) in file order, End
    Sites, and the motion rows."""
    tokens = path.read_text().split()
    i = 0
    joints: list[dict] = []
    ends: list[tuple[int, np.ndarray]] = []
    stack: list[int] = []
    assert tokens[0] == "HIERARCHY"
    i = 1
    pending = None
    while tokens[i] != "MOTION":
        t = tokens[i]
        if t in ("ROOT", "JOINT"):
            pending = {"name": tokens[i + 1], "parent": stack[-1] if stack else -1}
            i += 2
        elif t == "End":
            assert tokens[i + 1] == "Site"
            pending = {"end": True, "parent": stack[-1]}
            i += 2
        elif t == "{":
            if pending.get("end"):
                stack.append(-2)
            else:
                joints.append(pending)
                stack.append(len(joints) - 1)
            i += 1
        elif t == "}":
            stack.pop()
            i += 1
        elif t == "OFFSET":
            off = np.array([float(v) for v in tokens[i + 1:i + 4]])
            if pending.get("end"):
                ends.append((pending["parent"], off))
            else:
                pending["offset"] = off
            i += 4
        elif t == "CHANNELS":
            n = int(tokens[i + 1])
            pending["channels"] = tokens[i + 2:i + 2 + n]
            i += 2 + n
        else:
            raise AssertionError(f"unexpected BVH token {t!r}")
    assert tokens[i + 1] == "Frames:" and tokens[i + 3] == "Frame" and tokens[i + 4] == "Time:"
    n_frames = int(tokens[i + 2])
    frame_time = float(tokens[i + 5])
    values = np.array([float(v) for v in tokens[i + 6:]])
    n_ch = sum(len(j["channels"]) for j in joints)
    assert values.size == n_frames * n_ch
    return {"joints": joints, "ends": ends, "frames": n_frames, "frame_time": frame_time,
            "motion": values.reshape(n_frames, n_ch)}


def _axis_rot(axis: str, deg: float) -> np.ndarray:
    a = math.radians(deg)
    c, s = math.cos(a), math.sin(a)
    if axis == "X":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "Y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def bvh_positions(bvh: dict, frame: int) -> np.ndarray:
    """World joint centres of one frame by forward kinematics of the BVH channels (the
    BVH rule: rotations multiply in the order listed, positions add to the offset)."""
    row = bvh["motion"][frame]
    k = 0
    pos = np.zeros((len(bvh["joints"]), 3))
    rot = np.zeros((len(bvh["joints"]), 3, 3))
    for j, jt in enumerate(bvh["joints"]):
        local_t = jt["offset"].copy()
        local_r = np.eye(3)
        for ch in jt["channels"]:
            v = row[k]
            k += 1
            if ch.endswith("position"):
                local_t[{"X": 0, "Y": 1, "Z": 2}[ch[0]]] += v
            else:
                local_r = local_r @ _axis_rot(ch[0], v)
        p = jt["parent"]
        if p < 0:
            pos[j], rot[j] = local_t, local_r
        else:
            pos[j] = pos[p] + rot[p] @ local_t
            rot[j] = rot[p] @ local_r
    return pos, rot


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("export")
    bvh, js = out / "rock.bvh", out / "rock.json"
    common = ["--fps", "40", "--tempo", "120", "--seconds", "4"]
    assert main(["export-motion", str(SONG), "-o", str(bvh), *common]) == 0
    assert main(["export-motion", str(SONG), "-o", str(js), *common]) == 0
    return read_bvh(bvh), json.loads(js.read_text())


def test_bvh_forward_kinematics_matches_the_json(exported):
    bvh, data = exported
    names = [j["name"] for j in bvh["joints"]]
    assert sorted(names) == sorted(data["joints"])
    idx = [data["joints"].index(n) for n in names]
    for f in (0, 37, 80, 159):
        pos, rot = bvh_positions(bvh, f)
        want = np.array(data["frames"][f]["joints"])[idx]
        assert np.abs(pos - want).max() < 0.001, f
        # The End Site on each wrist is its stick tip.
        for side, wrist in (("left", "l_wrist"), ("right", "r_wrist")):
            j = names.index(wrist)
            off = next(o for p, o in bvh["ends"] if p == j)
            tip = pos[j] + rot[j] @ off
            assert np.linalg.norm(tip - data["frames"][f]["sticks"][side]["tip"]) < 0.001


def test_frame_counts_and_times(exported):
    bvh, data = exported
    assert bvh["frames"] == len(data["frames"]) == 160  # 4 s at 40 fps
    assert bvh["frame_time"] == pytest.approx(1 / 40)
    times = [f["time"] for f in data["frames"]]
    assert times[0] == 0 and np.allclose(np.diff(times), 1 / 40)
    assert data["fps"] == 40 and data["tempo"] == 120
    root = bvh["joints"][0]
    assert root["parent"] == -1 and root["channels"][:3] == ["Xposition", "Yposition",
                                                              "Zposition"]
    assert all(j["channels"][-3:] == ["Yrotation", "Xrotation", "Zrotation"]
               for j in bvh["joints"])


def test_stick_tip_on_the_hitpoint_at_impact_frames(exported):
    _, data = exported
    times = np.array([f["time"] for f in data["frames"]])
    hit = 0
    for s in data["strokes"]:
        if s["limb"] not in ("RH", "LH") or s["kind"] != "tip":
            continue
        f = int(np.argmin(np.abs(times - s["time"])))
        if abs(times[f] - s["time"]) > 1e-6:
            continue
        side = "right" if s["limb"] == "RH" else "left"
        tip = np.array(data["frames"][f]["sticks"][side]["tip"])
        assert np.linalg.norm(tip - s["position"]) < 0.001, s
        hit += 1
    assert hit >= 8  # 16ths at 120 BPM fall on every fifth frame at 40 fps


def test_kit_parts_as_shapes(exported):
    _, data = exported
    shapes = {s["part"]: s for s in data["kit_shapes"]}
    snare = next(s for s in data["kit_shapes"] if s["role"] == "snare")
    assert snare["shape"] == "cylinder" and snare["radius"] == pytest.approx(0.1778, abs=0.01)
    assert np.linalg.norm(snare["axis"]) == pytest.approx(1.0, abs=1e-5)
    # The snare's batter head (centre + axis * height / 2) is where its tip hitpoint lies.
    head = np.array(snare["centre"]) + np.array(snare["axis"]) * snare["height"] / 2
    hp = next(s["position"] for s in data["strokes"] if s["hitpoint"].startswith(snare["part"])
              and s["kind"] == "tip")
    assert abs(np.dot(np.array(hp) - head, snare["axis"])) < 0.01
    assert "_throne" in shapes and any(s["shape"] == "capsule" for s in data["kit_shapes"])


@pytest.mark.parametrize("which", ["dork", "synthetic"])
def test_bvh_of_other_figures_matches_their_json(tmp_path, which):
    if which == "dork":
        fig = NANCY.parent / "dork-proto.wrl"
        if not fig.is_file():
            pytest.skip("dork absent")
    else:
        from drumtutor.core.hanim.synthetic import write_full_humanoid

        fig = write_full_humanoid(tmp_path / "s", height=1.6, limits=False)
    bvh_path, js = tmp_path / "m.bvh", tmp_path / "m.json"
    common = ["--drummer", str(fig), "--seconds", "2", "--fps", "12"]
    assert main(["export-motion", str(SONG), "-o", str(bvh_path), *common]) == 0
    assert main(["export-motion", str(SONG), "-o", str(js), *common]) == 0
    bvh, data = read_bvh(bvh_path), json.loads(js.read_text())
    names = [j["name"] for j in bvh["joints"]]
    idx = [data["joints"].index(n) for n in names]
    assert all(np.linalg.norm(j["offset"]) > 0.005 for j in bvh["joints"][1:])
    for f in (0, 11, 23):
        pos, _ = bvh_positions(bvh, f)
        assert np.abs(pos - np.array(data["frames"][f]["joints"])[idx]).max() < 0.001


def test_export_with_another_figure(tmp_path):
    if not NANCY.is_file():
        pytest.skip("nancy absent")
    out = tmp_path / "n.bvh"
    assert main(["export-motion", str(SONG), "-o", str(out), "--drummer", str(NANCY),
                 "--seconds", "1", "--fps", "10"]) == 0
    bvh = read_bvh(out)
    names = [j["name"] for j in bvh["joints"]]
    assert "vl1" in names and "vt6" not in names  # nancy's own spine joint name
    assert bvh["frames"] == 10


@pytest.mark.parametrize("args, words", [
    (["-o", "x.txt"], ".bvh or .json"),
    (["-o", "x.bvh", "--fps", "0"], "--fps 0: must be 1..240"),
    (["-o", "x.bvh", "--seconds", "-2"], "--seconds -2: must be positive"),
    (["-o", "x.json", "--tempo", "500"], "--tempo 500: must be 1..200"),
    (["-o", "nowhere/x.bvh"], "the folder nowhere does not exist"),
    (["-o", "x.bvh", "--drummer", "none.wrl"], "none.wrl: no such file"),
])
def test_bad_options_are_one_line(tmp_path, capsys, monkeypatch, args, words):
    monkeypatch.chdir(tmp_path)
    assert main(["export-motion", str(SONG), *args]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]
    assert not list(tmp_path.iterdir())  # nothing written
