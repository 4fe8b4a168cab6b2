"""A recorded take: saved as a standard MIDI file plus its score (JSON), and read back.

Takes live in the user's data folder (``takes/<song name>/<when>.mid`` and ``.json``),
never beside the song. A new take never replaces an older one: a name already there gets a
``-2``, ``-3`` ... suffix.

**The MIDI file** is type 0, channel 10, at the tempo the take was played (one tempo
event), each hit at the General MIDI note its hitpoint exports as (``KitMap.pitch``: what the
importer maps back to the same hitpoint). The count-in is part of the file: the text event
``drumtutor take: lead-in N beats, loops K, block B`` says how many beats come before the
song's first beat (hits played early for the first note are kept) and what was played
(the whole song, or block B, K times).

**Reading a take** (``read_take``, also a file from a module or a DAW): the file's own tempo
map gives each hit's time; the song's first beat is the file's start, or ``lead-in`` beats
later when the file says so. The song is then played at the file's first tempo (a file
without one is MIDI's default, 120 BPM), so a take recorded slower is graded at its own
tempo.
"""
from __future__ import annotations

import io
import json
import re
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import mido

from drumtutor.core.base.atomic import write_bytes_atomic, write_text_atomic
from drumtutor.core.base.paths import user_data_dir
from drumtutor.core.formats.drummap import MAPS, KitMap, guess_map
from drumtutor.core.formats.midifile import DRUM_CHANNEL, MidiError
from drumtutor.core.formats.midifile import read as read_midi
from drumtutor.core.kit.model import Kit
from drumtutor.core.listen.padmap import PadMap
from drumtutor.core.listen.score import Hit

TAKE_TEXT = "drumtutor take: lead-in {beats:g} beats, loops {loops}, block {block}"
_TAKE_TEXT = re.compile(r"^drumtutor take: lead-in ([0-9]+(?:\.[0-9]+)?) beats"
                        r"(?:, loops ([0-9]+))?(?:, block ([0-9]+|all))?$")
TICKS_PER_BEAT = 1920  # 0.26 ms a tick at 120 BPM: far below what a player can hear
NOTE_TICKS = 60
SCORE_FORMAT = "drumtutor-take-score"
SCORE_VERSION = 1


@dataclass
class Take:
    song: Path  # the song file, resolved
    title: str
    kit: str
    tempo: float
    song_tempo: float
    hits: list[Hit]
    lead_in_beats: float = 0.0
    loops: int = 1
    block: int | None = None  # 1-based, None: the whole song
    port: str = ""
    recorded: datetime = field(default_factory=lambda: datetime.now().astimezone())
    events: list[str] = field(default_factory=list)  # what happened: the port went away ...


def takes_dir() -> Path:
    return user_data_dir() / "takes"


def _slug(name: str) -> str:
    s = re.sub(r"[^A-Za-z0-9._-]+", "-", name).strip("-.")
    return s[:80] or "song"


def midi_bytes(take: Take, kit: Kit) -> bytes:
    kmap = KitMap(kit)
    tps = TICKS_PER_BEAT * take.tempo / 60.0  # ticks a second
    lead = take.lead_in_beats * TICKS_PER_BEAT
    timed = []
    for h in take.hits:
        pitch = kmap.pitch(h.hitpoint)
        if pitch is None:
            pitch = h.pitch if 0 <= h.pitch <= 127 else None
        if pitch is None:
            continue
        tick = max(0, round(lead + h.time * tps))
        timed.append((tick, 1, mido.Message("note_on", channel=DRUM_CHANNEL, note=pitch,
                                            velocity=max(1, min(127, h.velocity)))))
        timed.append((tick + NOTE_TICKS, 0, mido.Message("note_off", channel=DRUM_CHANNEL,
                                                         note=pitch, velocity=0)))
    timed.sort(key=lambda x: (x[0], x[1]))
    track = mido.MidiTrack()
    track.append(mido.MetaMessage("track_name", name=take.title, time=0))
    text = TAKE_TEXT.format(beats=take.lead_in_beats, loops=take.loops,
                            block="all" if take.block is None else take.block)
    track.append(mido.MetaMessage("text", text=text, time=0))
    track.append(mido.MetaMessage("set_tempo", tempo=round(60e6 / take.tempo), time=0))
    last = 0
    for tick, _, msg in timed:
        track.append(msg.copy(time=tick - last))
        last = tick
    track.append(mido.MetaMessage("end_of_track", time=0))
    mf = mido.MidiFile(type=0, ticks_per_beat=TICKS_PER_BEAT)
    mf.tracks.append(track)
    buf = io.BytesIO()
    mf.save(file=buf)
    return buf.getvalue()


def _free_stem(folder: Path, stem: str) -> str:
    n, cand = 1, stem
    while (folder / f"{cand}.mid").exists() or (folder / f"{cand}.json").exists():
        n += 1
        cand = f"{stem}-{n}"
    return cand


