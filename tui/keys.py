"""The key help shown under each editor (the bindings themselves live on the widgets)."""
from __future__ import annotations

SONG_KEYS = """\
[b]arrows hjkl[/] move      [b]Space[/] strike (again: softer)
[b]x Del[/] delete          [b]+ -[/] velocity    [b], .[/] early / late
[b]n p[/] next / prev block  [b]a c d[/] add / copy / delete block
[b]t T[/] tempo -/+          [b]m s[/] mute / solo the row
[b]< >[/] row volume -/+ 10 %  [b]M[/] meter 4/4 ↔ 3/4  [b]N[/] title  [b]I[/] import
[b]F5[/] play / stop         [b]F6[/] loop this block
[b]u ^r[/] undo / redo       [b]^s[/] save        [b]^q[/] quit
[b]F2 Tab[/] kit editor      [b]v[/] camera  [b]^arrows[/] orbit  [b]F7 F8[/] zoom"""

KIT_KEYS = """\
[b]i Ins[/] add a part       [b]x Del[/] remove the part and all on it
[b]w s[/] move away / near   [b]a d[/] left / right   [b]e q[/] up / down
[b]W S A D E Q[/] fine moves [b]r y z[/] rotate about x y z (R Y Z back)
[b]p P[/] hand priority -/+  [b]M[/] mirror the kit  [b]=[/] exact value
[b]l f[/] hitpoint levels / force  [b]o O[/] load a kit / save as
[b]F1 Tab[/] song editor     [b]u ^r[/] undo / redo   [b]^s[/] save"""
