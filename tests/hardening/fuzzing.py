"""The fuzz targets shared by the property tests (hypothesis, in the normal run) and
``make fuzz`` (atheris, coverage-guided, scripts/fuzz.py).

Each target feeds one input to one reader exactly as a user's file reaches it (written to
a file, read by the real loader). A reader may accept the input or refuse it with the
project's error (``DrumtutorError``: the one-line message); anything else is an
*unexpected exception*, a bug. ``run_one`` says which of the three happened.

Seeds: the real files of the checkout (the default kit, the demo songs, the drummer's
segments, a cut of a default sound) and our own hostile ones below.
"""
from __future__ import annotations

import functools
import io
import shutil
import struct
import tempfile
import wave
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

OK, REFUSED, UNEXPECTED = "ok", "refused", "unexpected"


class Workspace:
    """A private temp folder laid out like a project (kits/ with the default kit's sounds,
    songs/), where each input is written before it is read."""

    def __init__(self) -> None:
        self._tmp = tempfile.TemporaryDirectory(prefix="drumtutor-fuzz-")
        self.root = Path(self._tmp.name)
        kits = self.root / "kits"
        kits.mkdir()
        shutil.copytree(ROOT / "kits" / "default-sounds", kits / "fuzz-sounds")
        (self.root / "songs").mkdir()
        self.kit_path = kits / "fuzz.toml"
        self.song_path = self.root / "songs" / "fuzz.toml"
        # the drummer's segments, so the real drummer.wrl seed resolves its Inline files
        shutil.copytree(ROOT / "drumtutor" / "core" / "hanim" / "drummer" / "segments",
                        self.root / "segments")
        self.wrl_path = self.root / "fuzz.wrl"
        self._kit = None

    def close(self) -> None:
        self._tmp.cleanup()

    @property
    def default_kit(self):
        if self._kit is None:
            from drumtutor.core.kit.files import load_kit

            self._kit = load_kit(ROOT / "kits" / "default.toml")
        return self._kit


# ---- targets ----------------------------------------------------------------------------


def target_kit(ws: Workspace, data: bytes) -> None:
    from drumtutor.core.kit.files import load_kit_report

    ws.kit_path.write_bytes(data)
    load_kit_report(ws.kit_path)


def target_song(ws: Workspace, data: bytes) -> None:
    from drumtutor.core.song.files import load_song_report

    ws.song_path.write_bytes(data)
    # against the default kit (as the app checks a song against the open kit): the song
    # reader is what is fuzzed here, the kit reader has its own target
    load_song_report(ws.song_path, ws.default_kit)


def target_song_with_kit(ws: Workspace, data: bytes) -> None:
    """The song reader following the song's own ``kit = ...`` path."""
    from drumtutor.core.song.files import load_song_report

    ws.song_path.write_bytes(data)
    load_song_report(ws.song_path)


def target_vrml(ws: Workspace, data: bytes) -> None:
    from drumtutor.core.hanim.loader import load_humanoid

    ws.wrl_path.write_bytes(data)
    load_humanoid(ws.wrl_path)


def target_sample(ws: Workspace, data: bytes) -> None:
    from drumtutor.core.audio.samples import clear_cache, load_sound

    suffix = {b"RIFF": ".wav", b"fLaC": ".flac", b"OggS": ".ogg"}.get(data[:4], ".mp3")
    p = ws.root / f"fuzz{suffix}"
    p.write_bytes(data)
    clear_cache()
    load_sound(p, 44100)


def target_midi(ws: Workspace, data: bytes) -> None:
    from drumtutor.core.formats.midi import read

    p = ws.root / "fuzz.mid"
    p.write_bytes(data)
    read(p, ws.default_kit)


def target_hydrogen_kit(ws: Workspace, data: bytes) -> None:
    from drumtutor.core.formats.h2kit import read

    p = ws.root / "h2" / "Tiny" / "drumkit.xml"
    p.write_bytes(data)
    read(p).close()


