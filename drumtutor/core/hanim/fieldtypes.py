"""Field types of the standard VRML97 nodes and of the H-Anim 1.1 nodes.

A field's syntax depends on its type, which depends on the node type, so the parser needs
this table.  Nodes declared by PROTO / EXTERNPROTO get their types from the interface; for a
field missing here the parser guesses from the shape of the value.
"""
from __future__ import annotations

# node: "field type, field type, ..."; eventIn / eventOut are not listed (never in files).
_TABLE = """
Anchor: children MFNode, description SFString, parameter MFString, url MFString,
  bboxCenter SFVec3f, bboxSize SFVec3f
Appearance: material SFNode, texture SFNode, textureTransform SFNode
AudioClip: description SFString, loop SFBool, pitch SFFloat, startTime SFTime,
  stopTime SFTime, url MFString
Background: groundAngle MFFloat, groundColor MFColor, backUrl MFString, bottomUrl MFString,
  frontUrl MFString, leftUrl MFString, rightUrl MFString, topUrl MFString, skyAngle MFFloat,
  skyColor MFColor
Billboard: axisOfRotation SFVec3f, children MFNode, bboxCenter SFVec3f, bboxSize SFVec3f
Box: size SFVec3f
Collision: children MFNode, collide SFBool, bboxCenter SFVec3f, bboxSize SFVec3f,
  proxy SFNode
Color: color MFColor
ColorInterpolator: key MFFloat, keyValue MFColor
Cone: bottomRadius SFFloat, height SFFloat, side SFBool, bottom SFBool
Coordinate: point MFVec3f
CoordinateInterpolator: key MFFloat, keyValue MFVec3f
Cylinder: bottom SFBool, height SFFloat, radius SFFloat, side SFBool, top SFBool
CylinderSensor: autoOffset SFBool, diskAngle SFFloat, enabled SFBool, maxAngle SFFloat,
  minAngle SFFloat, offset SFFloat
DirectionalLight: ambientIntensity SFFloat, color SFColor, direction SFVec3f,
  intensity SFFloat, on SFBool
ElevationGrid: color SFNode, normal SFNode, texCoord SFNode, height MFFloat, ccw SFBool,
  colorPerVertex SFBool, creaseAngle SFFloat, normalPerVertex SFBool, solid SFBool,
  xDimension SFInt32, xSpacing SFFloat, zDimension SFInt32, zSpacing SFFloat
Extrusion: beginCap SFBool, ccw SFBool, convex SFBool, creaseAngle SFFloat,
  crossSection MFVec2f, endCap SFBool, orientation MFRotation, scale MFVec2f, solid SFBool,
  spine MFVec3f
Fog: color SFColor, fogType SFString, visibilityRange SFFloat
FontStyle: family MFString, horizontal SFBool, justify MFString, language SFString,
  leftToRight SFBool, size SFFloat, spacing SFFloat, style SFString, topToBottom SFBool
Group: children MFNode, bboxCenter SFVec3f, bboxSize SFVec3f
ImageTexture: url MFString, repeatS SFBool, repeatT SFBool
IndexedFaceSet: color SFNode, coord SFNode, coordinate SFNode, normal SFNode,
  texCoord SFNode, ccw SFBool, colorIndex MFInt32, colorPerVertex SFBool, convex SFBool,
  coordIndex MFInt32, creaseAngle SFFloat, normalIndex MFInt32, normalPerVertex SFBool,
  solid SFBool, texCoordIndex MFInt32
IndexedLineSet: color SFNode, coord SFNode, colorIndex MFInt32, colorPerVertex SFBool,
  coordIndex MFInt32
Inline: url MFString, bboxCenter SFVec3f, bboxSize SFVec3f
LOD: level MFNode, center SFVec3f, range MFFloat
Material: ambientIntensity SFFloat, diffuseColor SFColor, emissiveColor SFColor,
  shininess SFFloat, specularColor SFColor, transparency SFFloat
MovieTexture: loop SFBool, speed SFFloat, startTime SFTime, stopTime SFTime, url MFString,
  repeatS SFBool, repeatT SFBool
NavigationInfo: avatarSize MFFloat, headlight SFBool, speed SFFloat, type MFString,
  visibilityLimit SFFloat
Normal: vector MFVec3f
NormalInterpolator: key MFFloat, keyValue MFVec3f
OrientationInterpolator: key MFFloat, keyValue MFRotation
PixelTexture: image SFImage, repeatS SFBool, repeatT SFBool
PlaneSensor: autoOffset SFBool, enabled SFBool, maxPosition SFVec2f, minPosition SFVec2f,
  offset SFVec3f
PointLight: ambientIntensity SFFloat, attenuation SFVec3f, color SFColor, intensity SFFloat,
  location SFVec3f, on SFBool, radius SFFloat
PointSet: color SFNode, coord SFNode
PositionInterpolator: key MFFloat, keyValue MFVec3f
ProximitySensor: center SFVec3f, size SFVec3f, enabled SFBool
ScalarInterpolator: key MFFloat, keyValue MFFloat
Script: url MFString, directOutput SFBool, mustEvaluate SFBool
Shape: appearance SFNode, geometry SFNode
Sound: direction SFVec3f, intensity SFFloat, location SFVec3f, maxBack SFFloat,
  maxFront SFFloat, minBack SFFloat, minFront SFFloat, priority SFFloat, source SFNode,
  spatialize SFBool
Sphere: radius SFFloat
SphereSensor: autoOffset SFBool, enabled SFBool, offset SFRotation
SpotLight: ambientIntensity SFFloat, attenuation SFVec3f, beamWidth SFFloat, color SFColor,
  cutOffAngle SFFloat, direction SFVec3f, intensity SFFloat, location SFVec3f, on SFBool,
  radius SFFloat
Switch: choice MFNode, whichChoice SFInt32
Text: string MFString, fontStyle SFNode, length MFFloat, maxExtent SFFloat
TextureCoordinate: point MFVec2f
TextureTransform: center SFVec2f, rotation SFFloat, scale SFVec2f, translation SFVec2f
TimeSensor: cycleInterval SFTime, enabled SFBool, loop SFBool, startTime SFTime,
  stopTime SFTime
TouchSensor: enabled SFBool
Transform: center SFVec3f, children MFNode, rotation SFRotation, scale SFVec3f,
  scaleOrientation SFRotation, translation SFVec3f, bboxCenter SFVec3f, bboxSize SFVec3f
Viewpoint: fieldOfView SFFloat, jump SFBool, orientation SFRotation, position SFVec3f,
  description SFString
VisibilitySensor: center SFVec3f, enabled SFBool, size SFVec3f
WorldInfo: info MFString, title SFString
Humanoid: bboxCenter SFVec3f, bboxSize SFVec3f, center SFVec3f, humanoidBody MFNode,
  info MFString, joints MFNode, name SFString, rotation SFRotation, scale SFVec3f,
  scaleOrientation SFRotation, segments MFNode, sites MFNode, translation SFVec3f,
  version SFString, viewpoints MFNode
Joint: center SFVec3f, children MFNode, llimit MFFloat, limitOrientation SFRotation,
  name SFString, rotation SFRotation, scale SFVec3f, scaleOrientation SFRotation,
  stiffness MFFloat, translation SFVec3f, ulimit MFFloat, displacers MFNode,
  bboxCenter SFVec3f, bboxSize SFVec3f
Segment: bboxCenter SFVec3f, bboxSize SFVec3f, centerOfMass SFVec3f, children MFNode,
  coord SFNode, displacers MFNode, mass SFFloat, momentsOfInertia MFFloat, name SFString
Site: center SFVec3f, children MFNode, name SFString, rotation SFRotation, scale SFVec3f,
  scaleOrientation SFRotation, translation SFVec3f, bboxCenter SFVec3f, bboxSize SFVec3f
Displacer: coordIndex MFInt32, displacements MFVec3f, name SFString
"""

