"""Key presses into an X display from this process (the XTEST extension, through
ctypes), so that a latency figure can start at the key and not at the start of an
``xdotool`` process (~18 ms of process start that bench_xterm.py counted before)."""
from __future__ import annotations

import ctypes

_c_display = ctypes.c_void_p


class XKeys:
    def __init__(self, display: str) -> None:
        self._x11 = x11 = ctypes.CDLL("libX11.so.6")
        self._xtst = xtst = ctypes.CDLL("libXtst.so.6")
        x11.XOpenDisplay.restype = _c_display
        x11.XOpenDisplay.argtypes = [ctypes.c_char_p]
        x11.XStringToKeysym.restype = ctypes.c_ulong
        x11.XStringToKeysym.argtypes = [ctypes.c_char_p]
        x11.XKeysymToKeycode.restype = ctypes.c_ubyte
        x11.XKeysymToKeycode.argtypes = [_c_display, ctypes.c_ulong]
        x11.XKeycodeToKeysym.restype = ctypes.c_ulong
        x11.XKeycodeToKeysym.argtypes = [_c_display, ctypes.c_ubyte, ctypes.c_int]
        x11.XFlush.argtypes = [_c_display]
        x11.XCloseDisplay.argtypes = [_c_display]
        xtst.XTestFakeKeyEvent.argtypes = [_c_display, ctypes.c_uint, ctypes.c_int,
                                           ctypes.c_ulong]
        self._dpy = x11.XOpenDisplay(display.encode())
        if not self._dpy:
            raise RuntimeError(f"cannot open X display {display}")
        self._shift = self._code("Shift_L")[0]

    def _code(self, name: str) -> tuple[int, bool]:
        """The keycode for a keysym name, and whether Shift is needed to type it."""
        sym = self._x11.XStringToKeysym(name.encode())
        code = self._x11.XKeysymToKeycode(self._dpy, sym) if sym else 0
        if not code:
            raise ValueError(f"no key for {name!r} on this display")
        return code, self._x11.XKeycodeToKeysym(self._dpy, code, 0) != sym

    def press(self, name: str) -> None:
        """Press and release the key (with Shift where the keysym needs it)."""
        code, shifted = self._code(name)
        fake = self._xtst.XTestFakeKeyEvent
        if shifted:
            fake(self._dpy, self._shift, 1, 0)
        fake(self._dpy, code, 1, 0)
        fake(self._dpy, code, 0, 0)
        if shifted:
            fake(self._dpy, self._shift, 0, 0)
        self._x11.XFlush(self._dpy)

    def close(self) -> None:
        if self._dpy:
            self._x11.XCloseDisplay(self._dpy)
            self._dpy = None
