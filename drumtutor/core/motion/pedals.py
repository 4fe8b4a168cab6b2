"""Foot pedals as drawn (a board hinged at the heel plate, and a beater for a bass-drum
pedal) and how they move when pressed. Pure geometry shared by the scene builder and the
motion code: the builder draws the board and the beater as their own objects, named
``<part id>`` + ``PEDAL_BOARD`` / ``PEDAL_BEATER``, and a pose moves them with
``pedal_transforms``."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

PEDAL_BOARD = ":board"
PEDAL_BEATER = ":beater"
BOARD_TRAVEL = 0.035  # m the board's toe goes down in a full stroke
BEATER_BACK = math.radians(38.0)  # how far the beater rests back from the head


@dataclass(frozen=True)
class PedalShape:
    heel_z: float  # heel plate, in the owner part's frame
    toe_z: float
    beater_to: tuple[float, float, float] | None  # beater tip at the head (None: no beater)

    @property
    def hinge(self) -> np.ndarray:
        return np.array([0.0, 0.018, self.heel_z + 0.09])

    @property
    def board_length(self) -> float:
        return self.toe_z - (self.heel_z + 0.09)

    @property
    def hub(self) -> np.ndarray:
        return np.array([0.0, 0.20, self.toe_z + 0.02])


def pedal_shape(part) -> PedalShape | None:
    """The pedal a part carries, if any: a kick's, a hi-hat stand's, a double pedal's."""
    if part.spec.shape == "kick-shell":
        return PedalShape(-0.42, -0.10, (0.0, part.diameter / 2.0, -0.01))
    if part.type == "hihat-stand":
        return PedalShape(-0.34, -0.06, None)
    if part.spec.family == "pedal":
        return PedalShape(-0.25, 0.05, (0.0, 0.28, 0.14))
    return None


def _about_x(point: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    r = np.eye(4)
    r[1:3, 1:3] = [[c, -s], [s, c]]
    t, back = np.eye(4), np.eye(4)
    t[:3, 3], back[:3, 3] = point, -point
    return t @ r @ back


def pedal_transforms(part, press: float) -> dict[str, np.ndarray]:
    """Extra transforms (in the part's frame) of the pedal's board and beater for a press
    of 0 (up) .. 1 (down, the beater on the head)."""
    shape = pedal_shape(part)
    if shape is None:
        return {}
    press = min(max(float(press), 0.0), 1.0)
    board = math.atan2(BOARD_TRAVEL, max(shape.board_length, 1e-3)) * press
    out = {part.id + PEDAL_BOARD: _about_x(shape.hinge, board)}
    if shape.beater_to is not None:
        out[part.id + PEDAL_BEATER] = _about_x(shape.hub, -BEATER_BACK * (1.0 - press))
    return out