# Standard VRML97 node types: parsed natively.  The H-Anim ones are accepted even without a
# PROTO declaration because some real files forget it.
FIELD_TYPES: dict[str, dict[str, str]] = {}


def _build() -> None:
    text = _TABLE.replace("\n  ", " ")
    for line in text.strip().splitlines():
        node, _, rest = line.partition(":")
        fields: dict[str, str] = {}
        for item in rest.split(","):
            item = item.strip()
            if item:
                name, ftype = item.split()
                fields[name] = ftype
        FIELD_TYPES[node.strip()] = fields


_build()

STANDARD_NODES = frozenset(FIELD_TYPES) - {"Humanoid", "Joint", "Segment", "Site", "Displacer"}
HANIM_NODES = frozenset({"Humanoid", "Joint", "Segment", "Site", "Displacer"})

# Number of floats in one value of each numeric type; 0 for the integer types.
ARITY = {
    "SFFloat": 1, "SFTime": 1, "SFVec2f": 2, "SFVec3f": 3, "SFColor": 3, "SFRotation": 4,
    "MFFloat": 1, "MFTime": 1, "MFVec2f": 2, "MFVec3f": 3, "MFColor": 3, "MFRotation": 4,
}
ALL_TYPES = frozenset({
    "SFBool", "SFColor", "SFFloat", "SFImage", "SFInt32", "SFNode", "SFRotation", "SFString",
    "SFTime", "SFVec2f", "SFVec3f", "MFColor", "MFFloat", "MFInt32", "MFNode", "MFRotation",
    "MFString", "MFTime", "MFVec2f", "MFVec3f",
})
