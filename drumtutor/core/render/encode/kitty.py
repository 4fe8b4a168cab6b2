"""The kitty graphics protocol: a frame is sent as zlib-compressed RGB under one image id,
placed in one of two ways:

- **Unicode placeholders** (kitty 0.28 and later, Ghostty): a virtual placement (``U=1``)
  and the cells of the view pane hold placeholder characters (U+10EEEE) naming that id in
  their foreground colour, written once, not per frame. Inside tmux the same commands
  travel in passthrough wrappers and the placeholders are ordinary text to tmux.
- **a direct placement** (older kitty such as Debian 12's 0.26, WezTerm, Konsole, which
  answer the protocol's query but refuse or ignore ``U=1``): placement id 1 at the cursor,
  which the caller puts at the pane's corner, ``C=1`` so the cursor stays where it was.

Either way the next frame under the same id replaces the image in place: frames are never
stacked.

Facts from the protocol's documentation
(https://sw.kovidgoyal.net/kitty/graphics-protocol/): APC ``ESC _ G keys ; base64 ESC \\``,
payload chunks of at most 4096 base64 bytes with ``m=1`` on all but the last, ``o=z`` for
zlib, ``q=2`` to silence replies, ``a=d,d=I`` to delete an image and free its data, the
row/column diacritics of ``rowcolumn-diacritics.txt`` (below, as ranges).
"""
from __future__ import annotations

import base64
import re
import zlib

import numpy as np

APC = "\x1b_G"
ST = "\x1b\\"
CHUNK = 4096
PLACEHOLDER = "\U0010EEEE"

# rowcolumn-diacritics.txt of the kitty documentation, as (first, last) code point runs:
# the n-th character is the diacritic for row / column n.
_DIACRITIC_RUNS = (
    (0x0305, 0x0305), (0x030D, 0x030E), (0x0310, 0x0310), (0x0312, 0x0312),
    (0x033D, 0x033F), (0x0346, 0x0346), (0x034A, 0x034C), (0x0350, 0x0352),
    (0x0357, 0x0357), (0x035B, 0x035B), (0x0363, 0x036F), (0x0483, 0x0487),
    (0x0592, 0x0595), (0x0597, 0x0599), (0x059C, 0x05A1), (0x05A8, 0x05A9),
    (0x05AB, 0x05AC), (0x05AF, 0x05AF), (0x05C4, 0x05C4), (0x0610, 0x0617),
    (0x0657, 0x065B), (0x065D, 0x065E), (0x06D6, 0x06DC), (0x06DF, 0x06E2),
    (0x06E4, 0x06E4), (0x06E7, 0x06E8), (0x06EB, 0x06EC), (0x0730, 0x0730),
    (0x0732, 0x0733), (0x0735, 0x0736), (0x073A, 0x073A), (0x073D, 0x073D),
    (0x073F, 0x0741), (0x0743, 0x0743), (0x0745, 0x0745), (0x0747, 0x0747),
    (0x0749, 0x074A), (0x07EB, 0x07F1), (0x07F3, 0x07F3), (0x0816, 0x0819),
    (0x081B, 0x0823), (0x0825, 0x0827), (0x0829, 0x082D), (0x0951, 0x0951),
    (0x0953, 0x0954), (0x0F82, 0x0F83), (0x0F86, 0x0F87), (0x135D, 0x135F),
    (0x17DD, 0x17DD), (0x193A, 0x193A), (0x1A17, 0x1A17), (0x1A75, 0x1A7C),
    (0x1B6B, 0x1B6B), (0x1B6D, 0x1B73), (0x1CD0, 0x1CD2), (0x1CDA, 0x1CDB),
    (0x1CE0, 0x1CE0), (0x1DC0, 0x1DC1), (0x1DC3, 0x1DC9), (0x1DCB, 0x1DCC),
    (0x1DD1, 0x1DE6), (0x1DFE, 0x1DFE), (0x20D0, 0x20D1), (0x20D4, 0x20D7),
    (0x20DB, 0x20DC), (0x20E1, 0x20E1), (0x20E7, 0x20E7), (0x20E9, 0x20E9),
    (0x20F0, 0x20F0), (0x2CEF, 0x2CF1), (0x2DE0, 0x2DFF), (0xA66F, 0xA66F),
    (0xA67C, 0xA67D), (0xA6F0, 0xA6F1), (0xA8E0, 0xA8F1), (0xAAB0, 0xAAB0),
    (0xAAB2, 0xAAB3), (0xAAB7, 0xAAB8), (0xAABE, 0xAABF), (0xAAC1, 0xAAC1),
    (0xFE20, 0xFE26), (0x10A0F, 0x10A0F), (0x10A38, 0x10A38), (0x1D185, 0x1D189),
    (0x1D1AA, 0x1D1AD), (0x1D242, 0x1D244),
)
DIACRITICS = tuple(chr(c) for a, b in _DIACRITIC_RUNS for c in range(a, b + 1))
MAX_CELLS = len(DIACRITICS)  # rows and columns a placement can span


