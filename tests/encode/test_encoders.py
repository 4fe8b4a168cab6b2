"""Each encoder's output decoded back to pixels and compared with the frame."""
from __future__ import annotations

import numpy as np

from drumtutor.core.render.encode import kitty, sixel, sixel_np
from tests.encode.decoders import kitty_commands, kitty_images, sixel_image, tmux_unwrap


# ---- sixel ---------------------------------------------------------------------------
def test_sixel_of_few_colours_decodes_to_the_frame(flat):
    out = sixel.encode(flat)
    assert out.startswith("\x1bPq") and out.endswith("\x1b\\")
    back = sixel_image(out)
    assert back.shape == flat.shape
    # Only the palette's percent steps (255/100) separate the colours.
    assert np.abs(back.astype(int) - flat).max() <= 2


def test_sixel_of_a_rendered_frame_is_close_everywhere(rendered):
    back = sixel_image(sixel.encode(rendered))
    assert back.shape == rendered.shape
    err = np.abs(back.astype(int) - rendered).max(axis=2)
    assert err.mean() < 4.0
    assert np.percentile(err, 99) < 24
    # Every pixel was drawn (a black pixel in the frame would be ambiguous: there is none).
    assert (rendered.max(axis=2) > 0).all() and (back.max(axis=2) > 0).all()


def test_sixel_palette_stays_within_255_colours():
    rng = np.random.default_rng(1)
    noise = rng.integers(0, 256, (30, 40, 3), dtype=np.uint8)
    idx, pal = sixel.palette(noise)
    assert len(pal) <= 255 and idx.max() < len(pal)
    back = sixel_image(sixel.encode(noise))
    assert back.shape == noise.shape
    # Noise is the worst case for 255 colours; still each pixel is its own box's mean.
    assert np.abs(back.astype(int) - noise).mean() < 30


def test_sixel_runs_are_compressed(flat):
    out = sixel.encode(np.broadcast_to(np.array([9, 99, 199], np.uint8), (12, 300, 3)).copy())
    assert "!300~" in out  # one run of 300 full sixels per band
    assert len(out) < 80


def test_sixel_without_numba_writes_the_same_bytes(flat, rendered):
    """An app that has not loaded numba encodes with numpy (sixel_np): byte for byte what
    the compiled encoder writes, for a rendered frame, few colours with a partial last
    band, noise (every colour in every band, many passes) and a single pixel."""
    rng = np.random.default_rng(7)
    frames = [rendered, flat, rng.integers(0, 256, (20, 33, 3), dtype=np.uint8),
              np.full((1, 1, 3), 77, np.uint8), rendered[:, ::-1].copy()]
    for frame in frames:
        idx, _ = sixel.palette(frame)
        idx = np.ascontiguousarray(idx)
        assert sixel_np.encode_bands(idx) == sixel._bands_compiled(idx)
    # Colours side by side share a pass; one that starts under another takes the next.
    idx = np.zeros((6, 10), np.uint8)
    idx[:, 4:] = 1
    idx[3:, 2:7] = 2
    assert sixel_np.encode_bands(idx) == sixel._bands_compiled(idx)
    assert sixel_np.encode_bands(np.zeros((7, 0), np.uint8)) == "--"


# ---- kitty ---------------------------------------------------------------------------
def test_kitty_frame_decodes_to_the_exact_frame(rendered):
    out = kitty.frame(rendered, 4242, cols=20, rows=6)
    images = kitty_images(out)
    assert len(images) == 1
    keys, pixels = images[0]
    assert np.array_equal(pixels, rendered)
    assert keys["a"] == "T" and keys["U"] == "1" and keys["i"] == "4242"
    assert (keys["c"], keys["r"], keys["q"]) == ("20", "6", "2")
    cmds = kitty_commands(out)
    assert all(len(p) <= kitty.CHUNK for _, p in cmds)
    assert [k.get("m") for k, _ in cmds] == ["1"] * (len(cmds) - 1) + ["0"]


def test_kitty_frames_of_one_id_replace_each_other(rendered):
    """Two frames: both transmitted under the same id (the terminal replaces the first)."""
    a = kitty.frame(rendered, 7, 20, 6)
    b = kitty.frame(rendered[::-1].copy(), 7, 20, 6)
    ids = {keys["i"] for keys, _ in kitty_images(a + b)}
    assert ids == {"7"}
    assert kitty_commands(kitty.delete(7)) == [({"a": "d", "d": "I", "i": "7", "q": "2"}, "")]


def test_kitty_placeholders_name_rows_and_columns():
    lines = kitty.placeholder_lines(5, 3)
    assert len(lines) == 3
    for r, line in enumerate(lines):
        assert line[0] == kitty.PLACEHOLDER
        assert line[1] == kitty.DIACRITICS[r] and line[2] == kitty.DIACRITICS[0]
        assert line[3:] == kitty.PLACEHOLDER * 4
    assert kitty.DIACRITICS[0] == "\u0305" and len(kitty.DIACRITICS) == 297
    assert kitty.id_colour(0x0A0B0C) == (10, 11, 12)


def test_kitty_in_tmux_passthrough(rendered):
    wrapped = kitty.frame(rendered, 9, 20, 6, wrap=kitty.tmux_passthrough)
    assert wrapped.startswith("\x1bPtmux;\x1b\x1b_G")
    (_keys, pixels), = kitty_images(tmux_unwrap(wrapped))
    assert np.array_equal(pixels, rendered)


# ---- half-blocks ---------------------------------------------------------------------
def test_halfblocks_decode_to_the_frame_at_six_bits(rendered):
    from drumtutor.tui.halfblock import UPPER_HALF, HalfBlockEncoder

    strips = HalfBlockEncoder().strips(rendered)
    h, w = rendered.shape[:2]
    assert len(strips) == h // 2
    back = np.zeros((h // 2 * 2, w, 3), np.uint8)
    for y, strip in enumerate(strips):
        x = 0
        for seg in strip:
            assert set(seg.text) == {UPPER_HALF}
            top = seg.style.color.get_truecolor()
            bottom = seg.style.bgcolor.get_truecolor()
            for _ in seg.text:
                back[2 * y, x] = tuple(top)
                back[2 * y + 1, x] = tuple(bottom)
                x += 1
        assert x == w
    assert np.array_equal(back, rendered[: h // 2 * 2] & 0xFC)
