"""The kit editor: the kit as a tree of parts (hitpoints as leaves) and the selected
part's numbers. Keys add, remove, move, rotate and re-prioritise parts, edit a hitpoint's
dynamic levels and force, load another kit or save this one under a new name, always through Document commands, so undo spans both
editors and the song's rows follow at once."""
from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import ClassVar

from rich.text import Text
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Vertical
from textual.widgets import Static, Tree

from drumtutor.core.edit.document import (
    AddLevel,
    AddPart,
    EditHitpoint,
    EditLevel,
    MirrorKit,
    MovePart,
    RemoveLevel,
    RemovePart,
    RotatePart,
    SetPriority,
)
from drumtutor.core.kit import ops
from drumtutor.core.kit.model import ROOT_ID, DynamicLevel, Hitpoint, Part
from drumtutor.tui.keys import KIT_KEYS

MOVE_COARSE_M = 0.02
MOVE_FINE_M = 0.002
ROTATE_STEP = math.radians(5.0)
# key -> (axis, direction): X is the drummer's left, Z points away from the drummer.
_MOVES = {"a": ("x", 1), "d": ("x", -1), "w": ("z", 1), "s": ("z", -1), "e": ("y", 1),
          "q": ("y", -1)}


class KitTree(Tree[str]):
    """Node data: the part id (a hitpoint leaf carries its part's id too; ``leaf_hids``
    maps a leaf's node id to its hitpoint id)."""

    BINDINGS: ClassVar[list] = [
        Binding("insert,i,a", "add_child", "add part"),
        Binding("delete,x,d", "remove", "remove"),
        # hjkl as in the song editor: j / k move in the tree, h / l fold and unfold.
        Binding("j", "cursor_down", "down", show=False),
        Binding("k", "cursor_up", "up", show=False),
        Binding("h", "fold", "fold", show=False),
        Binding("l", "unfold_or_levels", "unfold / levels", show=False),
        Binding("enter", "enter", "hear / fold", show=False),
        *[Binding(k, f"move('{ax}', {d * MOVE_COARSE_M})", f"move {ax}", show=False)
          for k, (ax, d) in _MOVES.items() if k not in "ad"],
        Binding("shift+left", f"move('x', {MOVE_COARSE_M})", "move left", show=False),
        Binding("shift+right", f"move('x', {-MOVE_COARSE_M})", "move right", show=False),
        *[Binding(k.upper(), f"move('{ax}', {d * MOVE_FINE_M})", f"fine {ax}", show=False)
          for k, (ax, d) in _MOVES.items()],
        Binding("r", "rotate('x', 1)", "tilt", show=False),
        Binding("R", "rotate('x', -1)", "tilt back", show=False),
        Binding("y", "rotate('y', 1)", "turn", show=False),
        Binding("Y", "rotate('y', -1)", "turn back", show=False),
        Binding("z", "rotate('z', 1)", "roll", show=False),
        Binding("Z", "rotate('z', -1)", "roll back", show=False),
        Binding("p", "priority(-1)", "pri-", show=False),
        Binding("P", "priority(1)", "pri+", show=False),
        Binding("M", "mirror", "mirror"),
        Binding("equals_sign", "set_exact", "set value", key_display="="),
        Binding("o", "load_kit", "load kit"),
        Binding("O", "save_kit_as", "save kit as", show=False),
        Binding("K", "new_kit", "new kit", show=False),
        Binding("f", "force", "force", show=False),
    ]

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.leaf_hids: dict = {}

    def selected_part(self) -> str:
        node = self.cursor_node
        return node.data if node is not None and node.data else ROOT_ID

    def selected_hitpoint(self) -> str | None:
        """The hitpoint id of the selected leaf, or None when a part is selected."""
        node = self.cursor_node
        return self.leaf_hids.get(node.id) if node is not None else None

    def action_fold(self) -> None:
        """Fold the part (or go up to its parent when it is folded or a leaf)."""
        node = self.cursor_node
        if node is None:
            return
        if node.allow_expand and node.is_expanded:
            node.collapse()
        elif node.parent is not None:
            self.move_cursor(node.parent)

    def action_unfold_or_levels(self) -> None:
        """On a hitpoint: its dynamic levels; on a part: unfold it, or go to its first
        child."""
        node = self.cursor_node
        if node is None:
            return
        if self.selected_hitpoint() is not None:
            self.action_levels()
        elif node.allow_expand and not node.is_expanded:
            node.expand()
        elif node.children:
            self.move_cursor(node.children[0])

    def action_enter(self) -> None:
        """On a hitpoint: hear it (its loudest level at velocity 100); on a part: fold or
        unfold it."""
        hid = self.selected_hitpoint()
        if hid is None:
            node = self.cursor_node
            if node is not None and node.allow_expand:
                node.toggle()
            return
        tr = self.app.transport
        if tr is None:
            self.app.status("no sound output: cannot play the hitpoint", error=True)
            return
        if tr.audition(hid, 100):
            self.app.status(f"{hid}: heard at velocity 100")
        else:
            self.app.status(f"{hid}: no sound at velocity 100 (add a level with l)", error=True)

    def action_add_child(self) -> None:
        from drumtutor.tui.prompts import ChoiceScreen

        kit = self.app.doc.kit
        parent = self.selected_part()
        types = ops.allowed_children(kit, parent)
        where = "the kit's floor" if parent == ROOT_ID else parent
        if not types:
            self.app.status(f"nothing more can be added to {where}", error=True)
            return

        def chosen(type_name: str | None) -> None:
            if type_name:
                self.app.apply(AddPart(parent, type_name))

        options = [(t, kit.catalog.types[t].label) for t in types]
        self.app.push_screen(ChoiceScreen(f"add to {where}:", options), chosen)

    def action_remove(self) -> None:
        part = self.selected_part()
        if part == ROOT_ID:
            self.app.status("the kit's root cannot be removed", error=True)
            return
        self.app.apply(RemovePart(part))

    def _part_or_refuse(self) -> str | None:
        part = self.selected_part()
        if part == ROOT_ID:
            self.app.status("select a part first", error=True)
            return None
        return part

    def action_move(self, axis: str, amount: float) -> None:
        if (part := self._part_or_refuse()) is not None:
            self.app.apply(MovePart(part, axis, amount))

    def action_rotate(self, axis: str, sign: int) -> None:
        if (part := self._part_or_refuse()) is not None:
            self.app.apply(RotatePart(part, axis, sign * ROTATE_STEP))

    def action_priority(self, delta: int) -> None:
        if (part := self._part_or_refuse()) is not None:
            p = self.app.doc.kit.part(part)
            self.app.apply(SetPriority(part, p.priority + delta))

    def action_set_exact(self) -> None:
        """Exact numbers: "y 65" puts the part 65 cm up its mount, "rx -10" tilts it
        to -10 degrees about x."""
        from drumtutor.tui.prompts import TextScreen

        if self.selected_hitpoint() is not None:
            self._edit_hitpoint()
            return
        if (part := self._part_or_refuse()) is None:
            return

        def entered(text: str | None) -> None:
            if not text:
                return
            try:
                cmd = parse_exact(part, text)
            except ValueError as exc:
                self.app.status(str(exc), error=True)
                return
            self.app.apply(cmd)

        self.app.push_screen(TextScreen(f"{part}: set a position (cm) or rotation (°)",
                                        "x 12.5 | y 65 | z -30 | rx 10 | ry -5 | rz 0"),
                             entered)

    def _edit_hitpoint(self) -> None:
        """A hitpoint's place (cm, in its part's frame), kind or name: ``x 5``,
        ``kind shoulder``, ``name rim``; the song's notes follow a new name."""
        from drumtutor.tui.prompts import TextScreen

        hid = self.selected_hitpoint()
        h = ops.get_hitpoint(self.app.doc.kit, hid)[1]

        def check(text: str) -> str | None:
            try:
                parse_hitpoint_change(h, text)
            except ValueError as exc:
                return str(exc)
            return None

        def entered(text: str | None) -> None:
            if text is not None:
                self.app.apply(EditHitpoint(hid, parse_hitpoint_change(h, text)))

        pos = " ".join(f"{a} {v * 100:+.1f}" for a, v in zip("xyz", h.position))
        self.app.push_screen(TextScreen(
            f"{hid} ({h.kind}, at {pos} cm): x|y|z CM, kind {'|'.join(HITPOINT_KINDS)}, "
            "or name NEW", "x 5 | kind shoulder | name rim", check=check), entered)

    def action_mirror(self) -> None:
        self.app.apply(MirrorKit())

    def _hitpoint_or_refuse(self) -> tuple[str, Hitpoint] | None:
        hid = self.selected_hitpoint()
        if hid is None:
            self.app.status("select a hitpoint first (a · leaf under its part)", error=True)
            return None
        return hid, ops.get_hitpoint(self.app.doc.kit, hid)[1]

    def action_levels(self) -> None:
        """The hitpoint's dynamic levels: choose one to edit or remove, or add one."""
        from drumtutor.tui.prompts import ChoiceScreen

        if (found := self._hitpoint_or_refuse()) is None:
            return
        hid, h = found
        levels = [copy.copy(lv) for lv in h.levels]

        def chosen(oid: str | None) -> None:
            if oid == "add":
                self._ask_level(hid, None, None)
            elif oid is not None:
                index = int(oid.removeprefix("level-"))
                self.app.push_screen(
                    ChoiceScreen(f"{hid} level {index + 1}: {_level_text(levels[index])}",
                                 [("edit", "edit: its sound, then its velocities"), ("remove", "remove")]),
                    lambda what: self._level_action(hid, index, levels[index], what))

        options = [(f"level-{i}", _level_text(lv)) for i, lv in enumerate(levels)]
        self.app.push_screen(ChoiceScreen(f"{hid}: dynamic levels (sound  velocities)",
                                          [*options, ("add", "add a level")]), chosen)

    def _level_action(self, hid: str, index: int, level: DynamicLevel, what: str | None) -> None:
        if what == "remove":
            self.app.apply(RemoveLevel(hid, index))
        elif what == "edit":
            self._ask_level(hid, index, level)

    def _ask_level(self, hid: str, index: int | None, level: DynamicLevel | None) -> None:
        """A new level (``index`` None) or a change of one: first its sound, from a file
        prompt (Tab completes names in the kit's sounds folder; any path works and is
        copied there when the kit is saved), then its velocity range."""
        from drumtutor.tui.prompts import PathScreen, TextScreen

        kit = self.app.doc.kit
        folder = kit.sounds_dir

        def sound_problem(text: str) -> str | None:
            name = text.strip()
            if not name:
                return "type a sound file's name, or Escape to cancel"
            if (level is None or name != level.sound) and not self._sound_file(name).is_file():
                return f"{name}: no such sound file" + (f" (in {folder})" if folder else "")
            return None

        def velocities_problem(text: str) -> str | None:
            try:
                parse_velocities(text)
            except ValueError as exc:
                return str(exc)
            return None

        like = level or max(ops.get_hitpoint(kit, hid)[1].levels, default=None,
                            key=lambda lv: (lv.vmax, lv.vmin))
        what = "new level" if index is None else f"level {index + 1}"

        def sound_entered(text: str | None) -> None:
            if text is None:
                return
            name = text.strip()
            sound = name if (folder is not None and (folder / name).is_file()) or (
                level is not None and name == level.sound) else str(self._sound_file(name))

            def velocities_entered(vtext: str | None) -> None:
                if vtext is None:
                    return
                vmin, vmax = parse_velocities(vtext)
                if index is None:
                    self.app.apply(AddLevel(hid, DynamicLevel(sound, vmin, vmax)))
                else:
                    self.app.apply(EditLevel(hid, index, {"sound": sound, "vmin": vmin,
                                                          "vmax": vmax}))

            self.app.push_screen(TextScreen(
                f"{hid} {what}: velocities VMIN VMAX (1..128) for {Path(sound).name}",
                "1 50", f"{like.vmin} {like.vmax}" if like else "1 128",
                check=velocities_problem), velocities_entered)

        self.app.push_screen(PathScreen(
            f"{hid} {what}: its sound (a .wav in {folder.name + '/' if folder else 'a folder'}"
            " or any path)", like.sound if like else "", check=sound_problem,
            placeholder="snare-head-1.wav", base=folder), sound_entered)

    def _sound_file(self, name: str) -> Path:
        p = Path(name).expanduser()
        if p.is_absolute():
            return p
        folder = self.app.doc.kit.sounds_dir
        return (folder / p) if folder is not None and (folder / p).is_file() else p.resolve()

    def action_force(self) -> None:
        """The hitpoint's force: the gain, in %, of every stroke on it (100 = as recorded)."""
        from drumtutor.tui.prompts import TextScreen

        if (found := self._hitpoint_or_refuse()) is None:
            return
        hid, h = found

        def entered(text: str | None) -> None:
            if not text or not text.strip():
                return
            try:
                force = parse_force(text)
            except ValueError as exc:
                self.app.status(str(exc), error=True)
                return
            self.app.apply(EditHitpoint(hid, {"force": force}))

        self.app.push_screen(TextScreen(f"{hid}: force in % (0..400; 100 = as recorded)",
                                        "100", f"{h.force:g}"), entered)

    def action_load_kit(self) -> None:
        self.app.files.open_kit()

    def action_save_kit_as(self) -> None:
        self.app.files.save_kit_as()

    def action_new_kit(self) -> None:
        self.app.files.new_kit()


