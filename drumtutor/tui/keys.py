"""Every key of the app, in one place: the order keys are handled in (``KeysInOrder``),
and the tables: the ``?`` screen shows them, docs/keys.md has the same tables (a test
compares them), and the short lists under each editor come from here too. The bindings
themselves live on the widgets."""
from __future__ import annotations

from collections import deque

from textual import events
from textual.app import App
from textual.screen import Screen

from drumtutor.tui import textual_hooks


class KeysInOrder:
    """The keys (and pastes) read from the terminal, each handled to its end before the
    next, in the order they were typed, however many came in one read.

    A key runs at once when none is waiting (no extra latency for a key typed alone).
    The next one waits its turn through the app's queue, behind what the key sent there
    (a focus moved to another widget, a prompt's answer); after a key that opened
    a screen (a prompt, a question) it waits until that screen is mounted and has given
    a widget the focus, which Textual does through the app's queue too: the characters
    typed behind ``t`` go into the tempo prompt that ``t`` opened, not to the grid.
    """

    SETTLE_REFRESHES = 3  # a mounted screen that focuses nothing gets the keys after these

    def __init__(self, app: App) -> None:
        self.app = app
        self.pending: deque[events.Key | events.Paste] = deque()
        self._scheduled = False
        self._settling: Screen | None = None  # the screen the next key waits for
        self._given_up: Screen | None = None  # mounted, focusing nothing: keys go on
        self._refreshes = 0
        self._armed = False

    async def arrived(self, event: events.Key | events.Paste) -> None:
        self.pending.append(event)
        if len(self.pending) == 1 and not self._scheduled:
            await self._run_next()

    def _schedule(self) -> None:
        if not self._scheduled:
            self._scheduled = True
            self.app.call_later(self._run_next)

    async def _run_next(self) -> None:
        self._scheduled = False
        if not self.pending or not self.app.is_running or not self.app.screen_stack:
            return
        if not self._settled():
            return  # _focus_changed or _after_refresh runs it when the screen is ready
        event = self.pending.popleft()
        await textual_hooks.dispatch_key(self.app, event)
        # The next key, even one already read and queued, waits behind what this one
        # sent to the app's queue (a focus moved: F2's tree gets the j behind it).
        self._schedule()

    def _settled(self) -> bool:
        screen = self.app.screen
        if screen is self._given_up or (screen.is_mounted and (
                screen.focused is not None or not screen.focus_chain)):
            self._settling = None
            return True
        if self._settling is not screen:
            self._settling, self._refreshes = screen, 0
            self.app.watch(screen, "focused", self._focus_changed, init=False)
        if not self._armed:
            self._armed = True
            self.app.call_after_refresh(self._after_refresh)
        return False

    def _focus_changed(self) -> None:
        if self._settling is not None and self.pending:
            self._schedule()

    def _after_refresh(self) -> None:
        self._armed = False
        screen = self._settling
        if screen is None:
            return
        if screen.is_mounted:
            self._refreshes += 1
            if self._refreshes >= self.SETTLE_REFRESHES:
                # Mounted, and nothing took the focus: Textual gives such a screen the
                # keys itself; so do the next runs.
                self._given_up, self._settling = screen, None
        if self._settling is None:
            self._schedule()
        else:
            self._settled()

EVERYWHERE = [
    ("?", "every key (this screen; Escape closes it)"),
    ("F1 / F2 / Tab", "song editor / kit editor / switch"),
    ("u or ctrl+z, ctrl+r or ctrl+y", "undo, redo (one history for kit and song)"),
    ("ctrl+n, ctrl+o", "new song (on this kit), open a song or a kit (Tab completes paths)"),
    ("ctrl+s, F12", ("save; save as (asks before replacing a file; shipped demos are templates "
                    "and ask for a new name; an edited kit is saved beside the song as "
                    "`<song>-kit.toml`)")),
    ("ctrl+q", "quit (asks when there are unsaved edits; ctrl+q again quits without saving)"),
    ("ctrl+p", ("command palette: new, open, save, save as, new kit, open kit, save kit as, "
               "keys, quit")),
    ("v, ctrl+arrows, F7 / F8", ("next camera (front, drummer, left, right, top), orbit, "
                                "zoom out / in")),
    ("V", "in a narrow terminal: the 3D view instead of the editor, and back"),
    ("G", ("the view's protocol: the next the terminal offers (kitty, sixel, half-blocks), "
           "then none (no view) and round again")),
]

PRACTICE = [
    ("F5", "play from the cursor / stop (the cursor goes back where playing started)"),
    ("F6", "loop the cursor's block (again: play on through the song)"),
    ("F9", "loop blocks: `3-5`, `4`, or `all` (the whole song, again and again)"),
    ("F3, F4", "metronome on / off, count-in (a bar of clicks) on / off"),
    ("%", "practice speed 100 → 75 → 50 % (the song's tempo stays)"),
    ("T", ("tempo trainer: `START STEP LOOPS TARGET`, e.g. `60 5 2 100`: the tempo of the "
           "loop's first block, the others scaled with it (again: off)")),
]

