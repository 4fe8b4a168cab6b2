"""The kit: a tree of parts with hitpoints, a catalog of part types, kit files."""
from __future__ import annotations

from drumtutor.core.kit.model import DynamicLevel, Hitpoint, HitpointRef, Kit, Part

__all__ = ["DynamicLevel", "Hitpoint", "HitpointRef", "Kit", "Part"]
