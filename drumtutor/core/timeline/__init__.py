"""The timeline: every stroke of a song with its time (``strokes``), and the tempo map
that turns ticks into seconds (``tempomap``)."""