def _level_text(level: DynamicLevel) -> str:
    return f"{level.sound}  {level.vmin}..{level.vmax}"


HITPOINT_KINDS = ("tip", "shoulder", "left-foot", "right-foot")


def parse_hitpoint_change(h: Hitpoint, text: str) -> dict:
    """``"x 5"`` -> the position with x = 5 cm; ``"kind shoulder"``; ``"name rim"``."""
    words = text.replace("=", " ").split()
    if len(words) != 2:
        raise ValueError(f"{text.strip()!r}: write x 5, kind shoulder or name rim")
    what, value = words[0].lower(), words[1]
    if what in ("x", "y", "z"):
        try:
            cm = float(value)
        except ValueError:
            raise ValueError(f"{value!r} is not a number of cm") from None
        if not math.isfinite(cm) or abs(cm) > 200:
            raise ValueError(f"{value} cm: a hitpoint lies within 2 m of its part")
        pos = list(h.position)
        pos["xyz".index(what)] = cm / 100.0
        return {"position": tuple(pos)}
    if what == "kind":
        if value not in HITPOINT_KINDS:
            raise ValueError(f"{value!r}: a kind is {', '.join(HITPOINT_KINDS)}")
        return {"kind": value}
    if what == "name":
        if not value.replace("-", "").replace("_", "").isalnum():
            raise ValueError(f"{value!r}: a name is letters, digits, - and _")
        return {"name": value}
    raise ValueError(f"{what!r}: change x, y, z, kind or name")


