"""Load a humanoid file (VRML97 / H-Anim, with its Inline bodies) into a ``Humanoid``."""
from __future__ import annotations

from pathlib import Path

from drumtutor.core.hanim.build import build_humanoid
from drumtutor.core.hanim.model import Humanoid
from drumtutor.core.hanim.vrml import load_vrml, parse_string


def load_humanoid(path: str | Path, smooth: bool = False) -> Humanoid:
    """Read ``path`` and every file its Inline nodes name; raise HanimError on bad input.

    ``smooth=True`` gives fully smooth vertex normals, ignoring the files' creaseAngle.
    Non-fatal problems (unknown nodes, flipped faces) are in ``Humanoid.warnings``.
    """
    path = Path(path)
    return build_humanoid(load_vrml(path), path, smooth)


def humanoid_from_string(text: str, file: str = "<string>", smooth: bool = False) -> Humanoid:
    """A Humanoid from VRML text (Inline nodes are not followed)."""
    return build_humanoid(parse_string(text, file), None, smooth)
