from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from drumtutor.core.kit.files import load_kit
from drumtutor.core.render.context import RenderUnavailable

ROOT = Path(__file__).resolve().parents[2]
DEFAULT_KIT = ROOT / "kits" / "default.toml"
W, H = 240, 135


@pytest.fixture(scope="session")
def kit_path() -> Path:
    return DEFAULT_KIT


@pytest.fixture()
def kit():
    return load_kit(DEFAULT_KIT)


@pytest.fixture(scope="session")
def gl_ctx():
    """One GL context for the session (creating one costs ~0.3 s on llvmpipe)."""
    from drumtutor.core.render.context import open_context

    try:
        return open_context()
    except RenderUnavailable as exc:
        pytest.skip(str(exc))


@pytest.fixture()
def view(gl_ctx, kit):
    from drumtutor.core.render.view import KitView

    v = KitView(W, H, ctx=gl_ctx)
    v.set_kit(kit)
    yield v
    v.release()


def pixel(frame: np.ndarray, xy) -> np.ndarray:
    x, y = int(xy[0]), int(xy[1])
    return frame[min(max(y, 0), frame.shape[0] - 1), min(max(x, 0), frame.shape[1] - 1)]
