"""Items 3 and 4 of issue 13: every hostile input or option ends in one line
``FILE: where: message`` and exit 1, refused before the work it would cost."""
from __future__ import annotations

import zlib
from pathlib import Path

import pytest

from drumtutor.core.base import limits

from .conftest import DEFAULT_SONG, ROOT, assert_one_line_error, cli, with_sound

SONG = DEFAULT_SONG


def _kit_text():
    return (ROOT / "kits" / "default.toml").read_text()


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize("what, edit", [
    ("huge integer", lambda t: t.replace('version = "1"', "version = " + "9" * 5000, 1)),
    ("float overflow in a position",
     lambda t: t.replace("position = [0.0, 0.0, 0.0]", "position = [1" + "0" * 400 + ", 0, 0]", 1)),
    ("huge integer in a force", lambda t: t.replace("force = 100", "force = " + "9" * 400, 1)),
    ("newline in a key", lambda t: t.replace('name = "default"', 'name = "default"\n"a\\nb" = 1', 1)),
])
def test_hostile_kit_values_give_one_line(tmp_path, what, edit):
    kit = _write(tmp_path, "k.toml", edit(_kit_text()))
    assert edit(_kit_text()) != _kit_text(), what
    rc, out, err = cli("check", kit)
    assert_one_line_error(rc, out, err)
    assert out.startswith(f"{kit}: "), out


def test_newline_in_user_data_is_escaped(tmp_path):
    kit = _write(tmp_path, "k.toml", _kit_text().replace(
        'name = "default"', 'name = "default"\n"evil\\nkey\\u001b[31m" = 1', 1))
    rc, out, _err = cli("check", kit)
    assert rc == 1
    assert len(out.strip().splitlines()) == 1
    assert "evil\\nkey" in out and "\x1b" not in out


def test_control_characters_in_a_message_are_escaped():
    from drumtutor.core.base.errors import DrumtutorError

    e = DrumtutorError("bad\nvalue \x1b[2J", "a\nb.toml", "x\ry")
    assert str(e) == "a\\nb.toml: x\\ry: bad\\nvalue \\x1b[2J"


def test_over_long_sound_and_kit_names(kit_copy, tmp_path):
    with_sound(kit_copy, "x" * 300 + ".wav")
    rc, out, err = cli("check", kit_copy)
    assert rc == 1 and "file name too long" in out, out
    song = _write(tmp_path, "s.toml", SONG.read_text().replace(
        '"../kits/default.toml"', '"' + "k" * 5000 + '.toml"'))
    rc, out, err = cli("check", song)
    assert rc == 1 and "too long" in out and "Traceback" not in err, (out, err)
    rc, out, err = cli("check", tmp_path / ("s" * 300 + ".toml"))
    assert_one_line_error(rc, out, err)


def test_oversized_coord_index_in_vrml(tmp_path):
    for body in ("coordIndex [ 0 1 99999999999999999999999 -1 ]",
                 "coordIndex [ 0 1 4294967296 -1 ]", "coordIndex 99999999999999999999999"):
        wrl = _write(tmp_path, "h.wrl", "#VRML V2.0 utf8\nShape { geometry IndexedFaceSet {"
                     " coord Coordinate { point [0 0 0, 1 0 0, 0 1 0] } " + body + " } }\n")
        rc, out, err = cli("check", wrl)
        assert_one_line_error(rc, out, err)
        assert "out of the 32-bit range" in out, out


