"""Kit and song files: round trips, atomic saves, and broken files with one-line errors."""
from __future__ import annotations

import copy
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from drumtutor.core.kit.files import KitFileError, kit_to_toml, load_kit, load_kit_report, save_kit
from drumtutor.core.kit.ops import mirror_kit
from drumtutor.core.song.files import SongFileError, load_song, save_song, song_to_toml

ROOT = Path(__file__).resolve().parents[2]
KIT = ROOT / "kits" / "default.toml"


def drumtutor(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "drumtutor.cli", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd or ROOT, timeout=120, check=False)


def _strip_paths(kit):
    k = copy.deepcopy(kit)
    k.path = None
    return k


def test_kit_round_trip(tmp_path, default_kit):
    out = tmp_path / "mine.toml"
    save_kit(copy.deepcopy(default_kit), out)
    again = load_kit(out)
    assert _strip_paths(again) == _strip_paths(default_kit)
    # Sounds were copied into the kit's own folder.
    assert (tmp_path / "mine-sounds").is_dir()
    names = {lv.sound for r in again.hitpoints() for lv in r.hitpoint.levels}
    assert all((tmp_path / "mine-sounds" / n).is_file() for n in names)
    # Saving again writes the same text.
    assert kit_to_toml(again) == out.read_text()


def test_song_round_trip_and_portable(tmp_path, rock_song):
    song, kit = rock_song
    out = tmp_path / "rock.toml"
    save_song(song, out, kit)
    s2, _ = load_song(out)
    assert s2.blocks == song.blocks and s2.tempo == song.tempo and s2.meter == song.meter
    text = out.read_text().splitlines()
    assert text[:5] == ["format_version = 2", 'title = "Rock beat"',
                        'kit = "drumtutor:kits/default.toml"', 'meter = "4/4"',
                        "tempo = 100"]
    port = tmp_path / "away" / "rock.toml"
    port.parent.mkdir()
    save_song(song, port, kit, portable=True)
    assert (port.parent / "rock-kit.toml").is_file()
    assert (port.parent / "rock-kit-sounds").is_dir()
    s3, k3 = load_song(port)
    assert s3.blocks == song.blocks and _strip_paths(k3) == _strip_paths(kit)
    # Portable means portable: it survives its folder moving.
    moved = tmp_path / "moved"
    shutil.move(port.parent, moved)
    assert load_song(moved / "rock.toml")[0].blocks == song.blocks


def test_every_demo_song_round_trips(tmp_path):
    for f in sorted((ROOT / "songs").glob("*.toml")):
        song, kit = load_song(f)
        assert song_to_toml(song, kit) == f.read_text(), f.name


def test_atomic_save_keeps_the_old_file(tmp_path, default_kit, monkeypatch):
    out = tmp_path / "k.toml"
    save_kit(copy.deepcopy(default_kit), out)
    good = out.read_text()
    kit = load_kit(out)
    kit.name = "changed"

    def boom(*a, **k):
        raise OSError("disk full")

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(OSError):
        save_kit(kit, out)
    assert out.read_text() == good
    assert not [p for p in tmp_path.iterdir() if p.name.endswith(".tmp")]


def test_missing_sound_is_a_warning_not_a_crash(tmp_path, default_kit):
    out = tmp_path / "k.toml"
    save_kit(copy.deepcopy(default_kit), out)
    (tmp_path / "k-sounds" / "snare-head-2.wav").unlink()
    report = load_kit_report(out)
    assert any("snare-head-2.wav" in str(w) for w in report.warnings)
    assert "snare/head" in report.kit.hitpoint_ids()


def test_mirror_cli_writes_kit_with_sounds(tmp_path):
    out = tmp_path / "lefty.toml"
    r = drumtutor("mirror", KIT, "-o", out)
    assert r.returncode == 0, r.stderr
    lefty = load_kit(out)
    ref = mirror_kit(load_kit(KIT))
    for hid in ref.hitpoint_ids():
        assert lefty.hitpoint_world(hid) == pytest.approx(ref.hitpoint_world(hid))
    assert (tmp_path / "lefty-sounds").is_dir()
    assert drumtutor("check", out).returncode == 0


