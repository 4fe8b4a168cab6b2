"""drumtutor.core.compiled.aot: the live stream's mixer and the sixel encoder compiled ahead of time give the
numpy twins' (and so the numba kernels') samples and bytes bit for bit, and with them the
live stream never loads numba."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

from drumtutor.core.audio.mixer import Mixer
from drumtutor.core.compiled import aot
from drumtutor.core.render.encode import sixel, sixel_np
from tests.audio.test_npmix import ROOT, busy_bank, mixed_in_blocks

needs_compiler = pytest.mark.skipif(shutil.which("cc") is None and shutil.which("gcc") is None,
                                    reason="no C compiler: the kernel cannot be built here")


@pytest.fixture(scope="module")
def compiled(tmp_path_factory):
    """The compiled kernels by name: the module ``make setup`` built in this checkout, or
    one built now (~40 s) when it is not there."""
    if aot.kernel("mix_block") is not None:
        return {k: aot.kernel(k) for k in aot.KERNELS}
    if shutil.which("cc") is None and shutil.which("gcc") is None:
        pytest.skip("no C compiler: the kernels cannot be built here")
    path = aot.build(tmp_path_factory.mktemp("aot"))
    assert path.name.startswith(aot.module_name())
    return aot.load(path)


def test_the_kernel_built_ahead_of_time_mixes_the_same_samples(compiled, monkeypatch):
    assert sorted(compiled) == sorted(aot.KERNELS)
    monkeypatch.setattr(aot, "_loaded", dict(compiled))
    for seed in (3, 11):  # steals, chokes, shortened fades, more strokes than slots
        b, strokes = busy_bank(seed)
        ev = b.events(strokes)
        want = Mixer(b, engine="numpy").render(ev)
        assert np.array_equal(Mixer(b, engine="auto").render(ev), want)
        # block by block, irregular blocks, the state carried
        assert np.array_equal(mixed_in_blocks(Mixer(b, engine="auto"), ev, len(want), seed),
                              want)
    rng = np.random.default_rng(5)
    frames = [(rng.integers(0, 256, (h, w)) % k).astype(np.uint8)  # at most 255 colours
              for h, w, k in ((1, 1, 255), (7, 13, 3), (60, 97, 255), (361, 640, 40))]
    frames.append(np.zeros((0, 4), np.uint8))
    for idx in frames:
        assert sixel._bands_compiled(idx, compiled["sixel_bands"]) == sixel_np.encode_bands(idx)


def test_a_new_build_replaces_the_modules_of_other_sources(tmp_path):
    folder = tmp_path / "core"
    folder.mkdir()
    stale = folder / "_aot_0123456789abcdef.cpython-311-x86_64-linux-gnu.so"
    stale.write_bytes(b"old")
    (folder / "kernel.py").write_text("# not a module of ours\n")
    built = tmp_path / "build" / (aot.module_name() + ".cpython-311-x86_64-linux-gnu.so")
    built.parent.mkdir()
    built.write_bytes(b"new")
    target = aot.install(built, folder)
    assert target == folder / built.name and target.read_bytes() == b"new"
    assert {p.name for p in folder.iterdir()} == {"kernel.py", built.name}
    built.parent.joinpath(built.name).write_bytes(b"newer")  # built again: replaced in place
    assert aot.install(built, folder).read_bytes() == b"newer"
    assert {p.name for p in folder.iterdir()} == {"kernel.py", built.name}


def test_a_call_with_other_argument_types_goes_to_numba_not_the_compiled_code(compiled):
    fk_all = compiled["fk_all"]
    parent = np.array([-1, 0, 1], np.int32)
    offset = np.array([[0, 0, 0], [0, 0.5, 0], [0, 0.3, 0.1]], np.float64)
    angles = np.array([[0.1, 0.2, 0.3], [0.3, -0.2, 0.1], [0.0, 0.4, -0.5]])
    eye, zero = np.eye(3), np.zeros(3)
    pos, rot = np.empty((3, 3)), np.empty((3, 3, 3))
    assert fk_all.mismatch((parent, offset, angles, eye, zero, pos, rot)) is None
    fk_all(parent, offset, angles, eye, zero, pos, rot)
    want_pos, want_rot = pos.copy(), rot.copy()
    # float32 offsets, a strided angle array, int64 parents: each would be read as garbage
    # by the compiled function (or crash it); each goes to numba, with the same numbers.
    for bad in ((parent, offset.astype(np.float32), angles),
                (parent, offset, np.asfortranarray(angles)),
                (parent.astype(np.int64), offset, angles)):
        why = fk_all.mismatch((*bad, eye, zero, pos, rot))
        assert why and why.startswith("argument ")
    fk_all._warned = False
    pos2, rot2 = np.empty((3, 3)), np.empty((3, 3, 3))
    with pytest.warns(RuntimeWarning, match="fk_all called with argument 1 is float32"):
        fk_all(parent, offset.astype(np.float32), angles, eye, zero, pos2, rot2)
    assert np.allclose(pos2, want_pos, atol=1e-6) and np.allclose(rot2, want_rot, atol=1e-6)
    assert compiled["solve_frames"].mismatch((1, 2)) == "2 arguments, not 30"
    assert compiled["group_max"].mismatch((True,) * 5) == "argument 0 is bool, not float32[2d]"


def test_the_ik_compiled_ahead_of_time_builds_numbas_performance(compiled, monkeypatch):
    """Sticking, seat, arms, feet, repairs and the collision check: the same numbers from
    the compiled kernels as from numba's, array for array."""
    from drumtutor.core.compiled import lazyjit
    from drumtutor.core.motion.check import check_performance
    from drumtutor.core.motion.performance import Performance
    from drumtutor.core.motion.plan import planned_strokes
    from drumtutor.core.song.files import load_song
    from tests.motion.test_cached import _assert_same

    monkeypatch.setenv("DRUMTUTOR_CACHE", "off")
    song, kit = load_song(ROOT / "songs" / "tom-fill.toml")
    monkeypatch.setattr(aot, "_loaded", dict(compiled))
    strokes = planned_strokes(kit, song)
    ours = Performance.build(kit, song, song.tempo)
    our_check = check_performance(ours)
    monkeypatch.setattr(aot, "_loaded", {k: None for k in aot.KERNELS})
    lazyjit.materialize()
    assert planned_strokes(kit, song) == strokes
    theirs = Performance.build(kit, song, song.tempo)
    _assert_same(ours, theirs)
    assert check_performance(theirs) == our_check


