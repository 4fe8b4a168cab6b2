"""Every size and count limit of the program, in one place (the README's table lists them).

Each limit is checked before the work it guards starts, so nothing a file or an option asks
for can take more than a few hundred MiB or more than seconds before it is refused. The
figures sit well above anything a real kit, song or drummer needs (the default kit has 13
parts, 17 hitpoints; the longest demo song 8 blocks, ~300 notes; the drummer 21 KiB).
"""
from __future__ import annotations

import math
from pathlib import Path

from drumtutor.core.base.errors import DrumtutorError

MiB = 1024 * 1024

# ---- files ------------------------------------------------------------------------------
MAX_TOML_BYTES = 4 * MiB          # a kit or song file
MAX_VRML_BYTES = 32 * MiB         # a humanoid file on disk (plain or gzipped)
MAX_VRML_TEXT = 64 * MiB          # ... and after decompression
MAX_INLINE_FILES = 256            # files one humanoid may pull in through Inline
MAX_MIDI_BYTES = 1 * MiB          # a MIDI file (the longest Groove MIDI Dataset file: 70 KB)
MAX_NAME_BYTES = 255              # one path component (sound, kit file)
MAX_PATH_BYTES = 1024             # a whole path as written in a file

# ---- kits -------------------------------------------------------------------------------
MAX_PARTS = 64
MAX_HITPOINTS_PER_PART = 16
MAX_HITPOINTS = 128               # in the whole kit (the 3D view's marker uniforms)
MAX_LEVELS_PER_HITPOINT = 16

# ---- songs ------------------------------------------------------------------------------
MAX_BLOCKS = 1000
MAX_NOTES = 20_000                # in the whole song
MAX_LOOPS = 1000
MAX_STROKES = 200_000             # in one performance (all loops)
MAX_TEMPO_CHANGES = 20_000        # in one imported file (a tempo map played live: hundreds)
MAX_METER_CHANGES = MAX_BLOCKS    # every bar its own meter at most

# ---- sounds -----------------------------------------------------------------------------
MAX_SOUND_BYTES = 64 * MiB        # a sound file on disk, and a copy of one
MAX_SOUND_SECONDS = 30.0          # decoded length of one sample

# ---- work an option asks for ------------------------------------------------------------
MAX_PLAY_SECONDS = 3600.0         # a timeline / a played or checked performance
MAX_AUDIO_SECONDS = 600.0         # audio mixed in memory (float32 stereo: ~200 MiB)
MAX_WAV_SECONDS = 1800.0          # render-audio, streamed to a WAV file (~300 MiB)
MAX_VIDEO_SECONDS = 600.0         # render-video
MAX_GIF_PIXELS = 256 * MiB        # a GIF's frames are held in memory, a byte a pixel
MAX_SNAPSHOT_AT = 24 * 3600.0     # snapshot --at
# An image's pixels times its multisamples (the GPU's or llvmpipe's framebuffers hold them
# all): 4K at 4x. 7680x4320 at 16x took 1.6 GB.
MAX_RENDER_SAMPLES = 3840 * 2160 * 4
MAX_EXPORT_FRAMES = 36_000        # export-motion: 10 minutes at 60 fps (240 x 600 s: 1.4 GB)


class LimitError(DrumtutorError):
    """Something asked for more than the program allows."""


def check_count(n: int, limit: int, what: str, file=None, where: str | None = None) -> None:
    if n > limit:
        raise LimitError(f"too many {what}: {n} (at most {limit})", file, where)


def check_file_size(path: Path, limit: int, kind: type[DrumtutorError] = LimitError,
                    size: int | None = None) -> None:
    """Refuses a file over ``limit`` bytes (by its size on disk, before reading it)."""
    if size is None:
        try:
            size = Path(path).stat().st_size
        except OSError:
            return  # the reader reports the missing or unreadable file itself
    if size > limit:
        raise kind(f"file too large: {_size(size)} (at most {_size(limit)})", path)


def check_seconds(seconds: float, limit: float, what: str, file=None,
                  where: str | None = None) -> None:
    if not math.isfinite(seconds) or seconds > limit:
        raise LimitError(f"{what} would last {_secs(seconds)} (at most {_secs(limit)})",
                         file, where)


def read_capped(path: Path, limit: int, kind: type[DrumtutorError] = LimitError) -> bytes:
    """The bytes of a file, refused when it is (or grows, while read) over ``limit``."""
    import os
    import stat

    path = Path(path)
    st = os.stat(path)
    if stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(21, "is a folder", str(path))
    if not stat.S_ISREG(st.st_mode):
        raise kind("not a regular file (a device, a pipe or a socket)", path)
    check_file_size(path, limit, kind, st.st_size)
    # O_NONBLOCK: a file swapped for a pipe after the stat must not hang the open.
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    with os.fdopen(fd, "rb") as fh:
        data = fh.read(limit + 1)
    if len(data) > limit:
        raise kind(f"file too large: over {_size(limit)}", path)
    return data


def _size(n: float) -> str:
    return f"{n / MiB:.1f} MiB" if n >= MiB else f"{int(n)} bytes"


def _secs(s: float) -> str:
    return f"{s:g} s" if math.isfinite(s) else "forever"