def test_check_accepts_the_shipped_files():
    files = [KIT, *sorted((ROOT / "songs").glob("*.toml"))]
    assert len(files) >= 7
    r = drumtutor("check", *files)
    assert r.returncode == 0, r.stdout + r.stderr
    assert r.stdout.count(": ok:") == len(files)


# ---- broken files -------------------------------------------------------------------------

GOOD_SONG = """format_version = 1
title = "t"
kit = "{kit}"
meter = "4/4"
tempo = 100

[[blocks]]
length = 32
[blocks.notes]
"snare/head" = ["8:100"]
"""


def _song(tmp_path, text, name="bad.toml"):
    p = tmp_path / name
    p.write_text(text.replace("{kit}", KIT.as_posix()))
    return p


def _kit(tmp_path, old, new, name="badkit.toml"):
    text = KIT.read_text()
    assert old in text
    p = tmp_path / name
    p.write_text(text.replace(old, new, 1))
    return p


BROKEN_SONGS = [
    # (what, change to the good song, expected where, expected message)
    ("bad TOML", lambda s: s.replace('tempo = 100', 'tempo = '), "line 5, column", "invalid TOML"),
    ("unknown key", lambda s: s.replace('tempo = 100', 'tempo = 100\ncolour = "red"'),
     "colour", "unknown key"),
    ("wrong type", lambda s: s.replace('tempo = 100', 'tempo = "fast"'), "tempo",
     "must be a number"),
    ("tempo out of range", lambda s: s.replace('tempo = 100', 'tempo = 250'), "tempo",
     "out of range"),
    ("velocity out of range", lambda s: s.replace('"8:100"', '"8:200"'),
     'blocks[0].notes."snare/head"[0]', "velocity 200"),
    ("offset in 3/4", lambda s: s.replace('"4/4"', '"3/4"').replace("length = 32", "length = 24")
     .replace('"8:100"', '"8+:100"'), 'blocks[0].notes."snare/head"[0]', "not in 3/4"),
    ("note on a missing hitpoint", lambda s: s.replace('"snare/head"', '"tom9/head"'),
     'blocks[0].notes."tom9/head"', "no hitpoint tom9/head"),
    ("missing kit", lambda s: s.replace("{kit}", "nowhere/none.toml"), "kit",
     "kit not found: looked for"),
    ("block too long", lambda s: s.replace("length = 32", "length = 40"), "blocks[0].length",
     "out of range"),
    ("unplayable", lambda s: s.replace('"snare/head" = ["8:100"]',
     '"snare/head" = ["8:100"]\n"snare/rim" = ["8:90"]'), "blocks[0].notes (step 8)",
     "same drum"),
    ("bad note syntax", lambda s: s.replace('"8:100"', '"eight"'),
     'blocks[0].notes."snare/head"[0]', "is not a note"),
    ("unsupported meter", lambda s: s.replace('"4/4"', '"11/8"'), "meter", "not supported"),
]


@pytest.mark.parametrize("what,change,where,message", BROKEN_SONGS, ids=[b[0] for b in BROKEN_SONGS])
def test_broken_song_gives_one_line_error(tmp_path, what, change, where, message):
    p = _song(tmp_path, change(GOOD_SONG))
    with pytest.raises(SongFileError) as exc:
        load_song(p)
    line = str(exc.value)
    assert "\n" not in line and line.startswith(str(p)) and where in line and message in line
    r = drumtutor("check", p)
    assert r.returncode == 1
    assert where in r.stdout and message in r.stdout and "Traceback" not in r.stderr


BROKEN_KITS = [
    ("duplicate ids", 'id = "tom2"', 'id = "tom1"', "parts[3].id", "already used"),
    ("unknown part type", 'type = "ride"', 'type = "gong"', "parts[11].type", "unknown part type"),
    ("child not allowed", 'type = "snare"\nparent = "snarestand"', 'type = "snare"\nparent = "kick"',
     "parts[5].type", "cannot be added to kick"),
    ("out-of-range move", "position = [0.0, 0.15, 0.0]", "position = [0.0, 0.9, 0.0]",
     "parts[5].position", "outside"),
    ("unknown key", 'name = "default"', 'name = "default"\nowner = "me"', "owner", "unknown key"),
    ("bad hitpoint kind", 'kind = "right-foot"', 'kind = "elbow"', "parts[0].hitpoints[0].kind",
     "must be one of"),
    ("bad velocity range", "velocity = [1, 50]", "velocity = [60, 50]",
     "parts[0].hitpoints[0].levels[0].velocity", "min <= max"),
    ("priority out of range", "priority = 3", "priority = 7", "priority", "out of range"),
]


