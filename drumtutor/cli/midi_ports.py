"""``drumtutor midi-ports``: the MIDI inputs a kit can be recorded from."""
from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser(
        "midi-ports", help="list the MIDI inputs (raw devices and sequencer ports)",
        description="List the raw MIDI devices (/dev/snd/midiC*D*, read directly) and, when "
                    "python-rtmidi is installed (pip install 'drumtutor[midi]'), the ALSA "
                    "sequencer's input ports. Either name works as `record --midi-in PORT`.")
    p.add_argument("--json", action="store_true", help="one JSON object")
    p.set_defaults(func=run)


def run(args) -> int:
    from drumtutor.core.listen.ports import list_inputs

    found = list_inputs()
    if args.json:
        print(json.dumps({"raw": found.raw, "sequencer": found.sequencer,
                          "looked_at": found.looked_at, "notes": found.notes}, indent=1))
        return 0
    if found.empty:
        print("no MIDI inputs found (looked at: " + "; ".join(found.looked_at) + ")")
    for path in found.raw:
        print(f"raw        {path}")
    for name in found.sequencer:
        print(f"sequencer  {name}")
    for note in found.notes:
        print(f"note: {note}")
    return 0
