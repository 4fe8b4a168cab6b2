from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

FRAME = Path(__file__).parent / "data" / "drummer-160x90.png"


@pytest.fixture
def rendered():
    """A frame rendered by the app's view (the drummer at the kit), 160x90."""
    return np.asarray(Image.open(FRAME).convert("RGB"))


@pytest.fixture
def flat():
    """Few colours, odd height: palette exact, last band partial."""
    img = np.zeros((23, 37, 3), np.uint8)
    img[:] = (20, 24, 36)
    img[3:15, 5:30] = (200, 40, 40)
    img[10:23, 20:37] = (250, 220, 90)
    img[0, :] = (255, 255, 255)
    img[:, 0] = (0, 128, 255)
    return img