def parse_velocities(text: str) -> tuple[int, int]:
    """``"1 50"`` -> (1, 50): a level's velocity range (the kit's rules check the rest)."""
    words = text.replace("..", " ").split()
    if len(words) != 2:
        raise ValueError(f"{text.strip()!r}: two velocities, e.g. 1 50")
    try:
        lo, hi = int(words[0]), int(words[1])
    except ValueError:
        raise ValueError(f"{text.strip()}: the velocities are whole numbers 1..128") from None
    if not 1 <= lo <= hi <= 128:
        raise ValueError(f"{lo} {hi}: velocities 1..128, the first not above the second")
    return lo, hi


def parse_level(text: str) -> tuple[str, int, int]:
    """``"snare-head-1.wav 1 50"`` -> the sound and its velocity range (the sound's name may
    hold spaces: the two numbers are the last two words)."""
    words = text.strip().rsplit(maxsplit=2)
    if len(words) != 3:
        raise ValueError(f"{text.strip()!r}: write a sound and two velocities, "
                         "e.g. snare-head-1.wav 1 50")
    sound, lo, hi = words
    try:
        return sound, int(lo), int(hi)
    except ValueError:
        raise ValueError(f"{lo} {hi}: the velocities are whole numbers 1..128") from None


def parse_force(text: str) -> float:
    """``"150"`` or ``"150 %"`` -> 150.0 (the range is the kit's rule: 0..400)."""
    number = text.strip().removesuffix("%").strip()
    try:
        force = float(number)
    except ValueError:
        raise ValueError(f"{number!r} is not a number") from None
    if not math.isfinite(force):
        raise ValueError(f"{number!r} is not a finite number")
    return force


