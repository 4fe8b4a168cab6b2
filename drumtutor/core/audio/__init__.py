"""Sound: the project's drum synthesiser (``synth``), sample loading (``samples``), the
voice bank and mixer (``mixer``, numba kernel in ``kernel``), what a song sounds like at a
tempo (``schedule``), offline render (``render``, WAV in ``wav``), and the live stream
(``feed``, device in ``output``; the transport is ``drumtutor.core.audio.transport``)."""
