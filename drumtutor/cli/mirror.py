"""``drumtutor mirror KIT -o OUT.toml``: the left-handed mirror of a kit."""
from __future__ import annotations

import sys
from pathlib import Path

from drumtutor.cli import outputs


def register(sub) -> None:
    p = sub.add_parser("mirror", help="write the left-handed mirror of a kit (with its sounds)")
    p.add_argument("kit", metavar="KIT")
    outputs.add(p, "OUT.toml", "kit file to write (atomically), its sounds copied into "
                "OUT-sounds/")
    p.set_defaults(func=run)


def run(args) -> int:
    from drumtutor.core.kit.files import load_kit, save_kit
    from drumtutor.core.kit.ops import mirror_kit

    outputs.check(args, kit=True)
    kit = load_kit(args.kit)
    out = mirror_kit(kit)
    out.name = Path(args.output).stem if out.name == kit.name else out.name
    # The mirror keeps the original's sounds: they are copied from its sounds folder
    # (confined to it) into the new kit's.
    for w in save_kit(out, args.output, source_dir=kit.sounds_dir):
        print(f"warning: {w}", file=sys.stderr)
    print(f"wrote {args.output} (left-handed mirror of {kit.name})")
    return 0
