"""VRML97 tokenizer / parser units."""
from __future__ import annotations

import numpy as np
import pytest

from drumtutor.core.base.errors import HanimError
from drumtutor.core.hanim.vrml import Node, load_vrml, parse_string

H = "#VRML V2.0 utf8\n"

ALL_TYPES_PROTO = H + """
PROTO AllTypes [
  field SFBool b FALSE            field SFColor c 0 0 0
  field SFFloat f 0               field SFInt32 i 0
  field SFRotation r 0 0 1 0      field SFString s ""
  field SFTime t 0                field SFVec2f v2 0 0
  field SFVec3f v3 0 0 0          field SFNode n NULL
  field SFImage img 0 0 0
  field MFColor mc []             field MFFloat mf []
  field MFInt32 mi []             field MFNode mn []
  field MFRotation mr []          field MFString ms []
  field MFVec2f mv2 []            field MFVec3f mv3 []
  eventIn SFBool set_b            eventOut SFBool b_changed
] { Group { } }
"""


def one(text: str) -> Node:
    scene = parse_string(text)
    assert len(scene.roots) == 1
    return scene.roots[0]


def test_every_field_type_bracketed() -> None:
    n = one(ALL_TYPES_PROTO + """
    AllTypes {
      b TRUE c 1 0.5 0 f -1.5e2 i 0x1F r 0 1 0 1.57 s "a \\"q\\" \\\\ b" t 12.5
      v2 1 2 v3 1 2 3 n Group { } img 2 1 1 0xFF 0x00
      mc [ 1 0 0, 0 1 0 ] mf [ 1, 2.5, -3 ] mi [ 1 2 -1 3 ] mn [ Group {} Transform {} ]
      mr [ 0 1 0 1, 1 0 0 2 ] ms [ "x" "y z" ] mv2 [ 1 2 3 4 ] mv3 [ 1 2 3, 4 5 6 ]
    }""")
    f = n.fields
    assert f["b"] is True
    np.testing.assert_allclose(f["c"], [1, 0.5, 0])
    assert f["f"] == -150.0
    assert f["i"] == 31 and isinstance(f["i"], int)
    np.testing.assert_allclose(f["r"], [0, 1, 0, 1.57])
    assert f["s"] == 'a "q" \\ b'
    assert f["t"] == 12.5
    np.testing.assert_allclose(f["v2"], [1, 2])
    np.testing.assert_allclose(f["v3"], [1, 2, 3])
    assert isinstance(f["n"], Node) and f["n"].type == "Group"
    assert f["img"] == (2, 1, 1, (255, 0))
    assert f["mc"].shape == (2, 3)
    np.testing.assert_allclose(f["mf"], [1, 2.5, -3])
    assert f["mi"].dtype == np.int64 and f["mi"].tolist() == [1, 2, -1, 3]
    assert [x.type for x in f["mn"]] == ["Group", "Transform"]
    assert f["mr"].shape == (2, 4)
    assert f["ms"] == ["x", "y z"]
    assert f["mv2"].shape == (2, 2)
    np.testing.assert_allclose(f["mv3"], [[1, 2, 3], [4, 5, 6]])


def test_mf_single_values_without_brackets() -> None:
    n = one(ALL_TYPES_PROTO + """
    AllTypes { mc 1 0 0 mf 2.5 mi 7 mn Group {} mr 0 1 0 3 ms "only" mv2 1 2 mv3 4 5 6 }""")
    f = n.fields
    assert f["mc"].shape == (1, 3)
    assert f["mf"].tolist() == [2.5]
    assert f["mi"].tolist() == [7]
    assert len(f["mn"]) == 1
    assert f["mr"].shape == (1, 4)
    assert f["ms"] == ["only"]
    assert f["mv2"].shape == (1, 2)
    assert f["mv3"].tolist() == [[4, 5, 6]]


