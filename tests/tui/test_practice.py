"""Practising: play / stop (the cursor goes back), loops of a block, a range or the whole
song, metronome and count-in, slower speeds and the tempo trainer without stopping; new
meters entered, played and saved. The transport here has no sound device: the test pulls
its samples, so the music advances exactly as far as the test says."""
from __future__ import annotations

import numpy as np

from drumtutor.core.song.files import load_song
from drumtutor.core.song.model import Block, Meter, Note, Song
from tests.tui.conftest import SIZE, answer, choose, make_app, wait_until

RATE = 44100


def _transport(kit, song):
    from drumtutor.core.audio.transport import Transport

    return Transport.for_song(kit, song, output=False)


def _advance(tr, seconds: float) -> np.ndarray:
    return np.concatenate([tr.render(1024) for _ in range(int(seconds * RATE / 1024) + 1)])


async def test_play_stop_returns_the_cursor_and_says_stopped(rock):
    kit, song = rock
    tr = _transport(kit, song)
    app = make_app(kit, song, transport=tr)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("n", "right", "right")  # block 2, step 3
        await pilot.press("f5")
        assert tr.playing and "playing" in app.message
        _advance(tr, 2.5)  # past the end of block 2 at 100 BPM
        await wait_until(pilot, lambda: app.grid.block >= 2)  # the grid follows the music
        await pilot.press("f5")
        assert not tr.playing
        assert (app.grid.block, app.grid.step) == (1, 2)
        assert app.message.startswith("stopped") and "block 2 step 3" in app.message
        assert "▶" not in str(app.query_one("#header").render())
        # Played to its end, the song stops by itself and the status says so.
        await pilot.press("f5")
        _advance(tr, song.duration() + 1)
        await wait_until(pilot, lambda: "stopped at the end" in app.message)
        assert (app.grid.block, app.grid.step) == (1, 2)


async def test_loops_of_a_block_a_range_and_the_song(rock):
    kit, song = rock
    tr = _transport(kit, song)
    app = make_app(kit, song, transport=tr)
    n = len(song.blocks)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f6")
        assert tr.playing and tr.looping == 0 and app.message.startswith("looping block 1")
        await pilot.press("f6")  # again: on through the song
        assert tr.looping is None and tr.playing
        await pilot.press("f9")
        await answer(pilot, "9-2")
        assert "first comes before the last" in app.screen.problem or "blocks 1.." in \
            app.screen.problem
        app.screen.input.value = "2-3"
        await pilot.press("enter")
        await pilot.pause()
        assert tr.looping == (1, 2) and "▶ loop 2-3 100 BPM" in str(
            app.query_one("#header").render())
        assert app.message == "looping blocks 2-3 at 100 BPM"
        # The loop holds: after a long time the music is still inside blocks 2..3.
        _advance(tr, 10)
        b0, b1 = tr._prog.span((1, 2))
        assert b0 <= tr.position_ticks() < b1
        await pilot.press("f9")
        await answer(pilot, "all")
        assert tr.loop_span == (0, n - 1) and "looping the whole song" in app.message
        _advance(tr, song.duration() * 1.5)
        assert tr.playing  # a looped song does not stop at its end


async def test_metronome_count_in_speed_and_trainer_without_stopping(rock):
    kit, song = rock
    song.blocks[0].length = 8  # a short loop: two beats
    tr = _transport(kit, song)
    app = make_app(kit, song, transport=tr)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f3", "f4")
        assert tr.metronome and tr.count_in
        header = str(app.query_one("#header").render())
        assert "click" in header and "count-in" in header
        await pilot.press("f6")
        assert tr.playing
        # The count-in: a bar of clicks before the music (negative song time).
        assert tr.position_seconds() < 0
        await pilot.press("percent_sign")
        assert tr.tempo == 75 and tr.playing and app.doc.song.tempo == 100
        await pilot.press("percent_sign")
        assert tr.tempo == 50 and "50 %" in str(app.query_one("#header").render())
        await pilot.press("percent_sign")
        assert tr.tempo == 100
        # The trainer: from 60, +5 every loop, up to 70.
        await pilot.press("T")
        await answer(pilot, "60 5 1 50")
        assert "step must be negative" in app.screen.problem
        app.screen.input.value = "60 5 1 70"
        await pilot.press("enter")
        await pilot.pause()
        assert tr.tempo == 60 and tr.playing
        assert "▶ loop 1 60 BPM · trainer →70 +5/1 (0/1)" in str(
            app.query_one("#header").render())
        for want in (65, 70):
            for _ in range(120):  # the count-in first (a 4/4 bar), then 1 s loops
                _advance(tr, 0.1)
                app.practice.tick()  # as the app's frame timer does
                await pilot.pause()
                if tr.tempo == want:
                    break
            assert tr.tempo == want, (tr.tempo, want)
        assert "trainer done" in str(app.query_one("#header").render())
        assert "target 70" in app.message
        assert app.doc.song.tempo == 100 and not app.doc.dirty  # practice is not an edit
        await pilot.press("T")  # off: back to the song's tempo
        assert tr.tempo == 100 and app.practice.trainer is None


