"""Where the pose over time comes from: the motion work's ``Performance`` (planner, arm
and foot tracks, drum wobble) for a song, or the seated rest pose for a kit alone (and
while ``drumtutor.core.motion`` is not there)."""
from __future__ import annotations

from typing import Any

from drumtutor.core.motion.pose import PoseSource, ScenePose, static_pose
from drumtutor.core.render.rest_pose import seated_rest_pose


def pose_source(kit, song: Any | None, humanoid: Any | None,
                show_drummer: bool = True, figure: Any | None = None) -> PoseSource:
    """``pose_at(t) -> ScenePose`` for ``kit`` (and ``song``) with ``humanoid``.
    ``figure`` (drumtutor.core.motion.figure.Figure): the humanoid that plays, when not the default
    drummer (``humanoid`` is then its fitted humanoid)."""
    if humanoid is None or not show_drummer:
        if song is not None:
            perf = _performance(kit, song, figure)
            if perf is not None:  # the kit still moves: drum wobble, hi-hat
                return lambda t: ScenePose(t, show_drummer=False,
                                           part_transforms=perf.part_transforms(t))
        return static_pose(ScenePose(show_drummer=False))
    if song is not None:
        perf = _performance(kit, song, figure)
        if perf is not None:
            return perf.scene_pose
    return static_pose(seated_rest_pose(humanoid, figure.fit_kit(kit) if figure else kit))


def _performance(kit, song, figure=None) -> Any | None:
    try:
        from drumtutor.core.motion import cached
    except ImportError:
        return None
    return cached.performance(kit, song, figure=figure)  # read back when played before