def test_empty_lists_null_and_comments() -> None:
    n = one(H + """# a comment
    Transform { # here too
      children [ ] # and here
      translation 1, 2, 3   # commas are whitespace
    }""")
    assert n.fields["children"] == []
    np.testing.assert_allclose(n.fields["translation"], [1, 2, 3])
    s = one(H + "Shape { appearance NULL geometry Box { size 1 2 3 } }")
    assert s.fields["appearance"] is None
    assert s.fields["geometry"].type == "Box"


def test_numeric_list_with_comments_and_hex() -> None:
    n = one(H + "IndexedFaceSet { coordIndex [ 0 1 2 # tri\n -1 0x3 4 5 -1 ] }")
    assert n.fields["coordIndex"].tolist() == [0, 1, 2, -1, 3, 4, 5, -1]


def test_standard_node_field_types() -> None:
    n = one(H + """Transform { rotation 0 1 0 0.5 scale 2 2 2 center 0 1 0
      children Shape { geometry IndexedFaceSet { ccw FALSE solid FALSE creaseAngle 1
        coord Coordinate { point [ 0 0 0, 1 0 0, 0 1 0 ] } coordIndex [ 0 1 2 ] } } }""")
    assert n.fields["rotation"].shape == (4,)
    ifs = n.fields["children"][0].fields["geometry"]
    assert ifs.fields["ccw"] is False and ifs.fields["solid"] is False
    assert ifs.fields["creaseAngle"] == 1.0
    assert ifs.fields["coord"].fields["point"].shape == (3, 3)


def test_def_use_is_the_same_node() -> None:
    scene = parse_string(H + """
    DEF M Material { diffuseColor 1 0 0 }
    Shape { appearance Appearance { material USE M } }
    Shape { appearance Appearance { material USE M } }""")
    m, s1, s2 = scene.roots
    assert m.def_name == "M"
    assert s1.fields["appearance"].fields["material"] is m
    assert s2.fields["appearance"].fields["material"] is m
    assert scene.defs["M"] is m


def test_use_of_undefined_name_is_an_error() -> None:
    with pytest.raises(HanimError) as e:
        parse_string(H + "Group { children [ USE Nope ] }", "x.wrl")
    assert "Nope" in str(e.value) and e.value.where == "line 2, column 20"


def test_proto_and_externproto_skipped_instances_read() -> None:
    scene = parse_string(H + """
    PROTO Joint [
      exposedField SFVec3f center 0 0 0
      exposedField MFNode children []
      exposedField MFFloat llimit []
      exposedField SFString name ""
      eventIn SFRotation set_rotation
    ] {
      Transform { center IS center children IS children
        children [ DEF Inner Shape { geometry Sphere {} } ] }
      ROUTE Inner.foo TO Inner.bar
    }
    EXTERNPROTO Segment [ exposedField SFString name exposedField MFNode children
      exposedField SFFloat mass ] [ "urn:web3d:h-anim:Segment" "protos.wrl#Segment" ]
    DEF J Joint { name "l_knee" center 0 0.5 0 llimit [ -1 0 0 ]
      children [ Segment { name "l_calf" mass 3 } ] }
    ROUTE J.center_changed TO J.set_center
    """)
    assert set(scene.protos) == {"Joint", "Segment"}
    assert scene.protos["Joint"]["center"] == "SFVec3f"
    assert len(scene.roots) == 1
    j = scene.roots[0]
    assert j.type == "Joint" and j.interface is not None
    assert j.fields["name"] == "l_knee"
    np.testing.assert_allclose(j.fields["center"], [0, 0.5, 0])
    seg = j.fields["children"][0]
    assert seg.type == "Segment" and seg.fields["mass"] == 3.0
    assert scene.warnings == []


def test_is_outside_proto_is_an_error() -> None:
    with pytest.raises(HanimError, match="IS"):
        parse_string(H + "Transform { center IS c }")


