"""A synthetic full-LOA H-Anim 1.1 humanoid (94 joints) for tests and benchmarks.

Real humanoid files have 70-90 joints, limits and Inline bodies; the shared test files have
17 and 41.  ``write_full_humanoid(out_dir)`` writes such a file (every H-Anim 1.1 joint:
the whole spine, face, feet and fingers; limits on every joint; one Inline box body per
segment) so the reader and the IK can be exercised on the large case.  The joint centres
follow the default drummer's proportions, the extra joints interpolated between them.

Variants for "any humanoid plays" (``drumtutor.core.hanim.drumming``): ``height`` scales the whole
figure (1.75 m by default), ``limits=False`` leaves every joint without limits (as most
files found in the wild), ``face`` / ``fingers`` drop those joints (87 / 56 / 49 joints)
and ``omit`` drops the named joints with everything below them (a figure without arms).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from drumtutor.core.base.atomic import write_text_atomic

SPINE = ["vl5", "vl4", "vl3", "vl2", "vl1", *[f"vt{i}" for i in range(12, 0, -1)],
         *[f"vc{i}" for i in range(7, 0, -1)]]
FACE = ["l_eyelid_joint", "r_eyelid_joint", "l_eyeball_joint", "r_eyeball_joint",
        "l_eyebrow_joint", "r_eyebrow_joint", "temporomandibular"]
FINGERS = ["thumb", "index", "middle", "ring", "pinky"]


def _fmt(v: float) -> str:
    s = f"{v:.4f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def _vec(v: np.ndarray) -> str:
    return " ".join(_fmt(float(x)) for x in v)


HEIGHT = 1.75


def skeleton(height: float = HEIGHT, face: bool = True, fingers: bool = True,
             omit: tuple[str, ...] = ()) -> list[tuple[str, str | None, np.ndarray]]:
    """(name, parent, centre) for every joint, parents first; see the module docstring."""
    out = _skeleton()
    gone = set(omit)
    if not face:
        gone.update(FACE)
    if not fingers:
        gone.update(n for n, _, _ in out if any(f in n for f in FINGERS))
    kept = []
    for name, parent, c in out:
        if name in gone or parent in gone:
            gone.add(name)
            continue
        kept.append((name, parent, c * (height / HEIGHT)))
    return kept


def _skeleton() -> list[tuple[str, str | None, np.ndarray]]:
    j: list[tuple[str, str | None, np.ndarray]] = []

    def add(name: str, parent: str | None, c: tuple[float, float, float]) -> None:
        j.append((name, parent, np.array(c, dtype=float)))

    add("HumanoidRoot", None, (0.0, 0.96, -0.01))
    add("sacroiliac", "HumanoidRoot", (0.0, 0.98, -0.04))
    for s, x in (("l", 0.09), ("r", -0.09)):
        add(f"{s}_hip", "sacroiliac", (x, 0.9275, 0.0))
        add(f"{s}_knee", f"{s}_hip", (x, 0.4985, 0.0))
        add(f"{s}_ankle", f"{s}_knee", (x, 0.068, 0.0))
        add(f"{s}_subtalar", f"{s}_ankle", (x, 0.05, -0.01))
        add(f"{s}_midtarsal", f"{s}_subtalar", (x, 0.04, 0.06))
        add(f"{s}_metatarsal", f"{s}_midtarsal", (x, 0.02, 0.15))
    ys = np.linspace(1.02, 1.56, len(SPINE))
    parent = "HumanoidRoot"
    for name, y in zip(SPINE, ys, strict=True):
        add(name, parent, (0.0, float(y), -0.05))
        parent = name
    add("skullbase", "vc1", (0.0, 1.585, -0.02))
    for name, c in zip(FACE, [(0.03, 1.66, 0.08), (-0.03, 1.66, 0.08), (0.03, 1.655, 0.07),
                              (-0.03, 1.655, 0.07), (0.03, 1.68, 0.085), (-0.03, 1.68, 0.085),
                              (0.0, 1.6, 0.03)], strict=True):
        add(name, "skullbase", c)
    for s, sx in (("l", 1.0), ("r", -1.0)):
        add(f"{s}_sternoclavicular", "vt1", (0.025 * sx, 1.43, 0.02))
        add(f"{s}_acromioclavicular", f"{s}_sternoclavicular", (0.15 * sx, 1.43, -0.03))
        add(f"{s}_shoulder", f"{s}_acromioclavicular", (0.18 * sx, 1.4115, -0.03))
        add(f"{s}_elbow", f"{s}_shoulder", (0.205 * sx, 1.086, -0.03))
        add(f"{s}_wrist", f"{s}_elbow", (0.225 * sx, 0.8305, -0.03))
        for k, f in enumerate(FINGERS):
            z = -0.03 + 0.035 - 0.017 * k
            parts = [1, 2, 3] if f == "thumb" else [0, 1, 2, 3]
            prev = f"{s}_wrist"
            for i, seg in enumerate(parts):
                y = 0.8305 - 0.03 - 0.028 * (i + (0 if f == "thumb" else 1))
                name = f"{s}_{f}{seg}"
                add(name, prev, ((0.225 + (0.02 if f == "thumb" else 0.0)) * sx, y, z))
                prev = name
    return j


def _box_text(lo: np.ndarray, hi: np.ndarray) -> str:
    pts = [[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    faces = "0 1 3 2 -1 4 6 7 5 -1 0 4 5 1 -1 2 3 7 6 -1 0 2 6 4 -1 1 5 7 3 -1"
    p = ", ".join(_vec(np.array(q)) for q in pts)
    return ("#VRML V2.0 utf8\nShape { appearance Appearance { material Material { "
            "diffuseColor 0.7 0.6 0.5 } }\n  geometry IndexedFaceSet { creaseAngle 0.5 "
            f"coord Coordinate {{ point [ {p} ] }}\n    coordIndex [ {faces} ] }} }}\n")


def full_humanoid_files(height: float = HEIGHT, limits: bool = True, face: bool = True,
                        fingers: bool = True, omit: tuple[str, ...] = ()) -> dict[str, str]:
    """Relative path -> text of the synthetic humanoid (``full.wrl`` + segment files)."""
    joints = skeleton(height, face, fingers, omit)
    kids: dict[str | None, list[tuple[str, str | None, np.ndarray]]] = {}
    for j in joints:
        kids.setdefault(j[1], []).append(j)
    centre = {n: c for n, _, c in joints}
    files: dict[str, str] = {}
    out = ["#VRML V2.0 utf8",
           "PROTO Joint [ exposedField SFString name \"\" exposedField SFVec3f center 0 0 0",
           "  exposedField MFNode children [] exposedField MFFloat llimit []",
           "  exposedField MFFloat ulimit [] exposedField MFFloat stiffness [ 0 0 0 ]",
           "  exposedField SFVec3f translation 0 0 0 exposedField SFRotation rotation 0 0 1 0 ]",
           "{ Transform { center IS center children IS children translation IS translation",
           "  rotation IS rotation } }",
           "PROTO Segment [ exposedField SFString name \"\" exposedField MFNode children []",
           "  exposedField SFFloat mass 0 ] { Group { children IS children } }",
           "PROTO Humanoid [ exposedField SFString name \"\" exposedField SFString version \"1.1\"",
           "  exposedField MFNode humanoidBody [] exposedField MFNode joints [] ]",
           "{ Group { children IS humanoidBody } }",
           'DEF hanim_full Humanoid { name "full" version "1.1" humanoidBody [']

    def write(name: str, ind: str) -> None:
        c = centre[name]
        child_c = [centre[k[0]] for k in kids.get(name, [])]
        end = np.mean(child_c, axis=0) if child_c else c + np.array([0.0, -0.03, 0.0])
        lo = np.minimum(c, end) - 0.02
        hi = np.maximum(c, end) + 0.02
        seg = f"{name}_body"
        files[f"segments/{seg}.wrl"] = _box_text(lo, hi)
        out.append(f'{ind}DEF hanim_{name} Joint {{ name "{name}" center {_vec(c)}')
        if name != "HumanoidRoot" and limits:
            out.append(f"{ind}  llimit [ -1 -0.5 -0.5 ] ulimit [ 1 0.5 0.5 ] "
                       "stiffness [ 0.2 0.5 0.3 ]")
        out.append(f'{ind}  children [ Segment {{ name "{seg}" mass 1 children [ '
                   f'Inline {{ url "segments/{seg}.wrl" }} ] }}')
        for k in kids.get(name, []):
            write(k[0], ind + "    ")
        out.append(f"{ind}  ] }}")

    write("HumanoidRoot", "  ")
    out.append("  ]")
    out.append("  joints [ " + " ".join(f"USE hanim_{n}" for n, _, _ in joints) + " ]")
    out.append("}")
    files["full.wrl"] = "\n".join(out) + "\n"
    return files


def write_full_humanoid(out_dir: str | Path, **variant) -> Path:
    """Write the synthetic humanoid under ``out_dir``; returns the main file's path.
    ``variant``: the keyword arguments of ``full_humanoid_files``."""
    out = Path(out_dir)
    for rel, text in full_humanoid_files(**variant).items():
        p = out / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        write_text_atomic(p, text)
    return out / "full.wrl"