def test_gzip_bomb_is_refused_quickly(tmp_path):
    c = zlib.compressobj(9, zlib.DEFLATED, 31)
    chunks = [c.compress(b"#VRML V2.0 utf8\nGroup { children [ ] }\n")]
    block = b" " * (1 << 20)
    for _ in range(limits.MAX_VRML_TEXT // len(block) + 8):
        chunks.append(c.compress(block))
    chunks.append(c.flush())
    bomb = tmp_path / "bomb.wrl"
    bomb.write_bytes(b"".join(chunks))
    assert bomb.stat().st_size < 1 << 20
    # Quickly: refused after ~64 MiB, not 2 GiB. Bounded by the subprocess's own timeout
    # (a hang fails), not by a wall-clock figure that a loaded machine can exceed.
    rc, out, err = cli("check", bomb, timeout=300)
    assert_one_line_error(rc, out, err)
    assert "too large once decompressed" in out


def _big_song(tmp_path, blocks: int, notes_per_block: int) -> Path:
    lines = ['format_version = 1', 'title = "big"', f'kit = "{ROOT / "kits" / "default.toml"}"',
             'meter = "4/4"', 'tempo = 100']
    cells = ", ".join(f'"{s}:100"' for s in range(notes_per_block))
    for _ in range(blocks):
        lines += ["[[blocks]]", "length = 32", "[blocks.notes]", f'"kick/head" = [{cells}]']
    return _write(tmp_path, "big.toml", "\n".join(lines) + "\n")


def test_too_many_notes_and_blocks_are_refused(tmp_path):
    rc, out, _ = cli("check", _big_song(tmp_path, 700, 32))
    assert rc == 1 and "too many notes" in out, out
    rc, out, _err = cli("check", _big_song(tmp_path, limits.MAX_BLOCKS + 1, 0))
    assert rc == 1 and "too many blocks" in out, out


def test_too_many_hitpoints_and_parts(tmp_path):
    text = _kit_text()
    hp = '\n[[parts.hitpoints]]\nname = "h{}"\nkind = "tip"\nposition = [0.0, 0.0, 0.0]\n'
    i = text.index("[[parts.hitpoints]]")
    extra = "".join(hp.format(k) for k in range(limits.MAX_HITPOINTS_PER_PART + 1))
    kit = _write(tmp_path, "k.toml", text[:i] + extra + text[i:])
    rc, out, _err = cli("check", kit)
    assert rc == 1 and "too many hitpoints" in out, out


@pytest.mark.parametrize("args, where", [
    (["timeline", SONG, "--tempo", "0"], "--tempo"),
    (["timeline", SONG, "--tempo", "nan"], "--tempo"),
    (["timeline", SONG, "--loops", "1000000000"], "--loops"),
    (["timeline", SONG, "--loops", "0"], "--loops"),
    (["render-audio", SONG, "-o", "OUT.wav", "--tempo", "inf"], "--tempo"),
    (["render-audio", SONG, "-o", "OUT.wav", "--loops", "1000000000"], "--loops"),
    (["render-video", SONG, "-o", "OUT.gif", "--seconds", "nan"], "--seconds"),
    (["render-video", SONG, "-o", "OUT.gif", "--seconds", "1e9"], "--seconds"),
    (["snapshot", SONG, "-o", "OUT.png", "--at", "nan"], "--at"),
    (["snapshot", SONG, "-o", "OUT.png", "--zoom", "inf"], "--zoom"),
    (["snapshot", SONG, "-o", "OUT.png", "--orbit", "nan,0"], "--orbit"),
    (["check-motion", SONG, "--tempo", "0"], "--tempo"),
])
def test_bad_options_are_one_line_before_any_work(tmp_path, args, where):
    args = [str(a).replace("OUT", str(tmp_path / "out")) for a in args]
    rc, out, err = cli(*args)
    assert_one_line_error(rc, out, err)
    assert f"{SONG}: {where} " in err and "must be " in err, err
    assert not list(tmp_path.iterdir())


def test_long_loops_of_a_real_song_are_refused_by_length(tmp_path):
    # 1000 loops of the rock beat is 2.7 hours: more than a performance may last.
    rc, out, err = cli("timeline", SONG, "--loops", "1000")
    assert_one_line_error(rc, out, err)
    assert "at most" in err
    rc, out, err = cli("render-audio", SONG, "-o", tmp_path / "x.wav", "--loops", "200")
    assert_one_line_error(rc, out, err)
    assert "the audio would last" in err and not (tmp_path / "x.wav").exists()


def test_long_sample_is_refused(tmp_path):
    import wave

    import numpy as np

    from drumtutor.core.audio.samples import load_sound
    from drumtutor.core.base.errors import AudioError

    p = tmp_path / "long.wav"
    with wave.open(str(p), "wb") as w:
        w.setnchannels(1)
        w.setsampwidth(2)
        w.setframerate(8000)
        w.writeframes(np.zeros(int(8000 * (limits.MAX_SOUND_SECONDS + 5)), np.int16).tobytes())
    with pytest.raises(AudioError, match="sound too long"):
        load_sound(p)


def test_too_large_toml_is_refused_before_reading(tmp_path):
    p = tmp_path / "huge.toml"
    with open(p, "wb") as fh:
        fh.truncate(limits.MAX_TOML_BYTES + 1)
    rc, out, _err = cli("check", p)
    assert rc == 1 and "file too large" in out, out


def test_a_copy_has_a_size_cap(tmp_path):
    from drumtutor.core.base import confine

    big = tmp_path / "big.wav"
    with open(big, "wb") as fh:
        fh.truncate(2000)
    with pytest.raises(confine.Outside, match="too large to copy"):
        confine.copy_file(big, tmp_path / "copy.wav", max_bytes=1000)
    assert not (tmp_path / "copy.wav").exists()


def test_kit_edits_keep_within_the_limits(default_kit):
    from drumtutor.core.kit import ops
    from drumtutor.core.kit.model import Hitpoint

    kit = default_kit
    n = len(kit.part("snare").hitpoints)
    for k in range(limits.MAX_HITPOINTS_PER_PART - n):
        ops.add_hitpoint(kit, "snare", Hitpoint(f"x{k}", "tip", (0.0, 0.0, 0.0)))
    with pytest.raises(ops.KitEditError, match="no more"):
        ops.add_hitpoint(kit, "snare", Hitpoint("extra", "tip", (0.0, 0.0, 0.0)))


def test_an_unexpected_exception_in_a_command_is_still_one_line(monkeypatch, capsys):
    import drumtutor.cli.timeline as tl
    from drumtutor.cli import main

    def boom(args):
        raise RuntimeError("line one\nline two")

    monkeypatch.setattr(tl, "run", boom)
    monkeypatch.delenv("DRUMTUTOR_TRACEBACK", raising=False)
    assert main(["timeline", str(SONG)]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unexpected error" in err and "line one\\nline two" in err
