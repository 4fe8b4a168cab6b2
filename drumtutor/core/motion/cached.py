"""The drummer's performance and reach, kept on disk between runs (drumtutor.core.base.diskcache).

Building a performance seats the drummer at the kit, solves a few hundred key poses by IK
and plans the sticking: ~1 s for a 3-minute song, most of it paid again on every run of
``check-motion`` or ``snapshot`` and on every start of the app, for the same kit and song.
The result depends only on the kit's and song's content, the tempo, the planner, the
figure and the program itself, so it is stored under a hash of exactly those
(``diskcache.fingerprint()`` covers the program) and read back instead of rebuilt. A
performance read back is the one that would be built, array for array
(tests/motion/test_cached.py).

Only the default drummer and figures read from a file (hashed by the file's bytes) are
cached; anything ``diskcache`` cannot hash is simply built. The default drummer itself
(parsed from its VRML files) is kept too (``default_figure``).
"""
from __future__ import annotations

import hashlib
from pathlib import Path

from drumtutor.core.base import diskcache
from drumtutor.core.kit.model import Kit
from drumtutor.core.song.model import Song

PERFORMANCE = "performance"
REACH = "reach"
FIGURE = "figure"


def _figure_key(figure) -> str | None:
    if figure is None or figure.is_default:
        return "default"
    path = getattr(figure, "path", None)
    if path is None:
        return None
    try:
        return "file:" + hashlib.sha256(Path(path).read_bytes()).hexdigest()
    except OSError:
        return None


def refs(kit: Kit, song: Song | None, figure=None) -> dict:
    """What an entry refers to instead of holding: the caller's own objects (the kit, its
    parts and hit points, the song, the figure: None is the default drummer). The motion
    worker names the same objects in its answers."""
    figure = _figure(figure)
    named = {"kit": kit, "figure": figure, "humanoid": figure.humanoid, "skel": figure.skel}
    if song is not None:
        named["song"] = song
    for n, part in enumerate(kit.parts()):
        named[f"part{n}"] = part
        for m, hp in enumerate(part.hitpoints):
            named[f"part{n}.hit{m}"] = hp
    return named


def _figure(figure):
    if figure is None:
        from drumtutor.core.motion.figure import default_figure

        return default_figure()
    return figure


def performance(kit: Kit, song: Song, tempo: float | None = None, planner: str | None = None,
                block: int | None = None, loops: int = 1, figure=None):
    """``Performance.build(kit, song, tempo, planner, block, loops, figure=figure)``, read
    from the cache when it was built before."""
    from drumtutor.core.motion.performance import Performance

    fkey = _figure_key(figure)
    key = None
    if fkey is not None:
        try:
            key = diskcache.content_hash(diskcache.fingerprint(), fkey, kit, song,
                                         float(tempo or song.tempo), planner, block, loops)
        except diskcache.NotHashable:
            key = None
    fig = _figure(figure)
    if key is not None:
        perf = diskcache.load(PERFORMANCE, key, refs(kit, song, fig))
        if isinstance(perf, Performance):
            return perf
    perf = Performance.build(kit, song, tempo, planner, block, loops, figure=figure)
    if key is not None:
        diskcache.store(PERFORMANCE, key, perf, refs(kit, song, fig))
    return perf


def reach_table(kit: Kit, figure, geometry_key: tuple, compute):
    """The drummer's reach at a kit (``drumtutor.core.motion.plan.reach_table``): ``compute()``
    when not cached. Keyed by the kit's geometry only, as the table is."""
    fkey = _figure_key(figure)
    key = None
    if fkey is not None:
        try:
            key = diskcache.content_hash(diskcache.fingerprint(), fkey, geometry_key)
        except diskcache.NotHashable:
            key = None
    if key is not None:
        table = diskcache.load(REACH, key)
        if isinstance(table, dict) and all(
                isinstance(k, tuple) and isinstance(v, bool) for k, v in table.items()):
            return table
    table = compute()
    if key is not None:
        diskcache.store(REACH, key, dict(table))
    return table


def default_figure(build):
    """The default drummer (``drumtutor.core.motion.figure.default_figure``): ``build()`` parses its
    VRML files and fits its skeleton (~0.1 s); read back, keyed by those files' bytes."""
    from drumtutor.core.hanim import drummer
    from drumtutor.core.motion.figure import Figure

    root = Path(drummer.__file__).resolve().parent
    try:
        files = [(p.relative_to(root).as_posix(), p.read_bytes()) for p in sorted(root.rglob("*"))
                 if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".py"]
        key = diskcache.content_hash(diskcache.fingerprint(), files)
    except OSError:
        return build()
    fig = diskcache.load(FIGURE, key)
    if isinstance(fig, Figure) and fig.is_default:
        return fig
    fig = build()
    diskcache.store(FIGURE, key, fig)
    return fig
