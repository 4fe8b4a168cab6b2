"""drumtutor.core.hanim.check.describe on small files and on bad input."""
from __future__ import annotations

import pytest

from drumtutor.core.base.errors import HanimError
from drumtutor.core.hanim.check import check, describe

H = "#VRML V2.0 utf8\n"


def test_describe_counts(tmp_path) -> None:
    (tmp_path / "seg.wrl").write_text(H + "Shape { geometry Box { size 1 1 1 } }")
    p = tmp_path / "f.wrl"
    p.write_text(H + """Humanoid { name "tiny" version "1.1" humanoidBody [
      Joint { name "HumanoidRoot" children [ Segment { name "pelvis" children [
        Inline { url "seg.wrl" } Site { name "a" } ] } Joint { name "sacroiliac" } ] } ] }""")
    assert describe(p) == "tiny: H-Anim 1.1, 2 joints, 1 segment, 1 site, 12 triangles"


def test_describe_missing_inline(tmp_path) -> None:
    p = tmp_path / "f.wrl"
    p.write_text(H + 'Humanoid { humanoidBody Joint { children Segment {\n'
                 '  children Inline { url "gone.wrl" } } } }')
    with pytest.raises(HanimError) as e:
        describe(p)
    assert str(e.value) == f"{p}: line 3, column 12: Inline file not found: gone.wrl"


def test_describe_malformed(tmp_path) -> None:
    p = tmp_path / "f.wrl"
    p.write_text(H + "Humanoid { name 12 }")
    with pytest.raises(HanimError) as e:
        describe(p)
    assert e.value.where == "line 2, column 17" and e.value.file == str(p)


def test_check_returns_warnings(tmp_path) -> None:
    p = tmp_path / "w.wrl"
    p.write_text(H + """Humanoid { name "w" humanoidBody Joint { name "HumanoidRoot"
      children [ Gizmo { } ] } }""")
    line, warnings = check(p)
    assert line == "w: H-Anim version unknown, 1 joint, 0 segments, 0 sites, 0 triangles"
    assert warnings == [f"{p}: line 3, column 18: unknown node type 'Gizmo' skipped"]


def test_error_inside_inline_names_that_file(tmp_path) -> None:
    (tmp_path / "seg.wrl").write_text(H + "Shape { geometry Box { size 1 1 } }")
    p = tmp_path / "f.wrl"
    p.write_text(H + 'Humanoid { humanoidBody Joint { children Segment {\n'
                 '  children Inline { url "seg.wrl" } } } }')
    with pytest.raises(HanimError) as e:
        describe(p)
    assert e.value.file == str(tmp_path / "seg.wrl") and e.value.where == "line 2, column 33"
