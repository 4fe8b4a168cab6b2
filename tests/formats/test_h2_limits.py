"""Hydrogen files past what a song or a kit holds are refused in one line before the work
(a kit of 20,000 instruments took 106 s; a pattern of 1,000 notes played 20,000 times,
1.9 GB)."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from drumtutor.core.formats import h2kit, h2song
from drumtutor.core.formats.h2common import MAX_H2_INSTRUMENTS, HydrogenError
from tests.conftest import ROOT
from tests.formats.test_hydrogen import small_kit


def test_a_kit_of_twenty_thousand_instruments(tmp_path):
    folder = tmp_path / "Huge"
    folder.mkdir()
    one = ("<instrument><id>{i}</id><name>Snare {i}</name><volume>0.8</volume>"
           "<layer><filename>s.wav</filename><min>0</min><max>1</max></layer></instrument>")
    (folder / "drumkit.xml").write_text(
        '<?xml version="1.0"?><drumkit_info xmlns="http://www.hydrogen-music.org/drumkit">'
        "<name>Huge</name><instrumentList>"
        + "".join(one.format(i=i) for i in range(20_000)) + "</instrumentList></drumkit_info>")
    with pytest.raises(HydrogenError, match=f"20000 instruments \\(at most {MAX_H2_INSTRUMENTS}\\)"):
        h2kit.read(folder / "drumkit.xml")


def test_a_pattern_played_twenty_thousand_times(tmp_path):
    small_kit(tmp_path / "kits" / "Tiny")
    notes = "".join(f"<note><position>{p % 192}</position><velocity>0.8</velocity>"
                    f"<instrument>0</instrument></note>" for p in range(1000))
    pattern = (f"<pattern><name>A</name><size>192</size><denominator>4</denominator>"
               f"<noteList>{notes}</noteList></pattern>")
    kit_xml = (tmp_path / "kits" / "Tiny" / "drumkit.xml").read_text()
    inst = kit_xml[kit_xml.index("<instrumentList>"):kit_xml.index("</instrumentList>") + 17]
    inst = inst.replace("<name>", "<drumkit>Tiny</drumkit><name>", 1)

    def song(groups: int):
        path = tmp_path / f"s{groups}.h2song"
        path.write_text("<song><version>1.2.0</version><bpm>96</bpm><name>s</name>"
                        f"{inst}<patternList>{pattern}</patternList><patternSequence>"
                        + "<group><patternID>A</patternID></group>" * groups
                        + "</patternSequence></song>")
        return path

    env = {"DRUMTUTOR_HYDROGEN_KITS": str(tmp_path / "kits")}
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv(*next(iter(env.items())))
        with pytest.raises(HydrogenError, match="20000 columns"):
            h2song.read(song(20_000))
        with pytest.raises(HydrogenError, match="plays 30000 notes"):
            h2song.read(song(30))
    out = tmp_path / "out.toml"
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", str(song(20_000)), "-o",
                        str(out)], cwd=ROOT, capture_output=True, text=True, check=False,
                       timeout=120, env={**os.environ, **env})
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and "columns" in r.stderr
    assert not out.exists()
