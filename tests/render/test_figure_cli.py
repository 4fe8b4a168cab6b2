"""``--drummer FILE.wrl`` on snapshot and render-video: the other figure is drawn playing."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from drumtutor.cli import main

ROOT = Path(__file__).resolve().parents[2]
SONG = ROOT / "songs" / "rock-beat.toml"
NANCY = ROOT.parent / "shared" / "testdata" / "hanim" / "nancy_h-anim.wrl"


@pytest.fixture
def nancy():
    if not NANCY.is_file():
        pytest.skip("nancy absent")
    return str(NANCY)


def test_snapshot_draws_the_other_figure(tmp_path, gl_ctx, nancy):
    a, b = tmp_path / "default.png", tmp_path / "nancy.png"
    common = ["--at", "0.6", "--size", "160x90", "--camera", "left", "--msaa", "0"]
    assert main(["snapshot", str(SONG), "-o", str(a), *common]) == 0
    assert main(["snapshot", str(SONG), "-o", str(b), *common, "--drummer", nancy]) == 0
    pa = np.asarray(Image.open(a)).astype(int)
    pb = np.asarray(Image.open(b)).astype(int)
    # nancy's red shirt is where the default drummer's blue one was.
    red = (pb[..., 0] > 150) & (pb[..., 1] < 80) & (pb[..., 2] < 80)
    red_before = (pa[..., 0] > 150) & (pa[..., 1] < 80) & (pa[..., 2] < 80)
    assert np.abs(pa - pb).mean() > 1.0
    assert red.sum() > red_before.sum()


def test_render_video_with_the_other_figure(tmp_path, gl_ctx, nancy):
    out = tmp_path / "n.gif"
    assert main(["render-video", str(SONG), "-o", str(out), "--seconds", "0.2", "--fps", "15",
                 "--size", "96x54", "--drummer", nancy]) == 0
    assert Image.open(out).n_frames == 3


def test_snapshot_refuses_a_figure_without_arms(tmp_path, capsys):
    from drumtutor.core.hanim.synthetic import write_full_humanoid

    path = write_full_humanoid(tmp_path / "f", omit=("l_shoulder", "r_shoulder"))
    assert main(["snapshot", str(SONG), "-o", str(tmp_path / "x.png"), "--drummer",
                 str(path)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "humanoid: no l_shoulder joint" in err[0]
    assert not (tmp_path / "x.png").exists()
