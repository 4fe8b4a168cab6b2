"""The project's own default drummer: an H-Anim 1.1 humanoid, 1.75 m, holding two sticks.

Files: ``drummer.wrl`` (skeleton, sites, PROTO declarations) and one Inline body file per
segment in ``segments/``, all written by ``scripts/make_drummer.py`` (code in
``drumtutor.core.hanim.drummer.generate``); do not edit them by hand.

Zero pose (H-Anim): standing, facing +Z, Y up, +X to the figure's LEFT, origin on the floor
between the feet, arms hanging at the sides, palms facing the thighs; each fist holds a
0.41 m stick in a matched grip, pointing forward (+Z), 20 degrees down and 10 degrees
inward.

Joint axes and signs (used by ``llimit`` / ``ulimit``; ``limitOrientation`` is the identity
for every joint, so the limit axes are the humanoid's X, Y, Z in the zero pose; rotations
follow the right-hand rule).  For the LEFT side:

=================  ====================================  ==================================
joint              axis: motion (sign)                   range in degrees (lower, upper)
=================  ====================================  ==================================
vl5/vt6/vt1        X: flexion (+) / extension (-)        80 / 25 in total (45/35/20 %)
                   Y: axial rotation to the left (+)     45 each way in total
                   Z: lateral bend to the right (+)      35 each way in total
vc4, skullbase     X: flexion, chin down (+)             45 / 45 in total (60/40 %)
                   Y: turn to the left (+)               60 each way in total
                   Z: tilt to the right (+)              45 each way in total
sacroiliac         X: forward pelvic tilt (+)            small: -10 .. 10
l_sternoclavic.    Y: retraction (+) / protraction (-)   -25 .. 25
                   Z: elevation (+) / depression (-)     -10 .. 40
l_shoulder         X: flexion, arm forward (-)           -180 .. 60 (extension +)
                   Y: external rotation (+)              -70 .. 90 (internal -)
                   Z: abduction (+) / adduction (-)      -45 .. 180
l_elbow            X: flexion, forearm forward (-)       -145 .. 0 ; Y, Z locked
l_wrist            X: ulnar (+) / radial (-) deviation   -20 .. 30
                   Y: supination (+) / pronation (-)     -80 .. 85 (forearm twist lives here)
                   Z: extension (+) / flexion (-)        -80 .. 70
l_hip              X: flexion, thigh forward (-)         -120 .. 30
                   Y: external rotation (+)              -45 .. 45
                   Z: abduction (+) / adduction (-)      -30 .. 45
l_knee             X: flexion, shank backward (+)        0 .. 135 ; Y, Z locked
l_ankle            X: plantarflexion (+) / dorsiflex (-) -20 .. 50 ; Y locked
                   Z: eversion (+) / inversion (-)       -35 .. 15
=================  ====================================  ==================================

The RIGHT side mirrors the left through the YZ plane: X ranges are the same, Y and Z
ranges are negated and swapped (e.g. r_shoulder Z: -180 .. 45, abduction negative).

Ranges: normal active ranges of motion of adults after the AAOS values (Greene & Heckman,
"The Clinical Measurement of Joint Motion", AAOS 1994), cross-checked with the Merck
Manual table "Normal values for range of motion of joints", rounded.  Stiffness (H-Anim
meaning: 0 = free .. 1 = rigid; ``Joint.freedom`` is 1 - stiffness) is our own choice
following the thesis' hints (shoulder freest about X, least about Y; the spine nearly
rigid; the hinge joints free about their one axis), not measured data.
"""
from __future__ import annotations

from pathlib import Path

from drumtutor.core.hanim.model import Humanoid

DRUMMER_DIR = Path(__file__).resolve().parent
DRUMMER_PATH = DRUMMER_DIR / "drummer.wrl"

HEIGHT = 1.75
STICK_LENGTH = 0.41

# Joint names the motion code uses (H-Anim 1.1 spelling).
ROOT = "HumanoidRoot"
PELVIS = "sacroiliac"
LOWER_SPINE = "vl5"
MID_SPINE = "vt6"
UPPER_SPINE = "vt1"
NECK = "vc4"
HEAD = "skullbase"
L_CLAVICLE, R_CLAVICLE = "l_sternoclavicular", "r_sternoclavicular"
L_SHOULDER, R_SHOULDER = "l_shoulder", "r_shoulder"
L_ELBOW, R_ELBOW = "l_elbow", "r_elbow"
L_WRIST, R_WRIST = "l_wrist", "r_wrist"
L_HIP, R_HIP = "l_hip", "r_hip"
L_KNEE, R_KNEE = "l_knee", "r_knee"
L_ANKLE, R_ANKLE = "l_ankle", "r_ankle"

# Sites.
L_STICK_TIP, R_STICK_TIP = "l_stick_tip", "r_stick_tip"
L_STICK_BUTT, R_STICK_BUTT = "l_stick_butt", "r_stick_butt"
L_TOE_TIP, R_TOE_TIP = "l_toe_tip", "r_toe_tip"
L_HEEL, R_HEEL = "l_heel", "r_heel"
HEAD_TOP = "skull_tip"

JOINTS = (ROOT, PELVIS, LOWER_SPINE, MID_SPINE, UPPER_SPINE, NECK, HEAD,
          L_CLAVICLE, L_SHOULDER, L_ELBOW, L_WRIST, R_CLAVICLE, R_SHOULDER, R_ELBOW, R_WRIST,
          L_HIP, L_KNEE, L_ANKLE, R_HIP, R_KNEE, R_ANKLE)
SITES = (L_STICK_TIP, L_STICK_BUTT, R_STICK_TIP, R_STICK_BUTT, L_TOE_TIP, L_HEEL,
         R_TOE_TIP, R_HEEL, HEAD_TOP)
# Chains used by the IK (base joint, effector site).
ARM_CHAINS = {"left": (L_SHOULDER, L_STICK_TIP), "right": (R_SHOULDER, R_STICK_TIP)}
LEG_CHAINS = {"left": (L_HIP, L_TOE_TIP), "right": (R_HIP, R_TOE_TIP)}


def load_default_drummer(smooth: bool = False) -> Humanoid:
    """A fresh Humanoid of the default drummer (read from the committed files)."""
    from drumtutor.core.hanim.loader import load_humanoid

    return load_humanoid(DRUMMER_PATH, smooth=smooth)