def test_unknown_node_skipped_with_warning() -> None:
    scene = parse_string(H + """Group { children [
      Frobnicator { speed 3 name "x" list [ 1 2 3 ] kids [ Group {} ] flag TRUE }
      Transform {} ] }""", "u.wrl")
    g = scene.roots[0]
    assert [c.type for c in g.fields["children"]] == ["Transform"]
    assert len(scene.warnings) == 1
    assert "Frobnicator" in scene.warnings[0] and "u.wrl: line 3, column 7" in scene.warnings[0]


def test_unknown_field_of_known_node_is_guessed() -> None:
    n = one(H + 'Group { extra 1 2 3 label "a" more [ "b" ] nodes [ Group {} ] }')
    np.testing.assert_allclose(n.fields["extra"], [1, 2, 3])
    assert n.fields["label"] == "a" and n.fields["more"] == ["b"]
    assert n.fields["nodes"][0].type == "Group"


def test_script_interface_declarations() -> None:
    n = one(H + """Script { url "javascript: x" field SFFloat k 2 eventIn SFTime tick
      eventOut SFFloat out directOutput TRUE }""")
    assert n.type == "Script" and n.fields["directOutput"] is True


@pytest.mark.parametrize(("text", "where", "fragment"), [
    ("Group {\n  children [ Box { size 1 2 } ]\n}", "line 3, column 29", "number"),
    ("Transform { translation 1 2 }", "line 2, column 29", "number"),
    ("Group { children [ Box {} ", "line 2, column 18", "never closed"),
    ('WorldInfo { title "abc }', "line 2, column 19", "unterminated string"),
    ("Shape { geometry Box { size 1 2 3 } ] }", "line 2, column 37", "field name"),
    ("Group { children [ 12 ] }", "line 2, column 20", "node"),
    ("Material { diffuseColor 1 0 zero }", "line 2, column 29", "number"),
    ("Shape { ccw MAYBE }", "line 2, column 13", "cannot read"),
    ("IndexedFaceSet { coordIndex [ 0 1.5 2 ] }", "line 2, column 33", "integer"),
    ("Coordinate { point [ 1 2 3 4 ] }", "line 2, column 20", "multiple of 3"),
])
def test_errors_carry_line_and_column(text: str, where: str, fragment: str) -> None:
    with pytest.raises(HanimError) as e:
        parse_string(H + text, "bad.wrl")
    assert e.value.where == where, str(e.value)
    assert e.value.file == "bad.wrl"
    assert fragment in e.value.message
    assert str(e.value).startswith(f"bad.wrl: {where}: ")


def test_header_required() -> None:
    with pytest.raises(HanimError, match="VRML 1.0"):
        parse_string("#VRML V1.0 ascii\nSeparator {}")
    with pytest.raises(HanimError, match="#VRML V2.0 utf8"):
        parse_string("Group {}")


def test_inline_resolved_relative_to_file(tmp_path) -> None:
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "body.wrl").write_text(
        H + 'Inline { url "deeper/leaf.wrl" } DEF B Box { size 1 1 1 }')
    (tmp_path / "parts" / "deeper").mkdir()
    (tmp_path / "parts" / "deeper" / "leaf.wrl").write_text(H + "Sphere { radius 2 }")
    main = tmp_path / "main.wrl"
    main.write_text(H + 'Group { children [ Inline { url [ "http://x/y.wrl" "parts/body.wrl" ] }'
                    ' Inline { url "parts/body.wrl" } ] }')
    scene = load_vrml(main)
    a, b = scene.roots[0].fields["children"]
    assert a.inline is not None and [n.type for n in a.inline] == ["Inline", "Box"]
    assert a.inline is b.inline  # the same file is read once
    assert a.inline[0].inline[0].type == "Sphere"


def test_missing_inline_is_a_clear_error(tmp_path) -> None:
    main = tmp_path / "main.wrl"
    main.write_text(H + 'Group {\n  children Inline { url "nothere.wrl" } }')
    with pytest.raises(HanimError) as e:
        load_vrml(main)
    assert e.value.file == str(main)
    assert e.value.where == "line 3, column 12"
    assert "nothere.wrl" in e.value.message


