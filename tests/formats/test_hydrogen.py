"""Hydrogen drumkits and songs: every drumkit and demo song of Debian's hydrogen-data imports
and plays (skipped where it is not installed); a kit of our own making shows the mapping
exactly; hostile XML is refused in one line; the side-by-side with h2cli is a slow test."""
from __future__ import annotations

import importlib.util
import subprocess
import sys
import wave
from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.audio.mixer import VoiceBank
from drumtutor.core.audio.render import render_to_wav
from drumtutor.core.audio.schedule import Score
from drumtutor.core.formats import h2kit, h2song
from drumtutor.core.formats.h2common import HydrogenError, role_of
from drumtutor.core.kit.files import load_kit, save_kit
from drumtutor.core.song.files import load_song, save_song
from tests.conftest import ROOT

H2 = Path("/usr/share/hydrogen/data")
KITS = sorted((H2 / "drumkits").glob("*/drumkit.xml")) if (H2 / "drumkits").is_dir() else []
SONGS = sorted([*(H2 / "demo_songs").glob("*.h2song"), *(H2 / "drumkits").glob("*/*.h2song")]) \
    if H2.is_dir() else []
NO_DATA = "hydrogen-data is not installed"
# Kits with no drum-kit instrument at all, refused in one line by name instead of becoming
# an empty kit: none now (circAfrique v4's hand drums import as toms, its bells as a cowbell).
NOT_A_DRUM_KIT: set[str] = set()


