"""Building the H-Anim model from parsed scenes."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumtutor.core.base.errors import HanimError
from drumtutor.core.hanim import canonical_name, humanoid_from_string, load_humanoid

H = "#VRML V2.0 utf8\n"

TRI = """Shape { appearance Appearance { material Material { diffuseColor 1 0 0
  specularColor 0.5 0.5 0.5 shininess 0.7 transparency 0.25 } }
  geometry IndexedFaceSet { coord Coordinate { point [ 0 0 0, 0.1 0 0, 0 0.1 0, 0 0 0.1 ] }
  coordIndex [ 0 2 1 -1 0 1 3 -1 0 3 2 -1 1 2 3 -1 ] } }"""


@pytest.mark.parametrize("name", ["l_knee", "L_Knee", "hanim_l_knee", "LeftKnee", "left_knee",
                                  "HANIM_L_KNEE"])
def test_canonical_names(name: str) -> None:
    assert canonical_name(name) == "l_knee"


@pytest.mark.parametrize(("name", "want"), [("LeftUpLeg", "l_hip"), ("RightForeArm", "r_elbow"),
                                            ("Hips", "HumanoidRoot"), ("r_shoulder", "r_shoulder"),
                                            ("hanim:vl5", "vl5"), ("l-ankle", "l_ankle")])
def test_canonical_aliases(name: str, want: str) -> None:
    assert canonical_name(name) == want


def test_canonical_root_and_segments() -> None:
    assert canonical_name("hanim_HumanoidRoot") == "HumanoidRoot"
    assert canonical_name("humanoidroot") == "HumanoidRoot"
    assert canonical_name("l_hand", aliases=False) == "l_hand"
    assert canonical_name("l_hand") == "l_wrist"


def test_own_proto_names_and_interface_matching() -> None:
    h = humanoid_from_string(H + f"""
    PROTO HAnimHumanoid [ exposedField SFString name "" exposedField MFNode humanoidBody []
      exposedField SFString version "1.1" exposedField MFString info [] ] {{ Group {{}} }}
    PROTO Gelenk [ exposedField SFString name "" exposedField SFVec3f center 0 0 0
      exposedField MFNode children [] exposedField MFFloat llimit []
      exposedField MFFloat ulimit [] exposedField MFFloat stiffness [ 0 0 0 ] ] {{ Group {{}} }}
    PROTO Teil [ exposedField SFString name "" exposedField SFFloat mass 0
      exposedField MFNode children [] ] {{ Group {{}} }}
    PROTO HAnimSite [ exposedField SFString name "" exposedField SFVec3f translation 0 0 0
      exposedField MFNode children [] ] {{ Group {{}} }}
    DEF fig HAnimHumanoid {{ name "fig" version "1.1" info [ "a=b" ] humanoidBody [
      DEF hanim_HumanoidRoot Gelenk {{ name "HumanoidRoot" center 0 1 0 children [
        DEF hanim_l_hip Gelenk {{ name "L_Hip" center 0.1 0.9 0 llimit [ -2 -0.5 -0.5 ]
          ulimit [ 0.5 0.5 1 ] stiffness [ 0.2 0.4 0.6 ] children [
          Teil {{ name "l_thigh" mass 7.5 children [
            Transform {{ translation 0 0.5 0 rotation 0 0 1 1.5708 children [
              {TRI} HAnimSite {{ name "knee_mark" translation 0.1 0 0 }} ] }} ] }}
          DEF hanim_l_knee Gelenk {{ name "hanim_l_knee" center 0.1 0.5 0 }} ] }} ] }} ] }}
    """)
    assert h.name == "fig" and h.version == "1.1" and h.info == ["a=b"]
    assert [j.name for j in h.joints] == ["HumanoidRoot", "l_hip", "l_knee"]
    hip = h.joint("l_hip")
    assert hip.source_name == "L_Hip"
    assert h.joint("hanim_L_KNEE").parent is hip
    assert hip.llimit == [-2, -0.5, -0.5] and hip.ulimit == [0.5, 0.5, 1]
    assert hip.stiffness == [0.2, 0.4, 0.6]
    assert hip.freedom == pytest.approx([0.8, 0.6, 0.4])
    assert hip.limits(0) == (-2.0, 0.5)
    assert h.joint("l_knee").limits(1) == (-math.inf, math.inf)
    np.testing.assert_allclose(h.joint("l_knee").offset, [0, -0.4, 0])
    seg = h.segment("l_thigh")
    assert seg.mass == 7.5 and seg.joint is hip
    # the Transform (translate up 0.5, turn 90 degrees about Z) is applied to the geometry
    m = seg.meshes[0]
    np.testing.assert_allclose(m.positions.min(axis=0), [-0.1, 0.5, 0], atol=1e-5)
    np.testing.assert_allclose(m.positions.max(axis=0), [0, 0.6, 0.1], atol=1e-5)
    assert m.diffuse == (1.0, 0.0, 0.0) and m.shininess == 0.7 and m.transparency == 0.25
    # ... and to the site: (0.1, 0, 0) turned to (0, 0.1, 0), then moved up
    np.testing.assert_allclose(h.site_position("knee_mark"), [0, 0.6, 0], atol=1e-6)
    assert h.site("knee_mark").segment is seg and h.site("knee_mark").joint is hip
    assert h.triangle_count == 4


def test_joint_translation_and_nested_transforms_move_centres() -> None:
    h = humanoid_from_string(H + """
    Transform { translation 1 0 0 children [
      Joint { name "HumanoidRoot" translation 0 0 2 center 0 1 0 children [
        Joint { name "vl5" center 0 1.2 0 } ] } ] }""")
    np.testing.assert_allclose(h.joint("HumanoidRoot").center, [1, 1, 2])
    np.testing.assert_allclose(h.joint("vl5").center, [1, 1.2, 2])
    assert h.name == "humanoid"


def test_hanim_10_style_joints_list_only() -> None:
    h = humanoid_from_string(H + """
    DEF R Joint { name "HumanoidRoot" children [ DEF S Joint { name "sacroiliac" children [
      DEF LH Joint { name "l_hip" } ] } ] }
    Humanoid { name "old" version "1.0" joints [ USE S USE LH USE R ] }""")
    assert h.version == "1.0"
    assert [j.name for j in h.joints] == ["HumanoidRoot", "sacroiliac", "l_hip"]
    assert h.joint("l_hip").parent.name == "sacroiliac"
    assert h.root.name == "HumanoidRoot"


def test_iter_joints_parent_first() -> None:
    h = humanoid_from_string(H + """Joint { name "HumanoidRoot" children [
      Joint { name "a" children Joint { name "b" } } Joint { name "c" } ] }""")
    pairs = [(j.name, p.name if p else None) for j, p in h.iter_joints()]
    assert pairs == [("HumanoidRoot", None), ("a", "HumanoidRoot"), ("b", "a"),
                     ("c", "HumanoidRoot")]
    with pytest.raises(KeyError):
        h.joint("nope")
    # identity semantics: usable as dict keys
    index = {j: i for i, j in enumerate(h.joints)}
    assert index[h.joint("b")] == 2
    assert not h.has_joint("nope") and h.has_joint("A")


def test_primitives_are_drawn_and_other_geometry_warned() -> None:
    h = humanoid_from_string(H + """Joint { name "HumanoidRoot" children [
      Segment { name "s" children [ Shape { geometry Box { size 1 1 1 } }
        Shape { geometry Cylinder { radius 0.1 height 1 } }
        Shape { geometry Sphere { radius 0.1 } } Shape { geometry Cone { } }
        Shape { geometry Text { string "hi" } } ] } ] }""")
    assert len(h.segment("s").meshes) == 4
    assert h.segment("s").meshes[0].triangle_count == 12
    assert any("Text" in w for w in h.warnings)


def test_no_joints_is_an_error() -> None:
    with pytest.raises(HanimError, match="no H-Anim"):
        humanoid_from_string(H + "Group { children Shape { geometry Box {} } }", "e.wrl")


def test_humanoid_with_inline_bodies(tmp_path) -> None:
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "thigh.wrl").write_text(H + TRI)
    (tmp_path / "fig.wrl").write_text(H + """Humanoid { name "f" humanoidBody [
      Joint { name "HumanoidRoot" children [ Segment { name "pelvis" children [
        Inline { url "b/thigh.wrl" } ] } ] } ] }""")
    h = load_humanoid(tmp_path / "fig.wrl")
    assert h.segment("pelvis").triangle_count == 4
    assert h.path == tmp_path / "fig.wrl"


def test_robot_style_file_translations_def_names_and_routed_children(tmp_path) -> None:
    """Joints placed by translation and named only by DEF; geometry inside a PROTO whose
    body routes ``visual`` (not ``children``) to a Group; parts in Inline files in mm."""
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "leg.wrl").write_text(H + """WorldInfo { title "part" }
      Background { skyColor 0.1 0.2 0.2 }
      Transform { scale 0.001 0.001 0.001 children [ Shape { geometry IndexedFaceSet {
        solid FALSE coord Coordinate { point [ 0 0 0, 10 0 0, 0 10 0, 0 0 10 ] }
        coordIndex [ 0 2 1 -1 0 1 3 -1 0 3 2 -1 1 2 3 -1 ] } } ] }""")
    (tmp_path / "robot.wrl").write_text(H + """
    PROTO Joint [ exposedField SFVec3f center 0 0 0 exposedField MFNode children []
      exposedField MFFloat llimit [] exposedField MFFloat ulimit []
      exposedField SFString name "" exposedField SFVec3f translation 0 0 0
      exposedField SFString jointType "" exposedField SFVec3f jointAxis 0 0 1
      exposedField SFInt32 jointId -1 ]
    { Transform { center IS center children IS children translation IS translation } }
    PROTO Segment [ exposedField MFNode children [] exposedField SFFloat mass 0
      exposedField MFFloat momentsOfInertia [ 0 0 0 0 0 0 0 0 0 ] ]
    { Group { children IS children } }
    PROTO SegmentShape [ field MFNode visual [ ] field MFNode collision [ ] ]
    { Group { children IS visual } }
    PROTO Humanoid [ exposedField MFNode humanoidBody [ ] exposedField MFNode joints [ ]
      exposedField SFString name "" exposedField SFString version "1.1" ]
    { Transform { children IS humanoidBody } }
    DEF ROBOT Humanoid { humanoidBody [
      DEF WAIST Joint { jointType "free" translation 0 0 0.5 children [
        DEF WAIST_LINK Segment { mass 1 children [ Inline { url "parts/leg.wrl" } ] }
        DEF R_HIP_Y Joint { jointType "rotate" jointId 0 jointAxis 0 0 1
          translation 0 -0.02 0 ulimit [ 0.5 ] llimit [ -2.6 ] children [
          DEF R_KNEE_P Joint { jointType "rotate" jointAxis 0 -1 0 translation 0 0 -0.05
            children [ DEF R_KNEE_P_LINK Segment { children [ SegmentShape {
              visual [ Inline { url "parts/leg.wrl" } ]
              collision [ Shape { geometry Box { size 1 1 1 } } ] } ] } ] } ] } ] } ]
      joints [ USE WAIST, USE R_HIP_Y, USE R_KNEE_P, ] }""")
    h = load_humanoid(tmp_path / "robot.wrl")
    assert h.name == "ROBOT"
    assert [j.name for j in h.joints] == ["waist", "r_hip_y", "r_knee_p"]
    assert h.joint("R_KNEE_P").parent is h.joint("r_hip_y")
    np.testing.assert_allclose(h.joint("r_knee_p").center, [0, -0.02, 0.45])
    assert h.joint("r_hip_y").llimit == [-2.6] and h.joint("r_hip_y").limits(1)[0] == -math.inf
    knee = h.segment("r_knee_p_link")
    assert len(knee.meshes) == 1 and knee.triangle_count == 4  # visual only, no collision box
    np.testing.assert_allclose(knee.meshes[0].positions.max(axis=0), [0.01, -0.01, 0.46],
                               atol=1e-6)
    assert h.warnings == []


def test_geometry_and_site_straight_under_a_joint_switch_and_lod() -> None:
    h = humanoid_from_string(H + f"""Joint {{ name "HumanoidRoot" children [
      {TRI}
      Site {{ name "root_mark" translation 0 1 0 }}
      Switch {{ whichChoice 1 choice [ Shape {{ geometry Box {{}} }} Group {{ children [ {TRI} ] }} ] }}
      LOD {{ level [ Group {{ children [ {TRI} ] }} Shape {{ geometry Sphere {{}} }} ] }}
      Switch {{ choice [ Shape {{ geometry Box {{}} }} ] }}
    ] }}""")
    root = h.root
    seg = h.segment("HumanoidRoot_geometry".lower())
    assert seg.joint is root and seg in root.segments
    assert seg.triangle_count == 12  # the triangle set three times, no Box, no Sphere
    assert h.site("root_mark").joint is root and h.site("root_mark").segment is None
    assert root.sites == [h.site("root_mark")]


@pytest.mark.parametrize(("decl", "use", "fragment"), [
    ('field SFString center ""', 'Joint { center "up" }', "Joint.center must be 3 numbers"),
    ("field MFString llimit [ ]", 'Joint { llimit [ "a" ] }', "llimit must be a list of numbers"),
    ("field MFNode rotation [ ]", "Joint { rotation [ Group {} ] }", "rotation must be 4 numbers"),
    ("field MFNode name [ ]", "Joint { name [ Group {} ] }", "name must be a string"),
    ('field SFString mass ""',
     'Joint { children Segment { mass "heavy" } }', "Segment.mass must be a number"),
])
def test_oddly_typed_proto_fields_give_clear_errors(decl: str, use: str, fragment: str) -> None:
    text = H + f"""PROTO Joint [ field MFNode children [ ] {decl if "mass" not in decl else ""} ]
      {{ Group {{ }} }}
    PROTO Segment [ field MFNode children [ ] {decl if "mass" in decl else ""} ] {{ Group {{ }} }}
    {use}"""
    with pytest.raises(HanimError) as e:
        humanoid_from_string(text, "t.wrl")
    column = 22 if "mass" in decl else 5  # the Segment / the Joint
    assert fragment in e.value.message and e.value.where == f"line 5, column {column}"