def test_a_kernel_built_for_another_source_is_not_used(tmp_path, monkeypatch):
    monkeypatch.setattr(aot, "HERE", tmp_path)
    monkeypatch.setattr(aot, "CORE", tmp_path)
    monkeypatch.setattr(aot, "_loaded", {})
    for name in aot.SOURCES:
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(ROOT / "drumtutor" / "core" / name, tmp_path / name)
    before = aot.module_name()
    edited = tmp_path / "audio" / "kernel.py"
    edited.write_text(edited.read_text() + "\n# edited\n")
    assert aot.module_name() != before  # an edit names another module
    (tmp_path / (before + ".cpython-311-x86_64-linux-gnu.so")).write_bytes(b"stale")
    assert aot.kernel("mix_block") is None  # nothing for this source: numba then
    assert aot.kernel("sixel_bands") is None


def _run_without_numba(code: str) -> None:
    """``code`` in a fresh interpreter of this checkout, which must not import numba (a
    kernel's call with other argument types would, and warn: an error here)."""
    if aot.kernel("mix_block") is None:
        pytest.skip("make setup has not built the kernels in this checkout")
    code += "\nimport sys\nassert 'numba' not in sys.modules, 'numba loaded'\n"
    r = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-c", code], cwd=ROOT,
                       capture_output=True, text=True, check=False, timeout=300,
                       env={**os.environ, "DRUMTUTOR_AUDIO": "null", "DRUMTUTOR_CACHE": "off"})
    assert r.returncode == 0, r.stderr


def test_the_live_stream_plays_without_numba_once_built():
    code = (
        "import sys\n"
        "from drumtutor.core.song.files import load_song\n"
        "from drumtutor.core.audio.transport import Transport\n"
        f"song, kit = load_song({str(ROOT / 'songs' / 'rock-beat.toml')!r})\n"
        "import time\n"
        "tr = Transport.for_song(kit, song)\n"  # the device (miniaudio's null one here)
        "tr.play(0.0)\n"
        "time.sleep(1.5)\n"
        "tr.stop()\n"
        "time.sleep(0.2)\n"
        "handed, error = tr.output.frames_handed(), tr.output.error\n"
        "tr.close()\n"
        "assert error is None, error\n"
        "assert handed > 44100, handed\n"
        "import numpy as np\n"
        "from drumtutor.core.render.encode import sixel\n"
        "img = (np.arange(36 * 40 * 3) % 251).astype(np.uint8).reshape(36, 40, 3)\n"
        "assert sixel.encode(img).startswith('\\x1bPq')\n")  # a frame of the view
    _run_without_numba(code)


def test_every_song_s_drummer_is_built_and_checked_without_numba_once_built():
    """What the app's IK child does for a song not seen before: the sticking, the
    performance and its check, on the shipped songs, all through the compiled kernels."""
    _run_without_numba(
        "from pathlib import Path\n"
        "from drumtutor.core.motion.check import check_performance\n"
        "from drumtutor.core.motion.performance import Performance\n"
        "from drumtutor.core.motion.plan import planned_strokes\n"
        "from drumtutor.core.song.files import load_song\n"
        f"for path in sorted(Path({str(ROOT / 'songs')!r}).glob('*.toml')):\n"
        "    song, kit = load_song(path)\n"
        "    assert planned_strokes(kit, song)\n"
        "    check_performance(Performance.build(kit, song, song.tempo))\n")