@pytest.mark.parametrize("what,old,new,where,message", BROKEN_KITS, ids=[b[0] for b in BROKEN_KITS])
def test_broken_kit_gives_one_line_error(tmp_path, what, old, new, where, message):
    p = _kit(tmp_path, old, new)
    with pytest.raises(KitFileError) as exc:
        load_kit(p)
    line = str(exc.value)
    assert "\n" not in line and where in line and message in line, line
    r = drumtutor("check", p)
    assert r.returncode == 1 and where in r.stdout and message in r.stdout


def test_check_reports_every_problem_of_a_file(tmp_path):
    text = GOOD_SONG.replace("tempo = 100", "tempo = 900\nfoo = 1").replace('"8:100"', '"99:100"')
    r = drumtutor("check", _song(tmp_path, text))
    lines = [x for x in r.stdout.splitlines() if x.strip()]
    assert r.returncode == 1 and len(lines) == 3


def test_song_with_a_broken_kit_names_the_kit(tmp_path):
    kit = _kit(tmp_path, 'type = "ride"', 'type = "gong"')
    p = _song(tmp_path, GOOD_SONG.replace("{kit}", kit.as_posix()))
    with pytest.raises(SongFileError, match="its kit has problems.*badkit.toml"):
        load_song(p)


def test_cli_usage_and_help():
    r = drumtutor("--help")
    assert r.returncode == 0
    for sub in ("check", "mirror", "timeline"):
        assert sub in r.stdout
    assert drumtutor("check").returncode == 2
    # A song file that does not exist yet is a new song (the app writes it on ctrl+s);
    # one in a missing folder, or not a .toml name, is refused in one line.
    r = drumtutor("nonexistent-file.toml")
    assert r.returncode == 0 and "song: nonexistent file" in r.stdout
    assert not (ROOT / "nonexistent-file.toml").exists()
    r = drumtutor("no-such-folder/x.toml")
    assert r.returncode == 1 and "does not exist" in r.stderr and "Traceback" not in r.stderr
    assert drumtutor("nonexistent-file.txt").returncode == 1


def test_run_entry_point_shows_kit_and_song():
    r = subprocess.run([str(ROOT / ".venv" / "bin" / "drumtutor")] if (
        ROOT / ".venv" / "bin" / "drumtutor").exists() else [sys.executable, "-m", "drumtutor.cli"],
        capture_output=True, text=True, cwd=ROOT, timeout=120, check=False)
    assert r.returncode == 0, r.stderr
    assert "snare/head" in r.stdout and "Rock beat" in r.stdout


def test_timeline_json():
    import json

    r = drumtutor("timeline", ROOT / "songs" / "shuffle.toml", "--json")
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["tempo"] == 90 and doc["length"] == pytest.approx(2 * 4 * 60 / 90)
    times = [s["time"] for s in doc["strokes"]]
    assert times == sorted(times)
    first = doc["strokes"][0]
    assert set(first) >= {"time", "hitpoint", "role", "limb", "velocity"}
    assert {s["limb"] for s in doc["strokes"]} == {"RH", "LH", "RF"}
    # The swung hi-hat: second stroke of the first beat at 5 1/3 of 8 steps.
    hats = [s["time"] for s in doc["strokes"] if s["hitpoint"] == "hihat/bow"]
    assert hats[1] == pytest.approx((5 + 1 / 3) * 60 / 90 / 8)


def test_saved_files_get_normal_permissions(tmp_path, default_kit):
    out = tmp_path / "perm.toml"
    save_kit(copy.deepcopy(default_kit), out)
    mask = os.umask(0)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask
    out.chmod(0o640)
    save_kit(load_kit(out), out)
    assert out.stat().st_mode & 0o777 == 0o640  # a re-save keeps the file's mode


def test_graphics_option_without_a_file():
    from drumtutor.cli import _positional_words

    assert _positional_words(["--graphics", "none"]) == []
    assert _positional_words(["songs/x.toml", "--graphics", "none"]) == ["songs/x.toml"]
    assert _positional_words(["--graphics=none", "check", "a"]) == ["check", "a"]
    r = drumtutor("--graphics", "none")  # not a terminal: prints the default song
    assert r.returncode == 0 and "Rock beat" in r.stdout


