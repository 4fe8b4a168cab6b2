"""Surface materials: a base colour and how light plays on it (Blinn-Phong)."""
from __future__ import annotations

from dataclasses import dataclass

# Shader kinds, packed in the vertex's material vector.
# PLANKS and MATTE are diffuse-only (the room); PLANKS gets boards when textures are on.
LIT, EMISSIVE, PLANKS, MATTE = 0.0, 1.0, 2.0, 3.0


@dataclass(frozen=True)
class Material:
    """``specular`` 0..1 strength, ``shininess`` the Blinn-Phong exponent, ``metal`` 0..1
    tints highlights and reflections by the base colour (bronze, chrome)."""

    color: tuple[float, float, float]
    specular: float = 0.1
    shininess: float = 8.0
    metal: float = 0.0
    kind: float = LIT

    def packed(self) -> tuple[float, ...]:
        return (*self.color, self.specular, self.shininess, self.metal, self.kind)


BRONZE = Material((0.78, 0.56, 0.24), specular=0.9, shininess=60.0, metal=0.85)
CHROME = Material((0.72, 0.74, 0.78), specular=1.0, shininess=90.0, metal=1.0)
BLACK_METAL = Material((0.10, 0.10, 0.11), specular=0.4, shininess=30.0, metal=0.3)
HEAD_COATED = Material((0.74, 0.72, 0.67), specular=0.08, shininess=6.0)
HEAD_RESONANT = Material((0.16, 0.16, 0.17), specular=0.10, shininess=6.0)
SHELL_LACQUER = Material((0.55, 0.07, 0.08), specular=0.6, shininess=50.0)
SHELL_SNARE = Material((0.70, 0.71, 0.74), specular=0.9, shininess=70.0, metal=0.8)
RUBBER = Material((0.06, 0.06, 0.06), specular=0.1, shininess=8.0)
SEAT = Material((0.08, 0.08, 0.09), specular=0.25, shininess=12.0)
FLOOR = Material((0.42, 0.30, 0.20), specular=0.0, shininess=1.0, kind=PLANKS)
WALL = Material((0.50, 0.52, 0.56), specular=0.0, shininess=1.0, kind=MATTE)
RUG = Material((0.22, 0.18, 0.30), specular=0.0, shininess=1.0, kind=MATTE)
MARKER = Material((1.0, 0.15, 0.85), kind=EMISSIVE)
MARKER_FOOT = Material((0.15, 1.0, 0.35), kind=EMISSIVE)
HIGHLIGHT = (1.0, 0.75, 0.05)
BACKGROUND = (0.10, 0.11, 0.13)
