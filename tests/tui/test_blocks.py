"""A song with sections, as a user makes one: a 4/4 song with a 6/8 section entered from
nothing by keys (B sets the block's own meter and tempo), played through the transport
without a sound device (every onset at its block's tempo, to the sample; the stream the
same samples as the offline render), saved and reopened identical; a 7/8 block drawn and
counted by its own meter, the metronome accenting each bar's 1."""
from __future__ import annotations

import numpy as np

from drumtutor.core.song.files import load_song
from drumtutor.core.song.model import Block, Meter, Song
from drumtutor.core.timeline.tempomap import played_tempos
from tests.tui.conftest import SIZE, answer, make_app, wait_until
from tests.tui.test_grid_editing import _go

RATE = 44100


def _transport(kit, song):
    from drumtutor.core.audio.transport import Transport

    return Transport.for_song(kit, song, output=False)


def _offered(app) -> set[str]:
    """The actions the footer offers now (enabled and shown)."""
    return {b.binding.action for b in app.screen.active_bindings.values()
            if b.enabled and b.binding.show}


def _beat_row(app) -> str:
    """The grid's beat-number line (its second line), as drawn, without the beat lines."""
    return app.grid.render().plain.split("\n")[1].replace("│", " ")


async def _strike_beats(pilot, app, hid: str, beats: int) -> None:
    await pilot.press("home")
    await _go(pilot, app, hid, 0)
    for _ in range(beats):
        await pilot.press("space", "w")


async def test_a_four_four_song_with_a_six_eight_section_by_keys(rock, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    kit, _ = rock
    song = Song(title="sections", blocks=[Block()])
    tr = _transport(kit, song)
    app = make_app(kit, song, transport=tr)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("t")
        await answer(pilot, "120")
        await _strike_beats(pilot, app, "kick/pedal", 4)  # four on the floor
        assert "early" in {app.screen.active_bindings[k].binding.description
                           for k in app.screen.active_bindings if k == "comma"}
        assert "offset(-1)" in _offered(app)  # 4/4: the footer offers , .
        # Block 2: its own meter and tempo. A wrong line is said and kept to fix.
        await pilot.press("a", "B")
        await answer(pilot, "6/8 9x")
        assert "'9x' is neither a meter" in app.screen.problem
        assert app.screen.input.value == "6/8 9x"
        app.screen.input.value = "6/8 90"
        await pilot.press("enter")
        await pilot.pause()
        b = app.doc.song.blocks[1]
        assert (b.meter, b.tempo, b.length) == (Meter(6, 8), 90.0, 24)
        assert "90 BPM 6/8 (block 2)" in str(app.query_one("#header").render())
        assert "offset(-1)" not in _offered(app)  # 6/8 has none: not offered
        await pilot.press("comma")
        assert "no triplet offsets" in app.message
        assert _beat_row(app).split() == ["1", "2"]  # two dotted-quarter beats
        await _strike_beats(pilot, app, "snare/head", 2)
        # Block 3 goes on in the section's meter and tempo.
        await pilot.press("a")
        assert app.doc.song.meter_of(2) == Meter(6, 8) and app.doc.song.tempo_of(2) == 90
        await _strike_beats(pilot, app, "kick/pedal", 2)
        # Block 4: back to the song's meter and tempo.
        await pilot.press("a", "B")
        await answer(pilot, "song")
        assert app.doc.song.meter_of(3) == Meter(4, 4) and app.doc.song.tempo_of(3) == 120
        assert "120 BPM 4/4" in str(app.query_one("#header").render())
        assert "offset(-1)" in _offered(app)
        # Undone and redone as any edit.
        await pilot.press("u")
        assert app.doc.song.meter_of(3) == Meter(6, 8) and app.doc.song.blocks[3].length == 24
        await pilot.press("ctrl+r")
        assert app.doc.song.blocks[3].meter is None and app.doc.song.blocks[3].length == 32
        await _strike_beats(pilot, app, "snare/head", 4)
        assert [b.length for b in app.doc.song.blocks] == [32, 24, 24, 32]

        # Played from the top: each onset where its block's tempo puts it, to the sample.
        await wait_until(pilot, lambda: app.sticking_revision == app.doc.revision)
        await wait_until(pilot, lambda: tr.score.block_tempos == [None, 90.0, 90.0, None])
        s = app.doc.song
        want, t0 = [], 0.0
        for blk, bpm in zip(s.blocks, played_tempos(s)):
            want += [t0 + st * 60.0 / bpm / 8 for (_, st) in sorted(blk.notes, key=lambda k: k[1])]
            t0 += blk.length * 60.0 / bpm / 8
        assert t0 == 8.0  # 2 bars of 4/4 at 120 (2 s each), 2 of 6/8 at 90 (2 s each)
        onsets = sorted(tr._prog.song.onset.tolist())
        assert onsets == sorted(round(t * RATE) for t in want)
        while app.grid.block:
            await pilot.press("p")
        await pilot.press("home", "f5")
        assert tr.playing
        stream = np.concatenate([tr.render(1024) for _ in range(int(8.5 * RATE / 1024))])
        from drumtutor.core.audio.render import render, to_output

        offline = to_output(render(tr.bank, tr.score).audio)
        n = min(len(stream), len(offline))
        assert n >= 8 * RATE and np.array_equal(stream[:n], offline[:n])
        await pilot.press("f5")

        await pilot.press("f12")
        await answer(pilot, "sections")
        assert app.message == "saved sections.toml", app.message
    saved, _ = load_song(tmp_path / "sections.toml")
    assert saved.blocks == app.doc.song.blocks and saved.tempo == 120
    assert (tmp_path / "sections.toml").read_text().startswith("format_version = 3\n")


async def test_a_seven_eight_block_is_drawn_counted_and_clicked_by_its_meter(rock):
    kit, _ = rock
    song = Song(title="odd", tempo=100.0, blocks=[Block(), Block()])
    tr = _transport(kit, song)
    app = make_app(kit, song, transport=tr)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("n", "B")
        await answer(pilot, "7/8")
        assert app.doc.song.meter_of(1) == Meter(7, 8) and app.doc.song.blocks[1].length == 28
        assert _beat_row(app).split() == ["1", "2", "3"]
        await pilot.press("home", "w", "w")
        assert app.grid.step == 16 and "beat 3" in app.message  # 2+2+3 eighths
        await pilot.press("p")
        assert _beat_row(app).split() == ["1", "2", "3", "4"]  # block 1 stays 4/4
        # The metronome: block 1's four beats, then block 2's three, each bar's 1 accented.
        await pilot.press("f3")
        await wait_until(pilot, lambda: tr.metronome and tr.score.block_bars == [32, 28])
        from drumtutor.core.audio.schedule import METRONOME_ACCENT

        accent = tr.bank.voices[METRONOME_ACCENT].layers[0].sound
        clicks = tr._prog.clicks(0, tr.score.length_ticks)
        assert [int(t) for t in clicks.tick] == [0, 24, 48, 72, 96, 120, 144]
        assert [bool(x == accent) for x in clicks.sound] == [True, False, False, False,
                                                             True, False, False]