def write_wav(path: Path, value: float = 0.5, n: int = 32) -> None:
    x = np.zeros(n, "<i2")
    x[0] = round(value * 32767)
    with wave.open(str(path), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(44100)
        w.writeframes(x.tobytes())


def instrument(iid: int, name: str, layers: list[tuple[str, float, float]], group=-1) -> str:
    ly = "".join(f"<layer><filename>{f}</filename><min>{a}</min><max>{b}</max></layer>"
                 for f, a, b in layers)
    return (f"<instrument><id>{iid}</id><name>{name}</name><volume>0.8</volume><gain>1</gain>"
            f"<muteGroup>{group}</muteGroup><instrumentComponent><component_id>0"
            f"</component_id>{ly}</instrumentComponent></instrument>")


def small_kit(folder: Path) -> Path:
    """A Hydrogen kit in the 1.x format: a layered kick, snare and rim, hats in a mute
    group, two toms and a floor tom, ride and bell, two crashes, a splash, a cowbell and a
    hand clap."""
    folder.mkdir(parents=True, exist_ok=True)
    spec = [("Kick", [("k1.wav", 0, 0.5), ("k2.wav", 0.5, 1)]), ("Snare", [("s.wav", 0, 1)]),
            ("Side Stick", [("ss.wav", 0, 1)]), ("Hat Closed", [("hc.wav", 0, 1)]),
            ("Hat Open", [("ho.wav", 0, 1)]), ("Hat Pedal", [("hp.wav", 0, 1)]),
            ("Tom Hi", [("t1.wav", 0, 1)]), ("Tom Mid", [("t2.wav", 0, 1)]),
            ("Floor Tom", [("ft.wav", 0, 1)]), ("Ride", [("r.wav", 0, 1)]),
            ("Ride Bell", [("rb.wav", 0, 1)]), ("Crash", [("c1.wav", 0, 1)]),
            ("Crash 2", [("c2.wav", 0, 1)]), ("Splash", [("sp.wav", 0, 1)]),
            ("Cowbell", [("cb.wav", 0, 1)]), ("Hand Clap", [("hc2.wav", 0, 1)])]
    body = []
    for i, (name, layers) in enumerate(spec):
        for f, _, _ in layers:
            write_wav(folder / f, 0.01 * (i + 1))
        body.append(instrument(i, name, layers, 0 if name.startswith("Hat") else -1))
    (folder / "drumkit.xml").write_text(
        '<?xml version="1.0"?><drumkit_info xmlns="http://www.hydrogen-music.org/drumkit">'
        f"<name>Tiny</name><author>tests</author><license>CC0</license><instrumentList>"
        f"{''.join(body)}</instrumentList></drumkit_info>")
    return folder / "drumkit.xml"


def test_small_kit_maps_every_instrument_by_role(tmp_path):
    imp = h2kit.read(small_kit(tmp_path / "Tiny"))
    kit = imp.kit
    name = {r.id: Path(lv.sound).name for r in kit.hitpoints() for lv in r.hitpoint.levels[:1]}
    assert name["kick/pedal"] == "k1.wav" and name["snare/head"] == "s.wav"
    assert name["snare/rim"] == "ss.wav"
    assert (name["hihat/bow"], name["hihat/edge"], name["hihat/pedal"]) == ("hc.wav", "ho.wav",
                                                                            "hp.wav")
    assert (name["tom1/head"], name["tom2/head"], name["floortom1/head"]) == ("t1.wav", "t2.wav",
                                                                             "ft.wav")
    assert (name["ride/bow"], name["ride/bell"], name["crash1/edge"]) == ("r.wav", "rb.wav",
                                                                         "c1.wav")
    roles = {r.part.role: r.part for r in kit.hitpoints()}
    assert {"crash", "splash", "cowbell"} <= set(roles)
    crash2 = next(r for r in kit.hitpoints() if name.get(r.id) == "c2.wav")
    assert crash2.part.role == "crash" and kit.parent_of(crash2.part.id).type == "cymbal-arm"
    assert next(r for r in kit.hitpoints() if name.get(r.id) == "cb.wav").part.type == "cowbell"
    # Layers -> levels: Hydrogen's 0..0.5 and 0.5..1 become 1..64 and 65..128.
    kick = next(r for r in kit.hitpoints() if r.id == "kick/pedal").hitpoint
    assert [(lv.vmin, lv.vmax) for lv in kick.levels] == [(1, 64), (65, 128)]
    assert kick.force == 80.0
    text = "\n".join(imp.lines)
    assert "Hand Clap (no drum-kit part)" in text
    assert "mute group 0: the hi-hat's own choke" in text
    # Saved: the samples are copied into the kit's own sounds folder; it loads and plays.
    out = tmp_path / "tiny.toml"
    save_kit(kit, out)
    imp.close()
    back = load_kit(out)
    assert sorted(p.name for p in (tmp_path / "tiny-sounds").iterdir())[:2] == ["c1.wav",
                                                                                "c2.wav"]
    assert VoiceBank.from_kit(back, None, 44100).errors == []


def test_h2song_patterns_sequence_tempo_and_off_grid(tmp_path):
    small_kit(tmp_path / "kits" / "Tiny")
    pats = {"A": [(0, 0.8, 0), (24, 0.5, 3), (48, 1.0, 1), (64, 0.6, 6), (72, 0.6, 6),
                  (80, 0.6, 6), (97, 0.7, 0)],  # 16th triplet toms; tick 97 is off the grid
            "B": [(0, 0.9, 11), (0, 0.9, 0), (96, 0.4, 15)]}  # the clap has no part
    xml_p = "".join(
        f"<pattern><name>{n}</name><size>192</size><denominator>4</denominator><noteList>"
        + "".join(f"<note><position>{p}</position><velocity>{v}</velocity><instrument>{i}"
                  f"</instrument></note>" for p, v, i in notes)
        + "</noteList></pattern>" for n, notes in pats.items())
    seq = "".join(f"<group><patternID>{c}</patternID></group>" for c in ("A", "B", "A"))
    kit_xml = (tmp_path / "kits" / "Tiny" / "drumkit.xml").read_text()
    inst = kit_xml[kit_xml.index("<instrumentList>"):kit_xml.index("</instrumentList>") + 17]
    inst = inst.replace("<name>", "<drumkit>Tiny</drumkit><name>", 1)
    song_path = tmp_path / "t.h2song"
    song_path.write_text(f"<song><version>1.2.0</version><bpm>96</bpm><name>Tiny song</name>"
                         f"<humanize_time>0.2</humanize_time>{inst}<patternList>{xml_p}"
                         f"</patternList><patternSequence>{seq}</patternSequence></song>")
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("DRUMTUTOR_HYDROGEN_KITS", str(tmp_path / "kits"))
        song, imp, report = h2song.read(song_path)
    imp.close()
    assert song.tempo == 96 and str(song.meter) == "4/4" and song.title == "Tiny song"
    assert [b.name for b in song.blocks] == ["A", "B", "A"] and song.blocks[0] is song.blocks[2]
    a = song.blocks[0].notes
    assert a[("kick/pedal", 0)].velocity == round(0.8 * 128)
    assert ("hihat/bow", 4) in a and ("snare/head", 8) in a
    # Hydrogen tick 64 = our tick 32 = step 11 - 1/3; 72 = step 12; 80 = step 13 + 1/3.
    toms = sorted((s, n.offset) for (h, s), n in a.items() if h == "tom1/head")
    assert toms == [(11, -1), (12, 0), (13, 1)]
    assert (("kick/pedal", 16) in a) and report.quantisation()[1] > 0  # 97 -> 96, reported
    text = "\n".join(report.lines())
    assert "off the grid" in text and "humanize time 0.2 is not imported" in text
    assert report.notes_in == 2 * 7 + 3 and report.placed + report.reported == report.notes_in
    assert any(i.what == "Hand Clap" for i in report.issues)


def test_role_names():
    assert role_of("Kick (Tama Superstar 22\")") == ("kick", "pedal")
    assert role_of("c3 - bass drum 1") == ("kick", "pedal")
    assert role_of("Kick Stomp") == ("kick", "pedal")
    assert role_of("Sabian Hat Semi-Open") == ("hihat", "half")
    assert role_of("Rim Click (Pearl)") == ("snare", "rim")
    assert role_of("Djembe1 Slap") == (None, "")


@pytest.mark.parametrize("xml,message", [
    (('<?xml version="1.0"?><!DOCTYPE d [<!ENTITY a "aaaa"><!ENTITY b "&a;&a;&a;">]>'
      "<drumkit_info><name>&b;</name></drumkit_info>"), "refused unsafe XML"),
    ("<drumkit_info><name>x</name>", "not readable XML"),
    ("<song/>", "not a Hydrogen drumkit"),
])
def test_hostile_or_broken_xml_is_one_line(tmp_path, xml, message):
    d = tmp_path / "Bad"
    d.mkdir()
    (d / "drumkit.xml").write_text(xml)
    out = tmp_path / "k.toml"
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", str(d), "-o", str(out)],
                       cwd=ROOT, capture_output=True, text=True, check=False)
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and message in r.stderr, r.stderr
    assert not out.exists()


