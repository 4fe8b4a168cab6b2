"""The mixing kernel: numba over flat arrays, one call per output block.

Input events are sorted by onset (absolute sample index). Voice state lives in plain arrays
owned by the caller, so a stream can be mixed block by block and gives, sample for sample,
what one long call gives: the per-sample sum always runs over voice slots in slot order and
slot assignment depends only on the events, never on where the block boundaries fall.

Voice limit: at most ``max_voices`` voices *play* at once. A stroke arriving when all of
them play cuts the one started earliest: it fades out linearly over ``steal_fade`` samples
(no click) in one of the extra slots, so the voice array has twice ``max_voices`` slots.
Mute groups (hi-hat choke): a voice whose ``off_by`` equals a new event's ``group`` fades
out over ``choke_fade`` samples.
"""
from __future__ import annotations

# The voice state is plain arrays (``drumtutor.core.audio.voices``), shared with the numpy mixer that
# renders files without loading numba.
from drumtutor.core.audio.voices import FADING, FREE, PLAYING, VoiceState  # noqa: F401
from drumtutor.core.compiled.lazyjit import njit


@njit(cache=True)
def _start_fade(st, fade_left, fade_scale, v, n):
    """Fade voice ``v`` to silence over ``n`` samples: its gain factor is
    ``fade_left * fade_scale``, falling by ``fade_scale`` each sample."""
    n = max(1, n)
    if st[v] == FADING:
        # Already fading: only ever shorten, continuing from the present gain.
        if fade_left[v] > n:
            fade_scale[v] = fade_left[v] * fade_scale[v] / n
            fade_left[v] = n
        return
    st[v] = FADING
    fade_left[v] = n
    fade_scale[v] = 1.0 / n


@njit(cache=True)
def _render_voice(out, a, b, v, st, sound, pos, fade_left, fade_scale, gl, gr, snd_off, snd_len,
                  data):
    s = sound[v]
    p = pos[v]
    length = snd_len[s]
    m = min(b - a, length - p)
    base = snd_off[s] + p
    g_l = gl[v]
    g_r = gr[v]
    if st[v] == PLAYING:
        for i in range(m):
            out[a + i, 0] += data[base + i, 0] * g_l
            out[a + i, 1] += data[base + i, 1] * g_r
    else:
        k = min(m, fade_left[v])
        fl = fade_left[v]
        inv = fade_scale[v]
        for i in range(k):
            f = (fl - i) * inv
            out[a + i, 0] += data[base + i, 0] * (g_l * f)
            out[a + i, 1] += data[base + i, 1] * (g_r * f)
        fade_left[v] = fl - k
        if fade_left[v] <= 0:
            st[v] = FREE
            return
    pos[v] = p + m
    if pos[v] >= length:
        st[v] = FREE


@njit(cache=True)
def mix_block(out, start, ev_onset, ev_sound, ev_gl, ev_gr, ev_group, ev_offby, e0,
              snd_off, snd_len, data,
              st, sound, pos, seq, off_by, fade_left, fade_scale, gl, gr, counters,
              max_voices, steal_fade, choke_fade):
    """Add the block [start, start + len(out)) into ``out`` (float32[n, 2]).

    Starts events from index ``e0`` whose onset falls before the block's end and returns
    the index of the first event not yet started. An event whose onset lies before
    ``start`` (a late event) starts part-way into its sound, so timing stays exact.
    """
    n = out.shape[0]
    end = start + n
    cap = st.shape[0]
    n_ev = ev_onset.shape[0]
    cur = start
    e = e0
    while True:
        if e < n_ev and ev_onset[e] < end:
            nxt = max(ev_onset[e], cur)
        else:
            nxt = end
        if nxt > cur:
            for v in range(cap):
                if st[v] != FREE:
                    _render_voice(out, cur - start, nxt - start, v, st, sound, pos, fade_left,
                                  fade_scale, gl, gr, snd_off, snd_len, data)
            cur = nxt
        if cur >= end:
            break
        while e < n_ev and ev_onset[e] <= cur:
            snd = ev_sound[e]
            skip = cur - ev_onset[e]
            if snd < 0 or skip >= snd_len[snd]:
                e += 1
                continue
            grp = ev_group[e]
            if grp >= 0:
                for v in range(cap):
                    if st[v] == PLAYING and off_by[v] == grp:
                        _start_fade(st, fade_left, fade_scale, v, choke_fade)
            playing = 0
            oldest = -1
            for v in range(cap):
                if st[v] == PLAYING:
                    playing += 1
                    if oldest < 0 or seq[v] < seq[oldest]:
                        oldest = v
            if playing >= max_voices:
                _start_fade(st, fade_left, fade_scale, oldest, steal_fade)
            slot = -1
            for v in range(cap):
                if st[v] == FREE:
                    slot = v
                    break
            if slot < 0:
                # Every slot busy (more than max_voices strokes inside one fade): cut the
                # fade closest to its end.
                for v in range(cap):
                    if st[v] == FADING and (slot < 0 or fade_left[v] < fade_left[slot]):
                        slot = v
            st[slot] = PLAYING
            sound[slot] = snd
            pos[slot] = skip
            seq[slot] = counters[0]
            counters[0] += 1
            off_by[slot] = ev_offby[e]
            gl[slot] = ev_gl[e]
            gr[slot] = ev_gr[e]
            e += 1
    return e