def target_hydrogen_song(ws: Workspace, data: bytes) -> None:
    from drumtutor.core.formats.h2song import read

    p = ws.root / "fuzz.h2song"
    p.write_bytes(data)
    read(p, ws.default_kit)  # on our kit: the reader itself, not an installed Hydrogen kit


def target_groovescribe(ws: Workspace, data: bytes) -> None:
    from drumtutor.core.formats.groovescribe import read

    read(data.decode("utf-8", "replace"), ws.default_kit)


TARGETS: dict[str, Callable[[Workspace, bytes], None]] = {
    "kit": target_kit,
    "song": target_song,
    "song+kit": target_song_with_kit,
    "vrml": target_vrml,
    "sample": target_sample,
    "midi": target_midi,
    "hydrogen-kit": target_hydrogen_kit,
    "hydrogen-song": target_hydrogen_song,
    "groovescribe": target_groovescribe,
}


def run_one(target: Callable[[Workspace, bytes], None], ws: Workspace,
            data: bytes) -> tuple[str, BaseException | None]:
    from drumtutor.core.base.errors import DrumtutorError

    try:
        target(ws, data)
    except DrumtutorError as exc:
        text = str(exc)
        if "\n" in text or "\r" in text:  # the one-line promise is part of the contract
            return UNEXPECTED, ValueError(f"two-line message: {text!r}")
        return REFUSED, exc
    except Exception as exc:  # noqa: BLE001 - counting these is the point
        return UNEXPECTED, exc
    return OK, None


# ---- seeds ------------------------------------------------------------------------------


def _small_wav(frames: int = 400, rate: int = 22050, channels: int = 1) -> bytes:
    buf = io.BytesIO()
    with wave.open(buf, "wb") as w:
        w.setnchannels(channels)
        w.setsampwidth(2)
        w.setframerate(rate)
        w.writeframes(struct.pack(f"<{frames * channels}h",
                                  *[(i * 37) % 2000 - 1000 for i in range(frames * channels)]))
    return buf.getvalue()


_HOSTILE_KITS = [
    b'format_version = 1\nname = "x"\nversion = ' + b"9" * 5000 + b"\n",
    b'format_version = 1\nname = "x"\n[throne]\nposition = [1' + b"0" * 400 + b", 0, 0]\n",
    b'format_version = 1\nname = "x"\n' + b"a = [" * 2000 + b"]" * 2000 + b"\n",
    (b'format_version = 1\nname = "x"\n[[parts]]\nid = "s"\ntype = "snare"\nparent = "floor"\n'
    b'[[parts.hitpoints]]\nname = "head"\nkind = "tip"\nlevels = [{ sound = "/etc/shadow", '
    b'velocity = [1, 128] }, { sound = "../../x.wav", velocity = [1, 2] }]\n'),
    b"\xff\xfe not utf-8",
]

_HOSTILE_SONGS = [
    b'format_version = 1\ntitle = "t"\nkit = "../kits/fuzz.toml"\nmeter = "4/4"\ntempo = 1e400\n',
    b'format_version = 1\ntitle = "t"\nkit = "/etc/passwd"\nmeter = "4/4"\ntempo = 100\n',
    b'format_version = 1\ntitle = "t"\nkit = "' + b"k" * 5000 + b'"\nmeter = "4/4"\ntempo = 100\n',
    (b'format_version = 1\ntitle = "t"\nkit = "x"\nmeter = "4/4"\ntempo = 100\n[[blocks]]\n'
    b'length = 32\n[blocks.notes]\n"a\\nb" = ["0:1"]\n"snare/head" = ["99999999999:1"]\n'),
]