def short_render(kit, song, path: Path) -> np.ndarray:
    bank = VoiceBank.from_kit(kit, song, 44100)
    assert bank.errors == []
    render_to_wav(path, bank, Score.from_song(kit, song))
    with wave.open(str(path)) as w:
        return np.frombuffer(w.readframes(w.getnframes()), "<i2")


@pytest.mark.skipif(not KITS, reason=NO_DATA)
@pytest.mark.parametrize("xml", KITS, ids=lambda p: p.parent.name)
def test_every_hydrogen_kit_imports_and_plays(xml, tmp_path):
    if xml.parent.name in NOT_A_DRUM_KIT:
        with pytest.raises(HydrogenError, match="no instrument of this kit is a drum-kit part"):
            h2kit.read(xml)
        return
    imp = h2kit.read(xml)
    out = tmp_path / "kit.toml"
    save_kit(imp.kit, out)
    imp.close()
    kit = load_kit(out)
    # One stroke on every hitpoint that has a sound, a 1/8 apart: each one sounds.
    from drumtutor.core.song.model import Block, Note, Song

    sounding = [r.id for r in kit.hitpoints() if r.hitpoint.levels]
    assert sounding
    song = Song(title="t", tempo=120.0, blocks=[
        Block(32, notes={(h, 4 * (i % 8)): Note(100)}) for i, h in enumerate(sounding)])
    x = short_render(kit, song, tmp_path / "k.wav").reshape(-1, 2)
    step = round(60 / 120 / 8 * 44100)
    for i, h in enumerate(sounding):
        at = (32 * i + 4 * (i % 8)) * step
        assert np.abs(x[at:at + 2000]).max() > 30, h


@pytest.mark.skipif(not SONGS, reason=NO_DATA)
@pytest.mark.parametrize("path", SONGS, ids=lambda p: p.stem)
def test_every_hydrogen_demo_song_imports_and_plays(path, tmp_path):
    song, imp, report = h2song.read(path)
    assert report.placed + report.reported == report.notes_in > 0
    assert report.placed > 0.75 * report.notes_in
    out = tmp_path / "s.toml"
    save_kit(imp.kit, tmp_path / "s-kit.toml")
    imp.close()
    save_song(song, out, imp.kit)
    back, kit = load_song(out)
    back.blocks = back.blocks[:2]  # two bars are enough to hear it
    x = short_render(kit, back, tmp_path / "s.wav")
    assert np.abs(x).max() > 100