def _user_path(text: str | None) -> Path | None:
    """A typed path (``~`` expanded, relative to the working folder), or None if blank."""
    if text is None or not text.strip():
        return None
    return Path(text.strip()).expanduser()


def parse_exact(part_id: str, text: str) -> MovePart | RotatePart:
    """``"y 65"`` -> MovePart to 0.65 m; ``"rx -10"`` -> RotatePart to -10°."""
    words = text.replace("=", " ").split()
    if len(words) != 2:
        raise ValueError(f"{text!r}: write an axis and a number, e.g. y 65 or rx -10")
    axis, number = words[0].lower(), words[1]
    try:
        value = float(number)
    except ValueError:
        raise ValueError(f"{number!r} is not a number") from None
    if not math.isfinite(value):
        raise ValueError(f"{number!r} is not a finite number")
    if axis in ("x", "y", "z"):
        return MovePart(part_id, axis, value / 100.0, absolute=True)
    if axis in ("rx", "ry", "rz"):
        return RotatePart(part_id, axis[1], math.radians(value), absolute=True)
    raise ValueError(f"{axis!r}: the axis is x, y or z (position) or rx, ry, rz (rotation)")


def _part_label(part: Part) -> Text:
    size = f' {part.size[0]:g}"' if part.size else ""
    t = Text(part.id, style="bold")
    t.append(f"  {part.spec.label}{size}", style="dim")
    return t


