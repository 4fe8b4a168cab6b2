"""The mixing kernel of ``drumtutor.core.audio.kernel`` in numpy: the same voices, steals, chokes and
fades, and the same samples bit for bit, without numba.

The offline render uses it: numba's import alone holds ~150 MiB, more than a whole
streamed render of any length needs. Bit equality holds because every sample's sum runs
over the voice slots in slot order, as in the kernel, and every product is taken in the
same precision: float32 x float32 for a playing voice; for a fading one the gain factor
``(fade_left - i) x fade_scale`` in float64, the sum in float64 rounded to float32.
The per-event decisions (which slot, which voice to steal) are plain Python over the same
arrays; the per-sample work is vectorised over each stretch between two onsets.
"""
from __future__ import annotations

import numpy as np

from drumtutor.core.audio.voices import FADING, FREE, PLAYING, VoiceState


def start_fade(st: VoiceState, v: int, n: int) -> None:
    """Fade voice ``v`` to silence over ``n`` samples (as the kernel's ``_start_fade``)."""
    n = max(1, int(n))
    if st.state[v] == FADING:
        if st.fade_left[v] > n:  # already fading: only ever shorten
            st.fade_scale[v] = st.fade_left[v] * st.fade_scale[v] / n
            st.fade_left[v] = n
        return
    st.state[v] = FADING
    st.fade_left[v] = n
    st.fade_scale[v] = 1.0 / n


def _render_voice(out: np.ndarray, a: int, b: int, v: int, st: VoiceState,
                  snd_off: np.ndarray, snd_len: np.ndarray, data: np.ndarray) -> None:
    s = st.sound[v]
    p = int(st.pos[v])
    m = min(b - a, int(snd_len[s]) - p)
    base = int(snd_off[s]) + p
    if st.state[v] == PLAYING:
        g = np.array((st.gain_l[v], st.gain_r[v]), np.float32)
        out[a:a + m] += data[base:base + m] * g
    else:
        fl = int(st.fade_left[v])
        k = min(m, fl)
        f = (fl - np.arange(k, dtype=np.int64)) * float(st.fade_scale[v])
        g = np.array((st.gain_l[v], st.gain_r[v]), np.float64)
        out[a:a + k] += data[base:base + k] * (f[:, None] * g)
        st.fade_left[v] = fl - k
        if fl - k <= 0:
            st.state[v] = FREE
            return
    st.pos[v] = p + m
    if p + m >= snd_len[s]:
        st.state[v] = FREE


def mix_block(out: np.ndarray, start: int, ev_onset: np.ndarray, ev_sound: np.ndarray,
              ev_gl: np.ndarray, ev_gr: np.ndarray, ev_group: np.ndarray,
              ev_offby: np.ndarray, e0: int, snd_off: np.ndarray, snd_len: np.ndarray,
              data: np.ndarray, st: VoiceState, max_voices: int, steal_fade: int,
              choke_fade: int) -> int:
    """Add the block [start, start + len(out)) into ``out``; returns the index of the first
    event not yet started (the kernel's ``mix_block``, same arguments in a ``VoiceState``)."""
    n = out.shape[0]
    end = start + n
    n_ev = ev_onset.shape[0]
    cur = start
    e = e0
    while True:
        nxt = max(int(ev_onset[e]), cur) if e < n_ev and ev_onset[e] < end else end
        if nxt > cur:
            for v in np.flatnonzero(st.state != FREE):
                _render_voice(out, cur - start, nxt - start, int(v), st, snd_off, snd_len, data)
            cur = nxt
        if cur >= end:
            break
        while e < n_ev and ev_onset[e] <= cur:
            snd = int(ev_sound[e])
            skip = cur - int(ev_onset[e])
            if snd < 0 or skip >= snd_len[snd]:
                e += 1
                continue
            grp = int(ev_group[e])
            if grp >= 0:
                for v in np.flatnonzero((st.state == PLAYING) & (st.off_by == grp)):
                    start_fade(st, int(v), choke_fade)
            playing = np.flatnonzero(st.state == PLAYING)
            if len(playing) >= max_voices:
                oldest = int(playing[np.argmin(st.seq[playing])])
                start_fade(st, oldest, steal_fade)
            free = np.flatnonzero(st.state == FREE)
            if len(free):
                slot = int(free[0])
            else:
                # Every slot busy (more than max_voices strokes inside one fade): cut the
                # fade closest to its end.
                fading = np.flatnonzero(st.state == FADING)
                slot = int(fading[np.argmin(st.fade_left[fading])])
            st.state[slot] = PLAYING
            st.sound[slot] = snd
            st.pos[slot] = skip
            st.seq[slot] = st.counters[0]
            st.counters[0] += 1
            st.off_by[slot] = ev_offby[e]
            st.gain_l[slot] = ev_gl[e]
            st.gain_r[slot] = ev_gr[e]
            e += 1
    return e
