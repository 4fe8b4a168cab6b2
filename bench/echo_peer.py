"""The floor for bench_xterm.py: the least a terminal program can do for a key. It
writes "vel N" where the app's grid header shows the velocity (row 2, column 29) and
answers + and - there at once (one small write each, nothing else on screen), so its key
to screen figure is the terminal's, the X server's and the measurement's own time.
Ctrl+Q (or the end of input) ends it."""
from __future__ import annotations

import os
import sys
import termios
import time
import tty


def main() -> int:
    fd = sys.stdin.fileno()
    saved = termios.tcgetattr(fd)
    tty.setraw(fd)
    velocity = 100

    def show() -> None:
        os.write(1, f"\x1b[2;29Hvel {velocity:<3}".encode())

    try:
        os.write(1, b"\x1b[2J\x1b[?25l")
        time.sleep(1.0)  # first a blank screen, as the bench sees before the app's grid
        show()
        while True:
            data = os.read(fd, 64)
            if not data or b"\x11" in data:
                return 0
            for byte in data:
                if byte in (ord("+"), ord("-")):
                    velocity += 8 if byte == ord("+") else -8
                    show()
    finally:
        termios.tcsetattr(fd, termios.TCSADRAIN, saved)


if __name__ == "__main__":
    sys.exit(main())