def _bench():
    spec = importlib.util.spec_from_file_location("bench_hydrogen",
                                                  ROOT / "bench" / "bench_hydrogen.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_side_by_side_with_h2cli_every_onset_within_1ms(tmp_path, monkeypatch):
    bench = _bench()
    why = bench.available()
    if why:
        pytest.skip(why)
    c = bench.compare_onsets(tmp_path)
    print(c)
    assert c["ours"] > 100 and c["within_1ms"] == c["ours"]
    # What h2cli plays and we do not is what the import reported (the hand claps).
    monkeypatch.setenv("DRUMTUTOR_HYDROGEN_KITS",
                       str(tmp_path / "home" / ".hydrogen" / "data" / "drumkits"))
    _, imp, report = h2song.read(tmp_path / "impulse.h2song")
    imp.close()
    assert c["h2_unmatched"] <= report.reported


@pytest.mark.skipif(not SONGS, reason=NO_DATA)
def test_the_kit_beside_the_song_is_never_replaced_unasked(tmp_path):
    song = H2 / "demo_songs" / "GM_kit_demo1.h2song"
    out = tmp_path / "demo.toml"
    kit = tmp_path / "demo-kit.toml"
    kit.write_text("the user's own kit")

    def imp(*extra):
        return subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", str(song), "-o",
                               str(out), *extra], cwd=ROOT, capture_output=True, text=True,
                              check=False)
    r = imp()
    assert r.returncode == 1 and "exists" in r.stderr and kit.read_text() == "the user's own kit"
    assert not out.exists()
    r = imp("--force")
    assert r.returncode == 0, r.stderr
    assert load_song(out)[1].name == "GMRockKit"


@pytest.mark.parametrize("pattern,bars,message", [
    ("nope", 1, "names no pattern the song has"),
    ("A", 20001, "20001 columns"),
], ids=["unknown-pattern", "20001-bars"])
def test_a_song_whose_sequence_is_unusable_is_one_line(tmp_path, pattern, bars, message):
    """Found by fuzzing: a sequence of unknown patterns (IndexError) or of 20,001 bars (a
    ValueError of the song builder) ended in a traceback."""
    sequence = f"<group><patternID>{pattern}</patternID></group>" * bars
    xml = ('<?xml version="1.0"?><song><name>s</name><bpm>100</bpm><instrumentList>'
           "<instrument><id>0</id><name>Kick</name></instrument></instrumentList>"
           "<patternList><pattern><name>A</name><size>192</size><noteList><note>"
           "<position>0</position><instrument>0</instrument></note></noteList></pattern>"
           f"</patternList><patternSequence>{sequence}</patternSequence></song>")
    src = tmp_path / "bad.h2song"
    src.write_text(xml)
    out = tmp_path / "s.toml"
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "import", str(src), "-o", str(out),
                        "--kit", str(ROOT / "kits" / "default.toml")],
                       cwd=ROOT, capture_output=True, text=True, check=False, timeout=120)
    assert r.returncode == 1 and r.stderr.count("\n") == 1 and message in r.stderr, r.stderr
    assert "bad.h2song" in r.stderr and not out.exists()


def hand_kit(folder: Path) -> Path:
    """A kit of hand percussion only, named as Debian's circAfrique v4 names its
    instruments: djembe slap / tone / bass, the three dunun heads, a dunun bell, a
    shaker."""
    folder.mkdir(parents=True, exist_ok=True)
    names = ["Djembe1 Slap", "Djembe1 Tone", "Djembe1 Bass", "Kenkeni1 Head Hit",
             "Sangban1 Head Hit", "Dununba1 Head Hit", "Kenkeni1 Bell", "Shaker"]
    body = []
    for i, name in enumerate(names):
        write_wav(folder / f"h{i}.wav", 0.02 * (i + 1))
        body.append(instrument(i, name, [(f"h{i}.wav", 0, 1)]))
    (folder / "drumkit.xml").write_text(
        '<?xml version="1.0"?><drumkit_info xmlns="http://www.hydrogen-music.org/drumkit">'
        f"<name>Hands</name><instrumentList>{''.join(body)}</instrumentList></drumkit_info>")
    return folder / "drumkit.xml"


