"""What the renderer needs to draw one instant: the interface between the timeline /
motion code and the view. A ``pose_at(t) -> ScenePose`` callable drives snapshots,
video and the app's viewport alike."""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


@dataclass
class ScenePose:
    """The drummer and the kit at one time ``time`` (s).

    * ``root``: 4x4, humanoid frame -> world (the seated figure's placement on the throne).
    * ``joint_rotations``: joint name -> 3x3 local rotation about the joint's ``center``,
      relative to its parent, in H-Anim's zero-pose axes; a missing joint is the identity
      (so an empty dict is the file's standing zero pose).
    * ``segment_matrices``: segment name -> 4x4 humanoid frame -> world, for a solver that
      already has world transforms; when given it wins over ``joint_rotations`` and
      ``root`` for the segments it names.
    * ``stick_tips``: "left" / "right" -> world point (3,), for the schematic and checks.
    * ``part_transforms``: part id -> extra 4x4 in the part's own frame (drum wobble,
      a hi-hat opening), applied after ``kit.world_matrix(part)``.
    * ``show_drummer``: False draws the kit alone (kit-editor view).
    """

    time: float = 0.0
    root: np.ndarray = field(default_factory=lambda: np.eye(4))
    joint_rotations: dict[str, np.ndarray] = field(default_factory=dict)
    segment_matrices: dict[str, np.ndarray] | None = None
    stick_tips: dict[str, np.ndarray] = field(default_factory=dict)
    part_transforms: dict[str, np.ndarray] = field(default_factory=dict)
    show_drummer: bool = True


PoseSource = Callable[[float], ScenePose]

# ``part_transforms[part_id + HIHAT_TOP]`` lifts a hi-hat's top cymbal (drawn as its own
# object of that name) off the bottom one.
HIHAT_TOP = ":top"


def static_pose(pose: ScenePose) -> PoseSource:
    """A pose source that always answers ``pose`` (with the asked time filled in)."""

    def pose_at(t: float) -> ScenePose:
        return ScenePose(t, pose.root, pose.joint_rotations, pose.segment_matrices,
                         pose.stick_tips, pose.part_transforms, pose.show_drummer)

    return pose_at