SONG = [
    ("arrows or h j k l", "move the cursor"),
    ("shift+arrows, Escape", "select a range across rows and steps; no selection"),
    ("Home / End, w / b", "first / last step; next / previous beat (as the meter groups them)"),
    ("n / p (PageDown / PageUp)", "next / previous block (a block is at most a bar)"),
    ("Space (or mouse click)", ("strike the cell: a note at the current velocity and offset; "
                               "again: 20 softer, then deleted")),
    ("x or Delete (or right click)", "delete the note, or clear the selection"),
    ("y or ctrl+c, ctrl+x, ctrl+v", "copy, cut, paste (at the cursor, across rows and blocks)"),
    ("D", "duplicate the selection right after itself (no selection: the block)"),
    ("f", "fill the row (or the selection) with a note every N steps"),
    ("1 2 3 4 5", ("velocity ghost 25, soft 50, medium 75, loud 100, accent 127 "
                  "(on a selection: its notes too)")),
    ("+ = or ], - or [", "current velocity up / down by 8"),
    (", / .", ("current offset a third of a step early / late (where the block's meter is "
               "2/4, 4/4, 5/4 or 7/4; shown in the footer only there)")),
    ("e", "edit step 0 → 1 → 2 → 4 → 8: Space moves the cursor on by it"),
    ("R / L", "the note's hand set to right / left (again: automatic); the planner keeps it"),
    ("g", "grace note: flam → drag → none"),
    ("o", "hi-hat (a stick row of the hi-hat): open → half → closed → as the hitpoint plays"),
    ("a, c, d", "add, copy, delete a block"),
    ("C", "copy the block N times after itself (16 bars of a groove in one go)"),
    ("K / J", "move the block one place earlier / later in the song (sections in order)"),
    ("#", "the block's length: steps (1..a bar) or beats, e.g. `2b`"),
    ("t, { / }", ("type the song's tempo (e.g. 72; blocks with a tempo of their own keep it); "
                  "tempo -1 / +1 BPM")),
    ("M", ("the song's meter: 2/4 3/4 4/4 5/4 7/4 5/8 6/8 7/8 9/8 12/8 (blocks with a meter of "
           "their own keep it; a refusal says why)")),
    ("B", ("the block's own meter and tempo (quarter-note BPM): `6/8 90`, `7/8`, `90`, or "
          "`song` (the song's again); a block added after it goes on in them")),
    ("m, s", "mute, solo the row"),
    ("< / >", "the row's volume 10 % down / up (0..100 %; shown in the line under the grid)"),
    ("N", "the song's title"),
    ("I", ("import: a MIDI file (played on the kit in use), a Hydrogen song (on its own kit) "
          "or a Hydrogen drumkit by name or path; an imported song is new (ctrl+s asks for "
          "its name)")),
]

KIT = [
    ("arrows or j / k, h / l", "move in the tree; collapse / expand a part"),
    ("i, a or Insert", "add a child part (only what the catalog allows there)"),
    ("x, d or Delete", "remove the part and everything on it"),
    ("w / s, shift+left / shift+right, e / q", "move 2 cm away / near, left / right, up / down"),
    ("W / S, A / D, E / Q", "the same moves by 2 mm"),
    ("r / R, y / Y, z / Z", "rotate ±5° about x / y / z"),
    ("p / P", "hand priority − / +"),
    ("M", "mirror the kit for the other hand"),
    ("=", ("an exact value: on a part `y 65` (cm) or `rx -10` (degrees); on a hitpoint "
          "`x 5`, `name rim`, `kind shoulder`")),
    ("l", ("on a hitpoint (a · leaf): its dynamic levels; edit (the sound from a file "
          "prompt), remove, or add one")),
    ("Enter", "on a hitpoint: hear it (the loudest level at velocity 100)"),
    ("f", "on a hitpoint: its force in % (0..400; 100 = as recorded)"),
    ("K", "a new empty kit for this song"),
    ("o, O", ("load another kit file for the song (its rows follow); save the kit as a file "
             "of its own (its sounds copied to `NAME-sounds/`)")),
]

PROMPTS = [
    ("Enter, Escape", "accept (a wrong value is said under it and kept to fix), cancel"),
    ("Tab", "in a file prompt: complete the path (several matches are listed)"),
    ("y / n", "answer a question yes / no"),
]

KEY_TABLES = [
    ("Everywhere", EVERYWHERE),
    ("Practice (the transport)", PRACTICE),
    ("Song editor", SONG),
    ("Kit editor", KIT),
    ("Prompts and questions", PROMPTS),
]

SONG_KEYS = """\
[b]arrows hjkl[/] move  [b]shift+arrows[/] select  [b]w b[/] beat  [b]n p[/] block
[b]Space[/] strike  [b]x[/] delete  [b]1-5[/] velocity  [b]R L[/] hand  [b]g[/] flam  [b]o[/] hi-hat
[b]y ^x ^v[/] copy cut paste  [b]D[/] duplicate  [b]f[/] fill  [b]e[/] edit step
[b]a c d[/] add / copy / delete block  [b]K J[/] move it  [b]#[/] length
[b]t M[/] tempo, meter  [b]B[/] the block's own meter and tempo
[b]F5[/] play  [b]F6 F9[/] loop  [b]F3 F4[/] click / count-in  [b]%[/] speed  [b]T[/] trainer
[b]?[/] every key  [b]^s F12[/] save / as  [b]^o ^n[/] open / new  [b]^q[/] quit"""

KIT_KEYS = """\
[b]arrows jk hl[/] tree  [b]i a[/] add a part  [b]x d[/] remove it
[b]w s[/] away / near  [b]shift+←→[/] left / right  [b]e q[/] up / down  (shift: fine)
[b]r y z[/] rotate (R Y Z back)  [b]p P[/] priority  [b]M[/] mirror  [b]=[/] exact value
[b]l f Enter[/] hitpoint levels / force / hear it  [b]K o O[/] new / load / save kit as
[b]?[/] every key  [b]F1 Tab[/] song editor  [b]u ^r[/] undo / redo"""
