"""Any H-Anim figure as the drummer (issue 9, item 6): the shared test figures and
synthetic ones of other sizes and joint sets are fitted, seated and play every demo; a
figure that cannot drum is refused with one line."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drumtutor.cli import main
from drumtutor.core.base.errors import HanimError
from drumtutor.core.hanim.synthetic import write_full_humanoid
from drumtutor.core.motion.check import check_performance
from drumtutor.core.motion.figure import default_figure, load_figure
from drumtutor.core.motion.performance import Performance
from drumtutor.core.motion.rig import DrummerRig
from drumtutor.core.song.files import load_song

ROOT = Path(__file__).resolve().parents[2]
HANIM = ROOT.parent / "shared" / "testdata" / "hanim"
SONGS = sorted((ROOT / "songs").glob("*.toml"))


def _shared(name: str) -> Path:
    p = HANIM / name
    if not p.is_file():
        pytest.skip(f"test data {p} absent")
    return p


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """Two synthetic figures without limits: 1.55 m with all 94 joints, 1.95 m without
    the face (87 joints)."""
    base = tmp_path_factory.mktemp("figures")
    return {
        "s155": write_full_humanoid(base / "s155", height=1.55, limits=False),
        "s195": write_full_humanoid(base / "s195", height=1.95, limits=False, face=False),
    }


def _figure_path(which: str, synthetic) -> Path:
    if which == "nancy":
        return _shared("nancy_h-anim.wrl")
    if which == "dork":
        return _shared("dork-proto.wrl")
    return synthetic[which]


FIGURES = ["nancy", "dork", "s155", "s195"]


@pytest.mark.parametrize("which", FIGURES)
def test_every_demo_is_played_by_the_figure(which, synthetic):
    fig = load_figure(_figure_path(which, synthetic))
    for song_path in SONGS:
        song, kit = load_song(song_path)
        perf = Performance.build(kit, song, figure=fig)
        _, summary = check_performance(perf)
        where = f"{which} on {song_path.name}"
        assert summary["unreachable"] == 0, where
        assert summary["max_tip_error_m"] < 0.001, where
        assert summary["max_toe_error_m"] < 0.01, where
        assert summary["limit_violations"] == 0, where
        assert summary["strokes"] == len(perf.strokes) > 0


def test_the_figures_differ_in_size_and_joints(synthetic):
    small, tall = load_figure(synthetic["s155"]), load_figure(synthetic["s195"])
    assert len(small.humanoid.joints) == 94 and len(tall.humanoid.joints) == 87
    assert tall.leg_length / small.leg_length == pytest.approx(1.95 / 1.55, rel=1e-3)
    _, kit = load_song(SONGS[0])
    hs, ps = small.throne(kit)
    ht, pt = tall.throne(kit)
    # The taller figure sits higher and farther from the pedals.
    assert hs < kit.throne_height < ht and pt[2] < ps[2]


def test_default_drummer_is_unchanged(default_kit):
    fig = default_figure()
    h, pos = fig.throne(default_kit)
    assert h == default_kit.throne_height and tuple(pos) == tuple(default_kit.throne_position)
    assert fig.fit_kit(default_kit) is default_kit
    a, b = DrummerRig.for_kit(default_kit), DrummerRig.for_kit(default_kit, fig)
    assert np.array_equal(a.seated, b.seated) and a.foot_press == b.foot_press
    assert a.foot_press_leg == {}


def test_nancy_is_fitted_with_human_limits_and_sticks():
    fig = load_figure(_shared("nancy_h-anim.wrl"))
    sk = fig.skel
    # Nancy has one lumbar joint: it takes the role (and the whole back's range).
    assert fig.source_name("vl5") == "vl1" and not sk.has_joint("vt6")
    base = default_figure().skel
    lo = sum(base.llimit[base.index(n)] for n in ("vl5", "vt6", "vt1"))
    assert np.allclose(sk.llimit[sk.index("vl5")], lo)
    assert np.all(np.isfinite(sk.llimit)[1:]) and np.all(np.isfinite(sk.ulimit)[1:])
    for name in ("l_elbow", "r_knee", "l_shoulder"):
        assert np.array_equal(sk.llimit[sk.index(name)], base.llimit[base.index(name)])
    for s in "lr":
        j, tip = sk.site(f"{s}_stick_tip")
        _, butt = sk.site(f"{s}_stick_butt")
        assert sk.names[j] == f"{s}_wrist"
        assert np.linalg.norm(tip - butt) == pytest.approx(0.41)
        assert fig.humanoid.segment(f"{s}_stick").meshes  # drawn, too


def test_dork_gets_a_neck_and_presses_with_its_foot_joint():
    fig = load_figure(_shared("dork-proto.wrl"))
    assert "vc4" in fig.fit.virtual  # its shoulders hang from vc7: the head turns alone
    assert fig.source_name("vt1") == "vc7"
    # Its "ankle" sits 20 cm up the shank; the midtarsal joint bends the foot.
    assert fig.source_name("l_ankle") == "l_midtarsal"
    ankle = fig.humanoid.joint("l_ankle")
    assert ankle.center[1] < 0.1


@pytest.mark.parametrize("omit, words", [
    (("l_shoulder",), "no l_shoulder joint: a drummer needs two arms"),
    (("r_wrist",), "no r_wrist joint"),
    (("r_knee",), "no r_knee joint: a drummer needs two legs"),
])
def test_a_figure_that_cannot_drum_is_refused(tmp_path, omit, words, capsys):
    path = write_full_humanoid(tmp_path / "f", omit=omit)
    with pytest.raises(HanimError, match=words):
        load_figure(path)
    song = str(SONGS[0])
    assert main(["check-motion", song, "--drummer", str(path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"drumtutor: {path}: humanoid: ")
    assert words in err[0]


def test_drummer_option_bad_files(tmp_path, capsys):
    song = str(SONGS[0])
    assert main(["check-motion", song, "--drummer", str(tmp_path / "none.wrl")]) == 1
    assert "none.wrl: no such file" in capsys.readouterr().err
    bad = tmp_path / "bad.wrl"
    bad.write_text("#VRML V2.0 utf8\nTransform { children [ \n")
    assert main(["check-motion", song, "--drummer", str(bad)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(bad) in err[0]


def test_check_motion_with_a_figure_reports_it_plays(capsys):
    nancy = _shared("nancy_h-anim.wrl")
    assert main(["check-motion", str(SONGS[0]), "--drummer", str(nancy), "--json"]) == 0
    import json

    data = json.loads(capsys.readouterr().out)
    assert data["summary"]["unreachable"] == 0


def test_app_refuses_a_bad_figure_before_opening(tmp_path, capsys):
    path = write_full_humanoid(tmp_path / "f", omit=("r_shoulder",))
    assert main([str(SONGS[0]), "--drummer", str(path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "humanoid: no r_shoulder joint" in err[0]


def test_app_derives_the_performance_with_the_figure():
    """The app's derive thread builds the performance of the --drummer figure."""
    import threading

    from drumtutor.tui.derive import Deriver, Job

    fig = load_figure(_shared("nancy_h-anim.wrl"))
    song, kit = load_song(SONGS[0])
    got, done = [], threading.Event()
    d = Deriver(lambda r, s: None, lambda r, p: (got.append(p), done.set()), figure=fig,
                debounce_s=0.0)
    try:
        d.submit(Job(1, kit, song))
        assert done.wait(60)
    finally:
        d.stop()
    assert got[0].rig.figure is fig and got[0].rig.skel is fig.skel


def test_a_figure_in_a_t_pose_is_refused(tmp_path):
    """The default limits are about the zero pose's axes: arms held out are refused."""
    from drumtutor.core.hanim.drumming import fit_for_drumming
    from drumtutor.core.hanim.loader import load_humanoid

    h = load_humanoid(write_full_humanoid(tmp_path / "f", limits=False))
    for s, sx in (("l", 1.0), ("r", -1.0)):
        sh = h.joint(f"{s}_shoulder")
        for j in sh.iter():  # swing the whole arm up to horizontal about the shoulder
            d = j.center - sh.center
            j.center = sh.center + np.array([sx * abs(d[1]), 0.0, d[2]])
    with pytest.raises(HanimError, match="points 90 degrees away from straight down"):
        fit_for_drumming(h, "tpose.wrl")
