"""Small decoders of what the encoders write, for the tests: back to pixels."""
from __future__ import annotations

import base64
import re
import zlib

import numpy as np

_APC = re.compile(r"\x1b_G([^;\x1b]*)(?:;([^\x1b]*))?\x1b\\")


def kitty_commands(stream: str) -> list[tuple[dict[str, str], str]]:
    """Every graphics command in ``stream``: (keys, payload)."""
    out = []
    for m in _APC.finditer(stream):
        keys = dict(kv.split("=", 1) for kv in m.group(1).split(",") if kv)
        out.append((keys, m.group(2) or ""))
    return out


def kitty_images(stream: str) -> list[tuple[dict[str, str], np.ndarray]]:
    """The images transmitted in ``stream`` (chunks joined): (first chunk's keys, pixels)."""
    images, keys, payload = [], None, []
    for k, p in kitty_commands(stream):
        if keys is None:
            if k.get("a") not in ("t", "T"):
                continue
            keys, payload = k, []
        payload.append(p)
        if k.get("m", "0") == "0":
            data = base64.standard_b64decode("".join(payload))
            if keys.get("o") == "z":
                data = zlib.decompress(data)
            w, h = int(keys["s"]), int(keys["v"])
            depth = 3 if keys.get("f", "32") == "24" else 4
            images.append((keys, np.frombuffer(data, np.uint8).reshape(h, w, depth)))
            keys = None
    return images


def tmux_unwrap(stream: str) -> str:
    """The sequences inside tmux passthrough wrappers (ESC doubled inside)."""
    out = []
    for m in re.finditer(r"\x1bPtmux;((?:[^\x1b]|\x1b\x1b)*)\x1b\\", stream):
        out.append(m.group(1).replace("\x1b\x1b", "\x1b"))
    return "".join(out)


def sixel_image(data: str) -> np.ndarray:
    """Decode one sixel image (DCS ... ST) to (H, W, 3) uint8; pixels never drawn are 0."""
    start = data.index("\x1bP")
    q = data.index("q", start)
    end = data.index("\x1b\\", q)
    body = data[q + 1:end]
    i = 0
    width = height = 0
    if body.startswith('"'):
        m = re.match(r'"(\d+);(\d+);(\d+);(\d+)', body)
        width, height = int(m.group(3)), int(m.group(4))
        i = m.end()
    palette: dict[int, tuple[int, int, int]] = {}
    pixels: dict[tuple[int, int], int] = {}
    x = band = 0
    colour = 0
    while i < len(body):
        ch = body[i]
        if ch == "#":
            m = re.match(r"#(\d+)(?:;(\d+);(\d+);(\d+);(\d+))?", body[i:])
            colour = int(m.group(1))
            if m.group(2) is not None:
                assert m.group(2) == "2", "RGB colours only"
                r, g, b = (round(int(m.group(k)) * 255 / 100) for k in (3, 4, 5))
                palette[colour] = (r, g, b)
            i += m.end()
            continue
        if ch == "!":
            m = re.match(r"!(\d+)(.)", body[i:])
            count, ch = int(m.group(1)), m.group(2)
            i += m.end()
        else:
            count = 1
            i += 1
        if ch == "$":
            x = 0
        elif ch == "-":
            x, band = 0, band + 1
        elif 63 <= ord(ch) <= 126:
            bits = ord(ch) - 63
            for dx in range(count):
                for k in range(6):
                    if bits >> k & 1:
                        pixels[(band * 6 + k, x + dx)] = colour
            x += count
        else:
            raise ValueError(f"unexpected {ch!r} in sixel data")
    out = np.zeros((height, width, 3), np.uint8)
    for (y, xx), c in pixels.items():
        if y < height and xx < width:
            out[y, xx] = palette[c]
    return out
