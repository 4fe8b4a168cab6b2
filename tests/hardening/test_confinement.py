"""Item 1 of issue 13: a kit's sounds lie in its sounds folder, a song's kit in the song's
folder tree; saves never copy what a hostile path points at, nor widen its permissions."""
from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from drumtutor.core.kit.files import KitFileError, load_kit, load_kit_report, save_kit
from drumtutor.core.song.files import OutsideKit, load_song, load_song_report

from .conftest import DEFAULT_SONG, assert_one_line_error, cli, secret, with_sound


def _problems(path):
    with pytest.raises(KitFileError) as ei:
        load_kit_report(path)
    return ei.value


def test_absolute_sound_is_refused_and_reported_by_check(kit_copy, tmp_path):
    shadow = secret(tmp_path / "etc" / "shadow")
    with_sound(kit_copy, str(shadow))
    err = _problems(kit_copy)
    assert err.only_outside
    assert "absolute path" in str(err) and "snare/head" in str(err)
    rc, out, _errout = cli("check", kit_copy)
    assert rc == 1
    assert f"{kit_copy}: snare/head: levels[0].sound: " in out
    assert "absolute path" in out


def test_dotdot_sound_is_refused(kit_copy, tmp_path):
    secret(tmp_path / "project" / "kits" / "secret.wav")
    with_sound(kit_copy, "../secret.wav")
    err = _problems(kit_copy)
    assert "leads out of the kit's sounds folder" in str(err)
    # also hidden in the middle of a path
    with_sound(kit_copy, "sub/../../secret.wav", old="../secret.wav")
    assert "'..'" in str(_problems(kit_copy))


def test_symlink_leading_out_is_refused_but_one_inside_is_fine(kit_copy, tmp_path):
    sounds = kit_copy.with_name("k-sounds")
    key = secret(tmp_path / "home" / "id_ed25519")
    os.symlink(key, sounds / "evil.wav")
    os.symlink(sounds / "kick-1.wav", sounds / "alias.wav")
    with_sound(kit_copy, "alias.wav")
    load_kit(kit_copy)  # a link inside the folder is fine
    with_sound(kit_copy, "evil.wav", old="alias.wav")
    err = _problems(kit_copy)
    assert "link leading out" in str(err) and str(key) in str(err)


def test_sounds_folder_itself_a_link_leading_out(kit_copy, tmp_path):
    sounds = kit_copy.with_name("k-sounds")
    elsewhere = tmp_path / "elsewhere"
    sounds.rename(elsewhere)
    os.symlink(elsewhere, sounds)
    assert "sounds folder k-sounds is a link" in str(_problems(kit_copy))


def test_a_folder_or_fifo_as_sound_is_not_a_regular_file(kit_copy):
    sounds = kit_copy.with_name("k-sounds")
    (sounds / "dir.wav").mkdir()
    with_sound(kit_copy, "dir.wav")
    assert "not a regular file" in str(_problems(kit_copy))
    os.mkfifo(sounds / "pipe.wav")
    with_sound(kit_copy, "pipe.wav", old="dir.wav")
    assert "not a regular file" in str(_problems(kit_copy))


def test_mirror_refuses_an_outside_sound_and_writes_nothing(kit_copy, tmp_path):
    shadow = secret(tmp_path / "etc" / "shadow", mode=0o640)
    with_sound(kit_copy, str(shadow))
    out = tmp_path / "out" / "lefty.toml"
    rc, o, e = cli("mirror", kit_copy, "-o", out)
    assert_one_line_error(rc, o, e)
    assert not out.exists() and not out.with_name("lefty-sounds").exists()


def test_accepted_outside_sound_is_copied_no_more_permissive_than_its_source(kit_copy, tmp_path):
    shadow = secret(tmp_path / "etc" / "shadow", mode=0o600)
    with_sound(kit_copy, str(shadow))
    kl = load_kit_report(kit_copy, accept_outside=True)
    assert str(shadow) in kl.kit.accepted_outside
    assert any("(accepted)" in str(w) for w in kl.warnings)
    out = tmp_path / "saved" / "s.toml"
    out.parent.mkdir()
    save_kit(kl.kit, out)
    copied = out.with_name("s-sounds") / "shadow"
    assert copied.read_bytes() == shadow.read_bytes()
    assert stat.S_IMODE(copied.stat().st_mode) & 0o077 == 0, oct(copied.stat().st_mode)
    # the saved kit refers to its own copy now and loads without a question
    assert load_kit(out).hitpoints()