class KitEditor(Vertical):
    DEFAULT_CSS = """
    KitEditor { height: 1fr; }
    KitEditor KitTree { height: 1fr; }
    KitEditor #part-info { height: auto; padding: 0 1; border-top: solid $panel; }
    KitEditor .keys { color: $text-muted; padding: 1 1 0 1; height: auto; }
    """

    def compose(self) -> ComposeResult:
        yield KitTree("kit", id="kit-tree")
        yield Static(id="part-info")
        yield Static(KIT_KEYS, classes="keys")

    @property
    def tree(self) -> KitTree:
        return self.query_one(KitTree)

    def rebuild(self) -> None:
        """Redraw the tree from the kit, keeping the selection on the same part."""
        kit = self.app.doc.kit
        tree = self.tree
        keep = tree.selected_part() if tree.cursor_node is not None else None
        keep_hid = tree.selected_hitpoint()
        tree.clear()
        tree.leaf_hids = {}
        tree.root.set_label(Text(f"{kit.name}", style="bold"))
        tree.root.data = ROOT_ID
        tree.root.expand()
        target = [tree.root]

        def add(node, part: Part) -> None:
            child = node.add(_part_label(part), data=part.id, expand=True)
            if part.id == keep:
                target[0] = child
            for h in part.hitpoints:
                hid = f"{part.id}/{h.name}"
                leaf = child.add_leaf(Text(f"· {hid}  ({h.kind})", style="cyan"), data=part.id)
                tree.leaf_hids[leaf.id] = hid
                if hid == keep_hid:
                    target[0] = leaf
            for c in part.children:
                add(child, c)

        for p in kit.root.children:
            add(tree.root, p)
        node = target[0]
        self.call_after_refresh(lambda: tree.move_cursor(node))
        self.show_info(keep or ROOT_ID, tree.leaf_hids.get(node.id))

    def on_tree_node_highlighted(self, event: Tree.NodeHighlighted) -> None:
        self.show_info(event.node.data or ROOT_ID, self.tree.leaf_hids.get(event.node.id))
        self.app.part_selected(event.node.data or ROOT_ID)

    def show_info(self, part_id: str, hid: str | None = None) -> None:
        kit = self.app.doc.kit
        info = self.query_one("#part-info", Static)
        part = kit.find(part_id) if part_id != ROOT_ID else None
        h = part.hitpoint(hid.split("/", 1)[1]) if part is not None and hid else None
        if h is not None:
            levels = ", ".join(_level_text(lv) for lv in h.levels) or "none (silent)"
            info.update(Text(
                f"{hid}: {h.kind} hitpoint   force {h.force:g} %   (f: set the force)\n"
                f"dynamic levels: {levels}\n"
                f"l levels · = place, kind, name · Enter hear it"))
            return
        if part is None:
            kids = ", ".join(kit.catalog.types[t].label for t in ops.allowed_children(kit, ROOT_ID))
            info.update(Text(f"kit {kit.name}: {sum(1 for _ in kit.parts())} parts, "
                             f"{len(kit.hitpoint_ids())} hitpoints\nadd (Insert/i): {kids}"))
            return
        pos = "  ".join(f"{a} {v * 100:+.1f}" for a, v in zip("xyz", part.position))
        rot = "  ".join(f"{a} {math.degrees(v):+.0f}°" for a, v in zip("xyz", part.rotation))
        moves = ", ".join(part.spec.move) or "none"
        rots = ", ".join(part.spec.rotate) or "none"
        kids = ", ".join(kit.catalog.types[t].label for t in ops.allowed_children(kit, part.id))
        info.update(Text(
            f"{part.id}: {part.spec.label}   hand priority {part.priority:+d}\n"
            f"position cm  {pos}   (moves along {moves})\n"
            f"rotation     {rot}   (rotates about {rots})\n"
            f"add (Insert/i): {kids or 'nothing'}"))