def test_missing_kit_asks_where_it_is(tmp_path):
    from drumtutor.cli.app import ask_for_kit
    from drumtutor.core.song.files import MissingKit

    p = _song(tmp_path, GOOD_SONG.replace("{kit}", "gone/kit.toml"))
    with pytest.raises(MissingKit) as exc:
        load_song(p)
    assert exc.value.looked_for == (tmp_path / "gone" / "kit.toml").resolve()
    answers = iter(["nowhere.toml", str(KIT)])
    said = []
    kit, song, _ = ask_for_kit(p, exc.value, ask=lambda _: next(answers), say=said.append)
    assert "snare/head" in kit.hitpoint_ids() and song.blocks[0].note("snare/head", 8)
    assert any("nowhere.toml" in line and "file not found" in line for line in said)
    # Enter takes the default kit; q gives up.
    assert ask_for_kit(p, exc.value, ask=lambda _: "", say=said.append) is not None
    assert ask_for_kit(p, exc.value, ask=lambda _: "q", say=said.append) is None
    # Without a terminal there is nobody to ask: the one-line error, exit 1.
    r = drumtutor(p)
    assert r.returncode == 1 and "kit not found: looked for" in r.stderr


def test_a_save_never_creates_a_missing_folder(tmp_path, rock_song):
    """A typo in a folder name is an error that names the folder, and leaves nothing."""
    from drumtutor.core.base.atomic import SaveError

    song, kit = rock_song
    target = tmp_path / "no-such-folder" / "deeper" / "rock.toml"
    with pytest.raises(SaveError, match="no-such-folder/deeper does not exist"):
        save_song(song, target, kit)
    assert list(tmp_path.iterdir()) == []


def test_a_song_names_a_shipped_kit_so_it_keeps_it_wherever_either_moves(tmp_path, rock_song):
    """Saved outside the program's folder, a song on the default kit names it
    ``drumtutor:kits/default.toml`` (not a path into this checkout or a virtual environment,
    which breaks when either moves); the song file can then move and still finds its kit."""
    from drumtutor.core.base import paths
    from drumtutor.core.song.files import kit_reference

    song, kit = rock_song
    (tmp_path / "a").mkdir()
    save_song(song, tmp_path / "a" / "s.toml", kit)
    assert 'kit = "drumtutor:kits/default.toml"' in (tmp_path / "a" / "s.toml").read_text()
    (tmp_path / "elsewhere" / "deeper").mkdir(parents=True)
    moved = tmp_path / "elsewhere" / "deeper" / "s.toml"
    shutil.move(tmp_path / "a" / "s.toml", moved)
    s2, k2 = load_song(moved)
    assert s2.blocks == song.blocks and Path(k2.path).samefile(paths.DEFAULT_KIT)
    # The program's own demos keep their relative path (the folder moves as one).
    assert kit_reference(paths.SONGS_DIR / "x.toml", paths.DEFAULT_KIT) == "../kits/default.toml"
    # A kit of the user's own stays relative to the song.
    assert kit_reference(tmp_path / "a" / "s.toml", tmp_path / "k.toml") == "../k.toml"


@pytest.mark.parametrize("ref", ["drumtutor:", "drumtutor:../../etc/passwd",
                                 "drumtutor:/etc/passwd", "drumtutor:songs/rock-beat.toml",
                                 "drumtutor:kits/../songs/rock-beat.toml"])
def test_a_shipped_kit_name_that_leaves_the_kits_is_one_line(tmp_path, ref):
    bad = tmp_path / "bad.toml"
    bad.write_text(f'format_version = 2\ntitle = "t"\nkit = "{ref}"\nmeter = "4/4"\n'
                   'tempo = 100\n[[blocks]]\nlength = 32\n')
    r = subprocess.run([sys.executable, "-m", "drumtutor.cli", "check", str(bad)], cwd=ROOT,
                       capture_output=True, text=True, check=False, timeout=60)
    said = r.stdout + r.stderr  # check lists its problems on stdout
    assert r.returncode == 1 and said.count("\n") == 1, said
    assert str(bad) in said and "a shipped kit is named drumtutor:kits/NAME.toml" in said