def test_hand_percussion_becomes_toms_placed_beside_each_other(tmp_path):
    from drumtutor.core.kit import placement

    imp = h2kit.read(hand_kit(tmp_path / "Hands"))
    kit = imp.kit
    toms = [p for p in kit.parts() if p.role in ("rack-tom", "floor-tom")]
    cow = [p for p in kit.parts() if p.role == "cowbell"]
    heads = {imp.hitpoints[str(i)][0] for i in range(6)}
    # Six hand drums: as many drums as there is room for, each a tom of its own; the
    # rest play the nearest (said so); the bell on the cowbell, the shaker not imported.
    assert len(toms) >= 4 and len(heads) == len(toms)
    assert imp.hitpoints["6"][0].startswith(cow[0].id + "/")
    text = "\n".join(imp.lines)
    approx = [line for line in imp.lines if line.startswith("approximated: hand percussion")]
    assert len(approx) == 1 and "Djembe1 Slap -> " in approx[0] and "Kenkeni1 Bell -> a cowbell" \
        in approx[0]
    assert "not imported: Shaker (no drum-kit part)" in text
    new = {p.id for p in kit.parts()} - {"kick", "tomholder1", "tom1", "tom2", "legs1",
                                         "floortom1"}
    assert [o for o in placement.overlaps(kit, 0.0) if new & set(o[:2])] == []
    # The highest (the djembe's slap) on tom1, the lowest (dununba) on the floor tom.
    assert imp.hitpoints["0"][0] == "tom1/head" and imp.hitpoints["5"][0] == "floortom1/head"
    out = tmp_path / "hands.toml"
    save_kit(kit, out)
    imp.close()
    back = load_kit(out)
    from drumtutor.core.song.model import Block, Note, Song

    sounding = [r.id for r in back.hitpoints() if r.hitpoint.levels]
    song = Song(title="t", tempo=120.0, blocks=[
        Block(32, notes={(h, 4 * (i % 8)): Note(100)}) for i, h in enumerate(sounding)])
    x = short_render(back, song, tmp_path / "k.wav").reshape(-1, 2)
    step = round(60 / 120 / 8 * 44100)
    for i, h in enumerate(sounding):
        at = (32 * i + 4 * (i % 8)) * step
        assert np.abs(x[at:at + 2000]).max() > 30, h


def test_more_toms_than_the_default_kit_are_added_where_they_fit(tmp_path):
    folder = tmp_path / "Six"
    folder.mkdir()
    names = ["Kick", "Snare", "Tom 1", "Tom 2", "Tom 3", "Tom 4", "Floor Tom 1", "Floor Tom 2"]
    body = []
    for i, name in enumerate(names):
        write_wav(folder / f"s{i}.wav", 0.02 * (i + 1))
        body.append(instrument(i, name, [(f"s{i}.wav", 0, 1)]))
    (folder / "drumkit.xml").write_text(
        '<?xml version="1.0"?><drumkit_info><name>Six</name><instrumentList>'
        f"{''.join(body)}</instrumentList></drumkit_info>")
    imp = h2kit.read(folder / "drumkit.xml")
    heads = [imp.hitpoints[str(i)][0] for i in range(2, 8)]
    racks = [p for p in imp.kit.parts() if p.role == "rack-tom"]
    floors = [p for p in imp.kit.parts() if p.role == "floor-tom"]
    placed = len(set(heads))
    assert placed >= 5 and len(racks) + len(floors) == placed
    assert len(floors) == 2  # both floor toms, the second on legs of its own
    lost = [line for line in imp.lines if "more than there is room" in line]
    assert len(lost) == 6 - placed
    imp.close()


def test_the_cowbell_hangs_where_the_drummer_reaches_it(tmp_path):
    """Not behind the kick (the kick's own cowbell mount is out of reach): on a clamp on a
    cymbal stand, clear of the other parts, its hitpoint within reach of a shoulder."""
    from drumtutor.core.kit import placement

    imp = h2kit.read(small_kit(tmp_path / "Tiny"))
    kit = imp.kit
    (bell,) = [p for p in kit.parts() if p.role == "cowbell"]
    stand = kit.parent_of(kit.parent_of(bell))
    assert stand.type in ("cymbal-stand", "cymbal-boom-stand")
    assert placement.reachable(kit, f"{bell.id}/body")
    assert [o for o in placement.overlaps(kit, 0.0) if bell.id in o[:2]] == []
    imp.close()
