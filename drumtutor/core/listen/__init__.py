"""The tutor listens: MIDI input from a kit, pads to hitpoints, takes and their scores.

* ``rawmidi``: a MIDI byte-stream parser and a reader for raw devices (``/dev/snd/midiC*D*``);
* ``ports``: the inputs there are (raw devices; ALSA sequencer ports through mido when
  python-rtmidi is installed) and opening one by name;
* ``padmap``: a pad's note to the kit's hitpoint, by the importer's pitch maps, and the
  pads the user taught (learn mode);
* ``recorder``: a take recorded from an input against a song's clock;
* ``score``: a take matched note by note to the written part and graded;
* ``take``: a take and its score saved in the user's data folder, and read back;
* ``progress``: the saved scores, day by day.

Below the timeline and the formats; nothing in the engine imports it.
"""
