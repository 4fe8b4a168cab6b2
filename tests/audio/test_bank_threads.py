"""A VoiceBank shared by the audio thread (which packs its sounds every block) and a thread
that adds sounds to it (the metronome's clicks, added when a program with clicks is first
built, outside the transport's lock): the packed sounds must never miss one that was added.
A stale pack once let an event name a sound past its end: an IndexError in the numpy
mixer, a segfault in the compiled one (tests/audio/test_transport.py's threads test)."""
from __future__ import annotations

import threading
import time

import numpy as np

from drumtutor.core.audio.mixer import VoiceBank
from drumtutor.core.audio.samples import sound_from_array
from drumtutor.core.audio.schedule import METRONOME_ACCENT, METRONOME_BEAT, ensure_metronome

RATE = 44100


def test_sounds_added_while_another_thread_packs_are_all_packed():
    tone = sound_from_array(np.zeros(20_000, np.float32), RATE)  # packing takes a while
    for _round in range(200):
        bank = VoiceBank(RATE)
        bank.add_sound(tone)
        done = threading.Event()

        def pack(bank=bank, done=done):
            while not done.is_set():
                bank.packed()

        th = threading.Thread(target=pack)
        th.start()
        for _ in range(4):
            time.sleep(0.0002)  # let the packer run between the additions
            bank.add_sound(tone)
        done.set()
        th.join()
        offs, lens, _ = bank.packed()
        assert len(lens) == len(offs) == len(bank.sounds) == 5


def test_the_metronome_is_added_once_and_whole_from_two_threads():
    for _round in range(100):
        bank = VoiceBank(RATE)
        seen = []

        def add(bank=bank, seen=seen):
            ensure_metronome(bank)
            seen.append((METRONOME_ACCENT in bank.voices, METRONOME_BEAT in bank.voices))

        threads = [threading.Thread(target=add) for _ in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert seen == [(True, True), (True, True)]  # neither returned before both clicks
        assert len(bank.sounds) == 2  # added once