def command(keys: str, payload: str = "") -> str:
    return f"{APC}{keys};{payload}{ST}" if payload else f"{APC}{keys}{ST}"


def frame(image: np.ndarray, image_id: int, cols: int, rows: int, level: int = 1,
          wrap=None, placeholders: bool = True) -> str:
    """Transmit ``image`` under ``image_id`` and place it over ``cols`` x ``rows`` cells
    (the terminal scales it): virtually for placeholders, else at the cursor. Replaces any
    earlier frame of that id. ``wrap`` (e.g. ``tmux_passthrough``) is applied to each
    command."""
    h, w = image.shape[:2]
    data = zlib.compress(np.ascontiguousarray(image[..., :3], dtype=np.uint8).tobytes(), level)
    b64 = base64.standard_b64encode(data).decode("ascii")
    place = "U=1" if placeholders else "p=1,C=1"
    keys = f"a=T,{place},i={image_id},f=24,s={w},v={h},c={cols},r={rows},o=z,q=2"
    parts = [b64[i:i + CHUNK] for i in range(0, len(b64), CHUNK)] or [""]
    out = []
    for n, part in enumerate(parts):
        more = 1 if n < len(parts) - 1 else 0
        cmd = command(f"{keys},m={more}" if n == 0 else f"m={more}", part)
        out.append(wrap(cmd) if wrap else cmd)
    return "".join(out)


def placeholders_supported(version: str | None) -> bool:
    """Whether the terminal that answered XTVERSION with ``version`` draws Unicode
    placeholders: kitty from 0.28 (its changelog), Ghostty. Anything else that speaks the
    protocol (WezTerm, Konsole, an older kitty, a terminal that does not say) gets direct
    placements, which every implementation draws."""
    if not version:
        return False
    v = version.strip().lower()
    if v.startswith("ghostty"):
        return True
    m = re.match(r"kitty\((\d+)\.(\d+)", v)
    return bool(m) and (int(m.group(1)), int(m.group(2))) >= (0, 28)


def delete(image_id: int) -> str:
    """Delete the image, its placements and its data."""
    return command(f"a=d,d=I,i={image_id},q=2")


def query(image_id: int = 31) -> str:
    """The capability query: a 1x1 image the terminal only checks (``a=q``)."""
    return command(f"i={image_id},s=1,v=1,a=q,t=d,f=24", "AAAA")


def id_colour(image_id: int) -> tuple[int, int, int]:
    """The 24-bit foreground colour naming ``image_id`` in placeholder cells."""
    return (image_id >> 16) & 255, (image_id >> 8) & 255, image_id & 255


def placeholder_lines(cols: int, rows: int) -> list[str]:
    """One string of ``cols`` cells per row: the first cell names its row and column 0;
    the cells after it continue the row (the terminal counts the columns on)."""
    if cols > MAX_CELLS or rows > MAX_CELLS:
        raise ValueError(f"a placement spans at most {MAX_CELLS} cells each way")
    rest = PLACEHOLDER * (cols - 1)
    return [PLACEHOLDER + DIACRITICS[r] + DIACRITICS[0] + rest for r in range(rows)]


def tmux_passthrough(sequence: str) -> str:
    """Wrap ``sequence`` so tmux (with ``allow-passthrough on``) hands it to the outer
    terminal: ``ESC P tmux; ... ESC \\`` with every ESC inside doubled."""
    return "\x1bPtmux;" + sequence.replace("\x1b", "\x1b\x1b") + ST
