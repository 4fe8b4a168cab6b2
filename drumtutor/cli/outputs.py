"""The ``-o`` file of every writing command and the one rule they share, so no writer leaks or clobbers a file:

* an existing output is replaced only with ``--force``;
* a device, FIFO, socket, symbolic link or folder is never replaced, nor a read-only file
  (each refused in one line before any work: ``drumtutor: OUT: is a device, not a file;
  nothing written``);
* the file is written atomically (``drumtutor.core.base.atomic``): a kill or a full disk
  leaves the old file whole.

A kit written with its sounds (``mirror``, a Hydrogen import) follows the same rule for its
``<stem>-sounds`` folder: never a link, so the copies cannot land somewhere else.
"""
from __future__ import annotations

import argparse
import os
import stat
from pathlib import Path

from drumtutor.core.base.atomic import NotAFile, check_output

RULE = ("an existing OUT is replaced only with --force; a device, FIFO, socket, link or "
        "read-only file never")
FORCE_HELP = "replace OUT when it exists (" + RULE + ")"


def add(p: argparse.ArgumentParser, metavar: str, help: str, required: bool = True,
        force_help: str = FORCE_HELP) -> None:
    """``-o OUT`` and ``--force``, the rule said in both helps."""
    p.add_argument("-o", "--output", type=Path, required=required, default=None,
                   metavar=metavar, help=f"{help}; {RULE}")
    p.add_argument("--force", action="store_true", help=force_help)


def check(args: argparse.Namespace, kit: bool = False) -> Path | None:
    """``args.output`` checked against the rule (None when there is none); ``kit``: the
    output is a kit file, whose sounds folder is checked too."""
    out = getattr(args, "output", None)
    if out is None:
        return None
    out = check_output(Path(out), getattr(args, "force", False))
    if kit:
        check_sounds_folder(out)
    return out


def sounds_folder(kit_path: Path) -> Path:
    """Where a kit file keeps its sounds (``drumtutor.core.kit.model.sounds_dir_for``'s
    rule, said here so that ``--help`` does not load the kit model and numpy)."""
    return kit_path.with_name(kit_path.stem + "-sounds")


def check_sounds_folder(kit_path: Path) -> None:
    """A kit's ``<stem>-sounds`` folder must be a real folder (or not there yet): sounds
    copied into a link would be written wherever it points."""
    folder = sounds_folder(Path(kit_path))
    try:
        st = os.lstat(folder)
    except OSError:
        return
    if stat.S_ISLNK(st.st_mode):
        raise NotAFile(folder, "is a symbolic link", "a folder")
    if not stat.S_ISDIR(st.st_mode):
        raise NotAFile(folder, "is a file", "a folder")
