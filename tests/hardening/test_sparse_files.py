"""A sparse 1 GiB file where a small one belongs (an AIFF sample in a Hydrogen kit, a
GrooveScribe groove) is not read whole: the tester's reads took 1-2 GB."""
from __future__ import annotations

import resource
import subprocess
import sys

from drumtutor.core.formats import h2kit
from tests.conftest import ROOT
from tests.formats.test_hydrogen import small_kit

GiB = 1 << 30


def _sparse(path, size: int = GiB, head: bytes = b"") -> None:
    with open(path, "wb") as fh:
        fh.write(head)
        fh.truncate(size)


def test_a_sparse_aiff_sample_is_left_out_by_its_size(tmp_path):
    xml = small_kit(tmp_path / "Tiny")
    text = xml.read_text().replace("<filename>s.wav</filename>", "<filename>s.aif</filename>")
    xml.write_text(text)
    _sparse(xml.parent / "s.aif", head=b"FORM\x00\x00\x00\x00AIFF")
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    imp = h2kit.read(xml)
    grew_mib = (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before) / 1024
    lines = "\n".join(imp.lines)
    imp.close()
    assert "sample 's.aif' is larger than 64 MiB: layer left out" in lines
    assert grew_mib < 200


def _import_peak(src, out) -> tuple[subprocess.CompletedProcess, float]:
    """``drumtutor import SRC -o OUT`` in a fresh process: its result and peak RSS (MiB)."""
    code = ("import resource, sys\n"
            "from drumtutor.cli import main\n"
            f"rc = main(['import', {str(src)!r}, '-o', {str(out)!r}])\n"
            "peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024\n"
            "print('PEAK', peak)\n"
            "sys.exit(rc)\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True,
                       check=False, timeout=300)
    return r, float(r.stdout.split("PEAK")[1])


def test_a_sparse_groove_file_is_read_a_megabyte_at_most(tmp_path):
    """Against the same import of a small file (what the interpreter, numba and the
    imports take varies from machine to machine): the gigabyte adds next to nothing."""
    small = tmp_path / "small.txt"
    small.write_text("not a groove\n")
    groove = tmp_path / "big.txt"
    _sparse(groove)
    out = tmp_path / "out.toml"
    r0, base = _import_peak(small, out)
    r, peak = _import_peak(groove, out)
    assert r0.returncode == 1 and r.returncode == 1, r.stdout + r.stderr
    assert r.stderr.count("\n") == 1 and "big.txt" in r.stderr
    assert peak - base < 100, (base, peak)  # MiB; reading it whole took 1-2 GB
    assert not out.exists()


def test_a_huge_snapshot_or_motion_export_is_refused_before_the_work(tmp_path):
    """snapshot --size 7680x4320 --msaa 16 took 1.6 GB, export-motion --fps 240 --seconds
    600 1.4 GB: each is refused in one line, nothing written."""
    song = ROOT / "songs" / "rock-beat.toml"
    for args, words in (
            (["snapshot", str(song), "-o", str(tmp_path / "a.png"), "--size", "7680x4320",
              "--msaa", "16"], "million samples"),
            (["export-motion", str(song), "-o", str(tmp_path / "m.json"), "--fps", "240",
              "--seconds", "600"], "144000 frames")):
        r = subprocess.run([sys.executable, "-m", "drumtutor.cli", *args], cwd=ROOT,
                           capture_output=True, text=True, check=False, timeout=300)
        assert r.returncode == 1, r.stdout + r.stderr
        assert r.stderr.count("\n") == 1 and words in r.stderr, r.stderr
    assert list(tmp_path.iterdir()) == []
