"""The drummer's body: VRML97 / H-Anim reader, humanoid model, the default drummer.

Public API: ``load_humanoid(path)``, the model classes in ``drumtutor.core.hanim.model`` and
``drumtutor.core.hanim.drummer.load_default_drummer()``.
"""
from __future__ import annotations

from drumtutor.core.hanim.loader import humanoid_from_string, load_humanoid
from drumtutor.core.hanim.model import Humanoid, Joint, Mesh, Segment, Site, canonical_name

__all__ = ["Humanoid", "Joint", "Mesh", "Segment", "Site", "canonical_name",
           "humanoid_from_string", "load_humanoid"]