def test_inline_cycle_refused(tmp_path) -> None:
    (tmp_path / "a.wrl").write_text(H + 'Inline { url "b.wrl" }')
    (tmp_path / "b.wrl").write_text(H + 'Inline { url "a.wrl" }')
    with pytest.raises(HanimError, match="cycle"):
        load_vrml(tmp_path / "a.wrl")


def test_missing_file_and_gzip(tmp_path) -> None:
    import gzip

    with pytest.raises(HanimError, match="not found"):
        load_vrml(tmp_path / "none.wrl")
    p = tmp_path / "z.wrl.gz"
    p.write_bytes(gzip.compress((H + "Box {}").encode()))
    assert load_vrml(p).roots[0].type == "Box"


def test_inline_url_forms(tmp_path) -> None:
    (tmp_path / "my part.wrl").write_text(H + "Box {}")
    (tmp_path / "abs.wrl").write_text(H + "Sphere {}")
    main = tmp_path / "main.wrl"
    main.write_text(H + 'Inline { url "file:my%20part.wrl" }\n'
                    f'Inline {{ url "{(tmp_path / "abs.wrl").as_posix()}" }}\n'
                    'Inline { url "my part.wrl#frag" }')
    a, b, c = load_vrml(main).roots
    assert a.inline[0].type == "Box" and b.inline[0].type == "Sphere"
    assert c.inline is a.inline


def test_limits_of_numbers_and_nesting() -> None:
    with pytest.raises(HanimError, match="out of range") as e:
        parse_string(H + "Coordinate { point [ 0 0 0, 1e999 0 0 ] }")
    assert e.value.where == "line 2, column 29"
    deep = H + "Group { children [ " * 300 + "] } " * 300
    with pytest.raises(HanimError, match="nested more than"):
        parse_string(deep)
    ok = H + "Group { children [ " * 200 + "] } " * 200
    assert parse_string(ok).roots[0].type == "Group"


def test_mangled_files_give_only_hanim_errors() -> None:
    """Random truncations and corruptions: a HanimError or a result, never a traceback."""
    import random

    from drumtutor.core.hanim import humanoid_from_string
    from drumtutor.core.hanim.drummer import DRUMMER_DIR

    texts = [(DRUMMER_DIR / "drummer.wrl").read_text()[:12000],
             (DRUMMER_DIR / "segments" / "l_hand.wrl").read_text()[:6000]]
    rng = random.Random(7)
    for _ in range(250):
        t = rng.choice(texts)
        op = rng.random()
        if op < 0.3:
            t = t[:rng.randrange(len(t))]
        elif op < 0.7:
            for _ in range(rng.randint(1, 5)):
                i = rng.randrange(len(t))
                t = t[:i] + rng.choice('{}[]"#.,-0x1e TRUE NULL USE DEF IS PROTO\n') + t[i + 1:]
        else:
            i = rng.randrange(len(t))
            t = t[:i] + t[i + rng.randint(1, 200):]
        try:
            humanoid_from_string(t, "m.wrl")
        except HanimError as exc:
            assert str(exc).startswith("m.wrl")


def test_route_syntax_checked_and_externproto_typed() -> None:
    with pytest.raises(HanimError, match="'.'"):
        parse_string(H + "DEF A Group {}\nROUTE A TO A.b")
    scene = parse_string(H + """EXTERNPROTO Thing [ exposedField MFVec3f pts
      exposedField SFBool on ] "thing.wrl#Thing"
      Thing { pts 1 2 3 on TRUE }""")
    n = scene.roots[0]
    assert n.fields["pts"].shape == (1, 3) and n.fields["on"] is True
    assert n.interface == {"pts": "MFVec3f", "on": "SFBool"}