def test_copies_keep_at_most_the_sources_permissions(kit_copy, tmp_path):
    sounds = kit_copy.with_name("k-sounds")
    os.chmod(sounds / "kick-1.wav", 0o600)
    os.chmod(sounds / "kick-2.wav", 0o640)
    out = tmp_path / "other" / "o.toml"
    out.parent.mkdir()
    save_kit(load_kit(kit_copy), out)
    dst = out.with_name("o-sounds")
    assert stat.S_IMODE((dst / "kick-1.wav").stat().st_mode) == 0o600
    assert stat.S_IMODE((dst / "kick-2.wav").stat().st_mode) & ~0o640 == 0
    # through the command line too (mirror)
    rc, _o, e = cli("mirror", kit_copy, "-o", tmp_path / "m" / "m.toml")
    assert rc == 1 and e.count("\n") == 1 and "m does not exist" in e, e
    assert not (tmp_path / "m").exists()  # a missing folder is never created
    (tmp_path / "m").mkdir()
    rc, _o, e = cli("mirror", kit_copy, "-o", tmp_path / "m" / "m.toml")
    assert rc == 0, e
    assert stat.S_IMODE((tmp_path / "m" / "m-sounds" / "kick-1.wav").stat().st_mode) == 0o600


def test_a_copy_never_follows_a_link_planted_in_the_destination(kit_copy, tmp_path):
    out = tmp_path / "dest" / "d.toml"
    target = secret(tmp_path / "victim.txt", b"precious", 0o644)
    (out.parent / "d-sounds").mkdir(parents=True)
    os.symlink(target, out.parent / "d-sounds" / "kick-1.wav")
    save_kit(load_kit(kit_copy), out)
    assert target.read_bytes() == b"precious"
    assert not (out.parent / "d-sounds" / "kick-1.wav").is_symlink()


def _song_with_kit(song_dir: Path, kit_ref: str) -> Path:
    text = DEFAULT_SONG.read_text().replace('"../kits/default.toml"', f'"{kit_ref}"')
    song_dir.mkdir(parents=True, exist_ok=True)
    p = song_dir / "s.toml"
    p.write_text(text)
    return p


def test_demo_songs_and_the_songs_kits_layout_need_no_question(kit_copy, tmp_path):
    for song in sorted((DEFAULT_SONG.parent).glob("*.toml")):
        load_song(song)
    song = _song_with_kit(tmp_path / "project" / "songs", "../kits/k.toml")
    load_song(song)
    # a kit beside the song, or below it
    (tmp_path / "project" / "songs" / "kits").mkdir()
    load_song(_song_with_kit(tmp_path / "project", "kits/k.toml"))


def test_a_kit_outside_the_songs_folder_tree_is_refused(kit_copy, tmp_path):
    song = _song_with_kit(tmp_path / "a" / "b" / "songs", str(kit_copy))
    with pytest.raises(OutsideKit) as ei:
        load_song_report(song)
    assert ei.value.path == kit_copy.resolve()
    assert "outside the song's folder tree" in str(ei.value)
    song2 = _song_with_kit(tmp_path / "a" / "b" / "songs2", "../../../project/kits/k.toml")
    with pytest.raises(OutsideKit):
        load_song_report(song2)
    rc, out, err = cli("check", song)
    assert rc == 1 and "outside the song's folder tree" in out
    rc, out, err = cli("timeline", song)
    assert_one_line_error(rc, out, err)
    # accepted by the user: it loads
    load_song_report(song, accept_outside=True)


def test_a_link_to_a_kit_outside_counts_as_outside(kit_copy, tmp_path):
    songs = tmp_path / "a" / "b" / "songs"
    songs.mkdir(parents=True)
    os.symlink(kit_copy, songs.parent / "k.toml")
    with pytest.raises(OutsideKit):
        load_song_report(_song_with_kit(songs, "../k.toml"))


def test_the_programs_own_kit_is_always_allowed(tmp_path):
    from drumtutor.core.base import paths

    song = _song_with_kit(tmp_path / "x" / "y" / "z", str(paths.DEFAULT_KIT))
    load_song(song)


def test_vrml_inline_outside_the_opened_files_folder_is_refused(tmp_path):
    from drumtutor.core.base.errors import HanimError
    from drumtutor.core.hanim.vrml import load_vrml

    outside = tmp_path / "outside.wrl"
    outside.write_text("#VRML V2.0 utf8\nGroup {}\n")
    body = tmp_path / "body"
    body.mkdir()
    (body / "inner.wrl").write_text("#VRML V2.0 utf8\nGroup {}\n")
    top = body / "top.wrl"
    top.write_text('#VRML V2.0 utf8\nInline { url "inner.wrl" }\n')
    load_vrml(top)
    top.write_text('#VRML V2.0 utf8\nInline { url "../outside.wrl" }\n')
    with pytest.raises(HanimError, match="outside"):
        load_vrml(top)
    top.write_text(f'#VRML V2.0 utf8\nInline {{ url "{outside}" }}\n')
    with pytest.raises(HanimError, match="outside"):
        load_vrml(top)
    os.symlink(outside, body / "link.wrl")
    top.write_text('#VRML V2.0 utf8\nInline { url "link.wrl" }\n')
    with pytest.raises(HanimError, match="outside"):
        load_vrml(top)
    rc, out, _err = cli("check", top)
    assert rc == 1 and "outside" in out


def test_the_shipped_drummer_still_loads():
    from drumtutor.core.hanim.drummer import DRUMMER_PATH
    from drumtutor.core.hanim.loader import load_humanoid

    assert load_humanoid(DRUMMER_PATH).joints