_HOSTILE_VRML = [
    (b"#VRML V2.0 utf8\nShape { geometry IndexedFaceSet { coord Coordinate { point [0 0 0, 1 0 0,"
    b" 0 1 0] } coordIndex [0 1 99999999999999999999 -1] } }\n"),
    b'#VRML V2.0 utf8\nInline { url "/etc/passwd" }\n',
    b'#VRML V2.0 utf8\nInline { url "../../outside.wrl" }\n',
    b"#VRML V2.0 utf8\n" + b"Group { children [ " * 3000 + b"] }" * 3000,
    b"#VRML V2.0 utf8\nDEF A Transform { translation 1e999 0 0 }\n",
    b"#VRML V1.0 ascii\n",
]


@functools.cache
def seeds(reader: str) -> tuple[bytes, ...]:
    """Real files of the checkout and our own hostile ones, for ``reader`` (made once: the
    MIDI seeds are written from the demo songs)."""
    return tuple(_seeds(reader))


def _seeds(reader: str) -> list[bytes]:
    if reader == "kit":
        real = [(ROOT / "kits" / "default.toml").read_bytes()]
        return real + _HOSTILE_KITS
    if reader in ("song", "song+kit"):
        real = [p.read_bytes().replace(b"../kits/default.toml", b"../kits/fuzz.toml")
                for p in sorted((ROOT / "songs").glob("*.toml"))]
        if reader == "song+kit":  # the song's kit is the fuzz kit: the default's text
            pass
        return real + _HOSTILE_SONGS
    if reader == "vrml":
        seg = sorted((ROOT / "drumtutor" / "core" / "hanim" / "drummer" / "segments").glob("*.wrl"))
        real = [(ROOT / "drumtutor" / "core" / "hanim" / "drummer" / "drummer.wrl").read_bytes()]
        real += [p.read_bytes() for p in seg[:6]]
        import gzip

        real.append(gzip.compress(real[0]))
        return real + _HOSTILE_VRML
    if reader == "sample":
        cut = (ROOT / "kits" / "default-sounds" / "snare-head-2.wav").read_bytes()[:6000]
        return [_small_wav(), _small_wav(200, 48000, 2), cut,
                b"RIFF\xff\xff\xff\x7fWAVEfmt ", b"fLaC\x00\x00\x00\x22" + b"\x00" * 40,
                b"OggS" + b"\x00" * 60, b"ID3\x04\x00\x00\x00\x00\x00\x00" + b"\xff\xfb" * 50]
    if reader == "midi":
        import tempfile as tf

        from drumtutor.core.formats.midi import write
        from drumtutor.core.song.files import load_song

        real = [p.read_bytes() for p in sorted(GMD.glob("*.mid"))[:3]] if GMD.is_dir() else []
        with tf.TemporaryDirectory() as d:
            for name in ("rock-beat", "shuffle", "waltz"):
                song, kit = load_song(ROOT / "songs" / f"{name}.toml")
                out = Path(d) / f"{name}.mid"
                write(song, kit, out)
                real.append(out.read_bytes())
        return real + _HOSTILE_MIDI
    if reader == "hydrogen-kit":
        return [_tiny_drumkit_xml()] + _HOSTILE_XML
    if reader == "hydrogen-song":
        demos = Path("/usr/share/hydrogen/data/demo_songs")
        real = [p.read_bytes() for p in sorted(demos.glob("*.h2song"))[:3]] if demos.is_dir() \
            else []
        return [_tiny_h2song()] + real + _HOSTILE_XML
    if reader == "groovescribe":
        from drumtutor.core.formats.groovescribe import write
        from drumtutor.core.song.files import load_song

        real = []
        for name in ("rock-beat", "shuffle", "waltz", "funk-16ths"):
            song, kit = load_song(ROOT / "songs" / f"{name}.toml")
            real.append(write(song, kit)[0].encode())
        return real + [b"?TimeSig=99999/0&Div=0&Measures=999999999&H=|" + b"x" * 5000,
                       b"https://x/?H=|%ZZ|&S=|o|&K=|" + b"-" * 100000 + b"|"]
    raise KeyError(reader)


