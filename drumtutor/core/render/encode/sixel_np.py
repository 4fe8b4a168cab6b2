"""The sixel band encoder of ``drumtutor.core.render.encode.sixel`` in numpy.

The compiled encoder needs numba, whose import alone holds ~90 MiB (docs/decisions/0013):
an app showing sixel images would hold it idle only to draw a still frame. While numba is
not loaded (``drumtutor.core.compiled.lazyjit.loaded()``) ``sixel`` takes this instead; it writes the same
bytes (tests/encode/test_encoders.py compares them frame by frame).

How: every pixel adds its row's bit to its colour's column in its band; the passes of a
band (colours side by side share one) are chosen in Python, a few thousand small steps a
frame; then the characters of every colour's stretch, the runs in them and the bytes of
the whole image (``#n`` headers, ``!n`` runs, ``$`` and ``-``) are laid out with numpy.
"""
from __future__ import annotations

from bisect import bisect_left

import numpy as np

NONE = 255  # not a palette index (at most 255 colours: 0..254): the last band's padding


def _digits(v: np.ndarray) -> np.ndarray:
    """How many decimal digits each of ``v`` (>= 0) has."""
    return 1 + (v >= 10) + (v >= 100) + (v >= 1000) + (v >= 10000)


def _put_numbers(buf: np.ndarray, at: np.ndarray, v: np.ndarray, nd: np.ndarray) -> None:
    """Write the decimal digits of ``v`` (``nd`` of them) into ``buf`` from ``at`` on."""
    for d in range(int(nd.max(initial=0))):
        has = nd > d
        power = 10 ** (nd[has] - 1 - d)
        buf[at[has] + d] = 48 + (v[has] // power) % 10


def encode_bands(idx: np.ndarray) -> str:
    """The sixel bands of palette indices ``idx`` (H, W) uint8: ``#n`` passes, runs as
    ``!n``, ``$`` between passes of a band, ``-`` after each band."""
    h, w = idx.shape
    bands = (h + 5) // 6
    if w == 0 or h == 0:
        return "-" * bands
    pad = np.full((bands * 6, w), NONE, np.uint8)
    pad[:h] = idx
    # One row of bits per (band, colour) that occurs: the band's colours, found by count.
    keys = (np.arange(bands, dtype=np.int64)[:, None, None] * 256
            + pad.reshape(bands, 6, w))
    seen = np.bincount(keys.ravel(), minlength=bands * 256).reshape(bands, 256)
    seen[:, NONE] = 0
    inst_band_all, inst_col_all = np.nonzero(seen)
    slot = np.full((bands, 256), -1, np.int64)
    slot[inst_band_all, inst_col_all] = np.arange(len(inst_band_all))
    inst = slot[np.arange(bands)[:, None, None], pad.reshape(bands, 6, w)]
    n_inst = len(inst_band_all)
    inst = np.where(inst >= 0, inst, n_inst).ravel()  # the padding's pixels: one row more
    xs = np.broadcast_to(np.arange(w), (bands, 6, w)).ravel()
    row_bit = np.broadcast_to((1 << np.arange(6, dtype=np.uint8))[None, :, None],
                              (bands, 6, w)).ravel()
    # Each (band, colour, column) gets each row's bit once, so adding them is or-ing them.
    bits = np.zeros((n_inst + 1) * w, np.uint8)
    np.add.at(bits, inst * w + xs, row_bit)
    bits = bits.reshape(n_inst + 1, w)
    first_s = np.full(n_inst + 1, w)
    last_s = np.full(n_inst + 1, -1)
    np.minimum.at(first_s, inst, xs)
    np.maximum.at(last_s, inst, xs)
    first_s, last_s = first_s[:-1], last_s[:-1]
    # The passes, as the compiled encoder makes them: in each, repeatedly the colour that
    # starts first at or after where the last one ended (lowest index among equals).
    inst_slot, inst_from, inst_sep = [], [], []
    bounds = np.searchsorted(inst_band_all, np.arange(bands + 1))
    order = np.lexsort((inst_col_all, first_s, inst_band_all))  # by band, start, colour
    f_all, l_all = first_s.tolist(), last_s.tolist()
    for b in range(bands):
        # (start, colour, slot) by start, colour: a pass takes the first at or after x.
        left = [(f_all[s], int(inst_col_all[s]), s) for s in order[bounds[b]:bounds[b + 1]]]
        while left:
            x, i = 0, 0
            while True:
                i = bisect_left(left, (x,), i)
                if i == len(left):
                    break
                s = left.pop(i)[2]
                inst_slot.append(s)
                inst_from.append(x)
                inst_sep.append(0)
                x = l_all[s] + 1
            inst_sep[-1] = 36 if left else 45  # $ another pass follows, - the band ends
    slot_i = np.array(inst_slot)
    col_i = inst_col_all[slot_i]
    x0 = np.array(inst_from)
    sep = np.array(inst_sep)
    n_out = len(slot_i)
    # The columns where each stretch has bits, in the order the stretches are written:
    # a run of equal sixels is a run of such columns side by side, and the columns
    # between them (and before the colour's first, from where the pass stood) are a run
    # of '?'. Only the columns with bits are touched, not every column of every pass.
    e_slot, e_x = np.divmod(np.flatnonzero(bits[:-1]), w)
    count = np.bincount(e_slot, minlength=n_inst)
    begin = np.cumsum(count) - count
    k = count[slot_i]
    within = np.arange(int(k.sum())) - np.repeat(np.cumsum(k) - k, k)
    pick = np.repeat(begin[slot_i], k) + within
    owner = np.repeat(np.arange(n_out), k)
    ex = e_x[pick]
    ev = bits[e_slot[pick], ex].astype(np.int64) + 63
    new_owner = np.ones(len(ex), bool)
    new_owner[1:] = owner[1:] != owner[:-1]
    starts_run = new_owner.copy()
    starts_run[1:] |= (ex[1:] != ex[:-1] + 1) | (ev[1:] != ev[:-1])
    r_first = np.flatnonzero(starts_run)
    run_len = np.diff(np.concatenate((r_first, [len(ex)])))
    prev_end = np.where(new_owner[r_first], x0[owner[r_first]],
                        ex[np.maximum(r_first - 1, 0)] + 1)
    gap = ex[r_first] - prev_end
    # Tokens: each run's gap of '?' (if any) and then the run itself.
    t_len = np.stack([gap, run_len], axis=1).ravel()
    t_char = np.stack([np.full(len(r_first), 63), ev[r_first]], axis=1).ravel()
    t_owner = np.repeat(owner[r_first], 2)
    keep = t_len > 0
    r_len, r_char, r_owner = t_len[keep], t_char[keep], t_owner[keep]
    long = r_len > 3
    r_nd = _digits(r_len)
    r_bytes = np.where(long, 2 + r_nd, r_len)
    # Bytes: each stretch is its header (#n), its runs, then its separator if any.
    c_nd = _digits(col_i)
    head = 1 + c_nd
    run_total = np.bincount(r_owner, weights=r_bytes, minlength=n_out).astype(np.int64)
    size = head + run_total + (sep > 0)
    s_off = np.cumsum(size) - size
    buf = np.empty(int(size.sum()), np.uint8)
    buf[s_off] = 35  # #
    _put_numbers(buf, s_off + 1, col_i, c_nd)
    has_sep = sep > 0
    buf[(s_off + head + run_total)[has_sep]] = sep[has_sep]
    # Runs in order: offset = the stretch's runs' start + the bytes of its earlier runs.
    before = np.cumsum(r_bytes) - r_bytes
    first_run = np.concatenate(([0], np.flatnonzero(np.diff(r_owner)) + 1))
    base = np.repeat(before[first_run], np.diff(np.concatenate((first_run, [len(r_owner)]))))
    r_off = (s_off + head)[r_owner] + before - base
    lo = r_off[long]
    buf[lo] = 33  # !
    _put_numbers(buf, lo + 1, r_len[long], r_nd[long])
    buf[lo + 1 + r_nd[long]] = r_char[long]
    short = ~long
    k = r_len[short]
    at = np.repeat(r_off[short], k) + (np.arange(int(k.sum())) - np.repeat(np.cumsum(k) - k, k))
    buf[at] = np.repeat(r_char[short], k)
    return buf.tobytes().decode("ascii")
