"""What Hydrogen's drumkit and song files share: safe XML parsing (defusedxml: the files
are untrusted), namespace-free element access, instruments with their layers, and the
role an instrument plays in a drum kit, guessed from its name.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from drumtutor.core.base.errors import DrumtutorError

H2_TICKS_PER_QUARTER = 48  # Hydrogen's note positions: 192 to a 4/4 bar
MAX_XML_BYTES = 64 * 1024 * 1024


MAX_H2_INSTRUMENTS = 256  # Hydrogen's own kits: 16 to 48


class HydrogenError(DrumtutorError):
    """A Hydrogen file that cannot be read."""


def parse_xml(path: Path):
    """The root element, namespaces stripped. Raises ``HydrogenError`` (one line)."""
    import defusedxml.ElementTree as DET
    from defusedxml import DefusedXmlException

    try:
        size = path.stat().st_size
    except FileNotFoundError:
        raise HydrogenError("file not found", path) from None
    except OSError as exc:
        raise HydrogenError(f"cannot read: {exc.strerror}", path) from None
    if size > MAX_XML_BYTES:
        raise HydrogenError(f"file too large ({size} bytes)", path)
    try:
        root = DET.parse(str(path)).getroot()
    except DefusedXmlException as exc:
        raise HydrogenError(f"refused unsafe XML ({type(exc).__name__})", path) from None
    except Exception as exc:  # noqa: BLE001 - ParseError and friends: said in one line
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise HydrogenError(f"not readable XML ({msg})", path) from None
    for el in root.iter():
        if isinstance(el.tag, str) and "}" in el.tag:
            el.tag = el.tag.split("}", 1)[1]
    return root


def text(el, name: str, default: str = "") -> str:
    c = el.find(name) if el is not None else None
    return (c.text or "").strip() if c is not None and c.text is not None else default


# No number Hydrogen writes comes near this; a larger one (``<velocity>1e308``) would
# overflow the arithmetic after it (x 128, rounding) far from where it was read.
MAX_NUMBER = 1e9


def number(el, name: str, default: float, file: str | Path | None = None,
           where: str | None = None) -> float:
    """The number in ``el``'s child ``name``; ``default`` when missing, not a number, NaN
    or infinite; one larger than ``MAX_NUMBER`` either way is refused, naming ``file``
    and ``where``."""
    raw = text(el, name, "")
    try:
        v = float(raw)
    except ValueError:
        return default
    if not math.isfinite(v):
        return default
    if abs(v) > MAX_NUMBER:
        place = f"{where}: <{name}>" if where else f"<{name}>"
        raise HydrogenError(f"{raw[:40]} is out of range (at most {MAX_NUMBER:g} either way)",
                            file, place)
    return v


@dataclass
class H2Layer:
    filename: str
    vmin: float  # 0..1
    vmax: float
    gain: float = 1.0


@dataclass
class H2Instrument:
    id: str
    name: str
    volume: float = 1.0
    gain: float = 1.0
    mute_group: int = -1
    layers: list[H2Layer] = field(default_factory=list)


def instruments(root, file: str | Path | None = None) -> list[H2Instrument]:
    """The instruments of a drumkit_info or song root (in ``file``, named in errors):
    layers under instrumentComponent (Hydrogen >= 0.9.7), directly under the instrument,
    or a lone ``filename`` (old kits)."""
    out = []
    lst = root.find("instrumentList")
    found = lst.findall("instrument") if lst is not None else []
    # Real kits have a few dozen; 20,000 took 106 s to map before this.
    if len(found) > MAX_H2_INSTRUMENTS:
        raise HydrogenError(f"{len(found)} instruments (at most {MAX_H2_INSTRUMENTS})", file)
    for el in found:
        where = f"instrument {text(el, 'id')}"
        ins = H2Instrument(text(el, "id"), text(el, "name") or f"instrument {text(el, 'id')}",
                           number(el, "volume", 1.0, file, where),
                           number(el, "gain", 1.0, file, where),
                           int(number(el, "muteGroup", -1, file, where)))
        layers = [ly for comp in el.findall("instrumentComponent") for ly in comp.findall("layer")]
        layers += el.findall("layer")
        for ly in layers:
            fn = text(ly, "filename")
            if fn:
                at = f"{where} layer {fn[:40]!r}"
                ins.layers.append(H2Layer(fn, number(ly, "min", 0.0, file, at),
                                          number(ly, "max", 1.0, file, at),
                                          number(ly, "gain", 1.0, file, at)))
        if not ins.layers and text(el, "filename"):
            ins.layers.append(H2Layer(text(el, "filename"), 0.0, 1.0))
        out.append(ins)
    return out


# Role from the name: (pattern, role, articulation), first match wins. Articulations: the
# sounds of ``drumtutor.core.formats.drummap`` (snare head/rim, hi-hat closed/open/half/pedal, ride
# bow/bell, tom order).
_RULES = [
    ((r"\b(clap|snap|shaker|maraca|tamb|conga|bongo|clave|wood|cajon|djembe|whistle|zap|fx|"
      r"(?<!rim )click|glass|agogo|triangle|sangban|dununba|kenkeni|(?<!bass )drum \d|none)"),
     None, ""),
    (r"cow ?bell", "cowbell", "body"),
    (r"splash", "splash", "edge"),
    (r"china|chinese", "china", "edge"),
    (r"(ride|cymbal).*(bell|cup)|^(paiste )?bell$|\bbell\b", "ride", "bell"),
    (r"ride", "ride", "bow"),
    (r"crash|cymbal|\bcc\b", "crash", "edge"),
    (r"(hat|hh|hi-?hat).*(pedal|foot|\bpd\b)|pedal.*(hat|hh)", "hihat", "pedal"),
    (r"(hat|hh).*(semi|half|swish|\blow\b)", "hihat", "half"),
    (r"(hat|hh).*(open|\bop\b|free|ring)|open.*(hat|hh)|\bohh\b", "hihat", "open"),
    (r"(hat|hh)", "hihat", "closed"),
    (r"floor", "tom", "floor"),
    (r"\btom", "tom", "tom"),
    (r"(snare|\bsn\b).*(rim|side|stick|cross)|side ?stick|^(pearl )?stick$|rim ?(click|shot)?",
     "snare", "rim"),
    (r"snare|\bsd\b", "snare", "head"),
    (r"kick|bass ?drum|\bbd\b", "kick", "pedal"),
]


def role_of(name: str) -> tuple[str | None, str]:
    """(role, articulation) a Hydrogen instrument plays, from its name; (None, "") for
    percussion that is no part of a drum kit (claps, shakers, congas ...)."""
    n = name.lower()
    n = re.sub(r"\(.*?\)", "", n)  # "Kick (Tama Superstar 22")": the brand is no role
    n = re.sub(r"^[a-g]#?\d\s*-\s*", "", n)  # "c3 - bass drum 1": a MIDI key label
    for pattern, role, art in _RULES:
        if re.search(pattern, n):
            return role, art
    return None, ""


# Hand percussion a drummer can play with sticks on a drum-kit part, and how high it
# sounds (0 highest .. 3 lowest, the toms' scale of ``tom_rank``); bells go to a cowbell.
# Claps, shakers, maracas, tambourines and snaps have no part to play them on.
_HAND_DRUMS = [
    (r"(dun|sangban|kenkeni|agogo|gankogui).*bell|\bbell\b.*(dun|sangban|kenkeni)", "bell"),
    (r"kenkeni", 0.5), (r"sangban", 1.5), (r"dununba|dundun|doundoun", 2.8),
    (r"djembe.*slap", 0.2), (r"djembe.*tone", 1.0), (r"djembe.*(bass|low)", 2.6),
    (r"djembe", 1.0),
    (r"bongo.*(hi|high)", 0.0), (r"bongo", 0.4),
    (r"(conga|quinto).*(hi|high|slap|mute)|quinto", 0.8), (r"tumba|conga.*(lo|low)", 2.2),
    (r"conga", 1.4), (r"cajon.*(slap|high|hi)", 0.6), (r"cajon", 2.7),
    (r"timbal", 0.3), (r"tabla", 0.6), (r"taiko", 2.9), (r"(?<!bass )drum \d", 1.5),
]


def hand_drum_of(name: str) -> float | str | None:
    """How a hand-percussion instrument is approximated: a tom rank (0 high .. 3 low), the
    cowbell ("bell"), or None (nothing a stick plays)."""
    n = re.sub(r"\(.*?\)", "", name.lower())
    for pattern, what in _HAND_DRUMS:
        if re.search(pattern, n):
            return what
    return None


def tom_rank(name: str) -> float:
    """Higher toms first: hi/high/1 < mid/2 < low/3 < floor."""
    n = name.lower()
    if "floor" in n:
        return 3.0
    for words, r in ((("hi", "high", "1"), 0.0), (("mid", "2"), 1.0), (("low", "lo", "3"), 2.0)):
        if any(re.search(rf"\b{w}\b|{w}$", n) for w in words):
            return r
    return 1.5