GMD = ROOT.parent / "shared" / "testdata" / "gmd"

_HOSTILE_MIDI = [
    b"MThd\x00\x00\x00\x06\x00\x00\x00\x01\x00\x60MTrk\xff\xff\xff\xff",
    b"MThd\x00\x00\x00\x06\x00\x01\xff\xff\x00\x00",
    (b"MThd\x00\x00\x00\x06\x00\x00\x00\x01\x00\x60MTrk\x00\x00\x00\x08"
    b"\x00\xff\x51\x03\x00\x00\x00\x00"),
]

_H2_INSTRUMENT = ("<instrument><id>{i}</id><name>{n}</name><volume>0.8</volume><gain>1</gain>"
                  "<muteGroup>-1</muteGroup><instrumentComponent><component_id>0"
                  "</component_id><layer><filename>{f}</filename><min>0</min><max>1</max>"
                  "</layer></instrumentComponent></instrument>")


def _tiny_drumkit_xml(filenames=("k.wav", "s.wav", "h.wav")) -> bytes:
    names = ("Kick", "Snare", "Hat Closed")
    body = "".join(_H2_INSTRUMENT.format(i=i, n=n, f=f)
                   for i, (n, f) in enumerate(zip(names, filenames, strict=True)))
    return ('<?xml version="1.0"?><drumkit_info xmlns="http://www.hydrogen-music.org/drumkit">'
            f"<name>Tiny</name><instrumentList>{body}</instrumentList></drumkit_info>"
            ).encode()


def _tiny_h2song() -> bytes:
    """A one-pattern Hydrogen song: kick on 1 and 3, snare on 2 and 4, a triplet hi-hat."""
    names = ("Kick", "Snare", "Hat Closed")
    inst = "".join(f"<instrument><id>{i}</id><name>{n}</name><drumkit>Tiny</drumkit>"
                   "</instrument>" for i, n in enumerate(names))
    notes = "".join(f"<note><position>{pos}</position><velocity>0.8</velocity>"
                    f"<instrument>{i}</instrument></note>"
                    for pos, i in ((0, 0), (48, 1), (96, 0), (144, 1), (0, 2), (16, 2),
                                   (32, 2), (100, 2)))
    return ('<?xml version="1.0"?><song><name>tiny</name><bpm>96</bpm>'
            f"<instrumentList>{inst}</instrumentList><patternList><pattern><name>A</name>"
            f"<size>192</size><noteList>{notes}</noteList></pattern></patternList>"
            "<patternSequence><group><patternID>A</patternID></group>"
            "<group><patternID>A</patternID></group></patternSequence></song>").encode()


_HOSTILE_XML = [
    _tiny_drumkit_xml(("../../../etc/passwd", "/etc/shadow", "s.wav")),
    (b'<?xml version="1.0"?><!DOCTYPE d [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;">]>'
    b"<drumkit_info><name>&b;</name></drumkit_info>"),
    (b'<?xml version="1.0"?><!DOCTYPE d [<!ENTITY x SYSTEM "file:///etc/passwd">]>'
    b"<drumkit_info><name>&x;</name></drumkit_info>"),
    b"<drumkit_info>" + b"<a>" * 5000 + b"</a>" * 5000 + b"</drumkit_info>",
]


def prepare(reader: str, ws: Workspace) -> None:
    """What a target needs beside its input (the song+kit target: a kit file to follow;
    the Hydrogen kit: its samples)."""
    if reader == "song+kit":
        ws.kit_path.write_bytes((ROOT / "kits" / "default.toml").read_bytes())
    if reader == "hydrogen-kit":
        folder = ws.root / "h2" / "Tiny"
        folder.mkdir(parents=True)
        for f in ("k.wav", "s.wav", "h.wav"):
            (folder / f).write_bytes(_small_wav(64))