def test_the_metronome_follows_the_meter():
    from drumtutor.core.audio.mixer import VoiceBank
    from drumtutor.core.audio.schedule import Program, Score

    for meter, beats in ((Meter(6, 8), [0, 12]), (Meter(7, 8), [0, 8, 16]),
                         (Meter(5, 4), [0, 8, 16, 24, 32])):
        song = Song(meter=meter, blocks=[Block(length=meter.bar_steps),
                                         Block(length=meter.bar_steps)])
        score = Score.from_song(None, song)
        assert score.bar_ticks == meter.bar_steps * 3
        got = score.beat_ticks(0, score.length_ticks)
        bar = meter.bar_steps
        assert got == [((b + k * bar) * 3, b == 0) for k in range(2) for b in beats]
        prog = Program(VoiceBank(RATE), score, 100.0, True, None)
        ci = prog.count_in()
        assert list(ci.tick) == [b * 3 - bar * 3 for b in beats]
    # A short block (a fill of half a bar) is a bar of its own: its first beat accented.
    song = Song(meter=Meter(4, 4), blocks=[Block(length=16), Block(length=32)])
    ticks = Score.from_song(None, song).beat_ticks(0, 48 * 3)
    assert ticks[:3] == [(0, True), (24, False), (48, True)]


async def test_six_eight_and_seven_eight_grooves_entered_played_and_saved(rock, tmp_path,
                                                                        monkeypatch):
    from tests.tui.test_grid_editing import _go

    monkeypatch.chdir(tmp_path)
    kit, _ = rock
    for meter, beats in (("6/8", [0, 12]), ("7/8", [0, 8, 16])):
        song = Song(title="new", blocks=[Block()])
        tr = _transport(kit, song)
        app = make_app(kit, song, transport=tr)
        async with app.run_test(size=SIZE) as pilot:
            await pilot.press("M")
            await choose(pilot, meter)
            m = app.doc.song.meter
            assert str(m) == meter and app.doc.song.blocks[0].length == m.bar_steps
            # Kick on each beat (w jumps by beat), hi-hat eighths by fill.
            await _go(pilot, app, "kick/pedal", 0)
            for _ in beats:
                await pilot.press("space", "w")
            await _go(pilot, app, "hihat/bow", 0)
            await pilot.press("f")
            await answer(pilot, "4")
            notes = app.doc.song.blocks[0].notes
            assert sorted(s for h, s in notes if h == "kick/pedal") == beats
            # Triplet offsets are refused in these meters, with the reason.
            await pilot.press("full_stop")
            assert "no triplet offsets" in app.message
            # Played: the transport's events follow the edit; the mix is not silent.
            await wait_until(pilot, lambda a=app: a.sticking_revision == a.doc.revision)
            await pilot.press("f5")
            audio = _advance(tr, 1.0)
            assert np.abs(audio).max() > 0.01
            await pilot.press("f5", "f12")
            await answer(pilot, f"groove-{meter[0]}")
            assert app.message == f"saved groove-{meter[0]}.toml", app.message
        saved, _ = load_song(tmp_path / f"groove-{meter[0]}.toml")
        assert str(saved.meter) == meter and saved.blocks == app.doc.song.blocks


def test_parse_trainer_and_blocks():
    from drumtutor.tui.practice import parse_blocks, parse_trainer

    t = parse_trainer("60 +5 2 100")
    assert (t.start, t.step, t.every, t.target) == (60, 5, 2, 100)
    assert [t.passed() for _ in range(4)] == [False, True, False, True] and t.bpm == 70
    assert parse_blocks("all", 16) == (0, 15) and parse_blocks("3 - 5", 16) == (2, 4)
    assert parse_blocks("4", 16) == (3, 3)
    for bad in ("0-3", "5-3", "x", "17"):
        try:
            parse_blocks(bad, 16)
        except ValueError:
            continue
        raise AssertionError(bad)
    assert Note().hand is None


async def test_count_in_of_a_loop_keeps_the_grid_on_the_loop(rock):
    """Counting in before looped block 3, the playhead is nowhere (not in block 2)."""
    kit, song = rock
    tr = _transport(kit, song)
    app = make_app(kit, song, transport=tr)
    async with app.run_test(size=SIZE) as pilot:
        await pilot.press("f4", "n", "n", "f6")
        assert tr.playing and tr.position_seconds() < tr._prog.seconds(tr._prog.span(2)[0])
        _advance(tr, 0.5)
        assert app.play_position() is None
        app._tick()
        assert app.grid.block == 2 and app.grid.play_at is None
        _advance(tr, 2.5)  # past the count-in bar at 100 BPM
        assert app.play_position()[0] == 2


async def test_a_long_title_is_elided_and_the_rest_stays(rock):
    kit, song = rock
    song.title = "A very long title " * 17
    app = make_app(kit, song)
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("down", "space")
        header = str(app.query_one("#header").render())
        assert "● modified" in header and "100 BPM 4/4" in header and "…" in header
        assert len(header) <= 80