def save_take(take: Take, kit: Kit, score_json: dict, folder: Path | None = None
              ) -> tuple[Path, Path]:
    """Writes the take's MIDI file and its score; returns both paths."""
    folder = folder or takes_dir() / _slug(take.song.stem)
    # The program's own data folder: made on the first take.
    folder.mkdir(parents=True, exist_ok=True)
    stem = _free_stem(folder, take.recorded.strftime("%Y%m%d-%H%M%S"))
    mid, js = folder / f"{stem}.mid", folder / f"{stem}.json"
    write_bytes_atomic(mid, midi_bytes(take, kit))
    doc = {"format": SCORE_FORMAT, "version": SCORE_VERSION, "song": str(take.song),
           "title": take.title, "kit": take.kit, "tempo": take.tempo,
           "song_tempo": take.song_tempo, "loops": take.loops, "block": take.block,
           "port": take.port, "recorded": take.recorded.isoformat(timespec="seconds"),
           "take": mid.name, "events": take.events, "score": score_json}
    write_text_atomic(js, json.dumps(doc, indent=1) + "\n")
    return mid, js


@dataclass
class TakeFile:
    hits: list[Hit]
    tempo: float  # the file's first tempo
    lead_in_s: float
    map_name: str
    remarks: list[str]
    loops: int | None = None  # as our takes say (None: the file does not say)
    block: int | None = None  # 1-based; None: the whole song or not said


def read_take(path: str | Path, kit: Kit, pitch_map: str = "auto") -> TakeFile:
    """The hits of a MIDI take on ``kit`` (times on the song's clock), see the module's
    notes for the alignment. Notes the pitch map or kit cannot place are reported."""
    path = Path(path)
    perf = read_midi(path)
    tempo = perf.tempos[0][1] if perf.tempos and perf.tempos[0][0] <= 1e-9 else 120.0
    # MIDI stores whole microseconds a quarter: 90 BPM reads back as 89.99995.
    tempo = round(tempo, 3)
    lead_beats, loops, block = _take_text(path)
    lead_s = lead_beats * 60.0 / tempo
    name = guess_map(h.pitch for h in perf.hits) if pitch_map == "auto" else pitch_map
    if name not in MAPS:
        raise MidiError(f"unknown pitch map {pitch_map!r} (gm, td11 or auto)", path, "--map")
    pads = PadMap(kit, name)
    hits, unplaced, remarks = [], {}, []
    for h in perf.hits:
        hid = pads.hitpoint(h.pitch)
        if hid is None:
            unplaced[h.pitch] = unplaced.get(h.pitch, 0) + 1
            continue
        hits.append(Hit(h.seconds - lead_s, hid, h.velocity, h.pitch))
    if unplaced:
        remarks.append("notes not on this kit, ignored: " + ", ".join(
            f"{p} ×{n}" for p, n in sorted(unplaced.items())))
    if perf.other_channels:
        remarks.append(f"{perf.other_channels} note(s) not on channel 10 ignored")
    if len(perf.tempos) > 1:
        remarks.append(f"the file changes tempo {len(perf.tempos) - 1} time(s): hit times "
                       "follow the file's tempo map, the song is played at its first tempo")
    return TakeFile(hits, tempo, lead_s, name, remarks, loops, block)


def _take_text(path: Path) -> tuple[float, int | None, int | None]:
    """(lead-in beats, loops, block) as our takes state them; (0, None, None) for any
    other file."""
    try:
        mf = mido.MidiFile(str(path), clip=True)
    except (OSError, EOFError, ValueError, KeyError, IndexError, TypeError) as exc:
        # read_midi has parsed it already: only a file changed meanwhile gets here
        raise MidiError(f"not a readable MIDI file ({exc})", path) from None
    for track in mf.tracks:
        for msg in track:
            if msg.is_meta and msg.type == "text":
                m = _TAKE_TEXT.match(msg.text)
                if m:
                    loops = int(m.group(2)) if m.group(2) else None
                    block = int(m.group(3)) if m.group(3) and m.group(3) != "all" else None
                    return float(m.group(1)), loops, block
    return 0.0, None, None


def load_scores(folder: Path | None = None) -> tuple[list[tuple[Path, dict]], list[str]]:
    """Every saved take score, oldest first, and a line for each file skipped (not
    readable, or not a take score)."""
    folder = folder or takes_dir()
    out, bad = [], []
    for p in sorted(folder.glob("*/*.json")) if folder.is_dir() else []:
        try:
            doc = json.loads(p.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
            bad.append(f"{p}: not readable ({type(exc).__name__}): skipped")
            continue
        if not isinstance(doc, dict) or doc.get("format") != SCORE_FORMAT:
            bad.append(f"{p}: not a take score: skipped")
            continue
        out.append((p, doc))
    out.sort(key=lambda x: (str(x[1].get("recorded", "")), _order(x[0])))
    return out, bad


def _order(p: Path) -> tuple[str, int]:
    """Takes of the same second in the order they were saved (``T``, ``T-2``, ``T-3``)."""
    m = re.fullmatch(r"([0-9]{8}-[0-9]{6})(?:-([0-9]+))?", p.stem)
    return (m.group(1), int(m.group(2) or 1)) if m else (p.stem, 1)
