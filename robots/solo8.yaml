# Solo8 (Open Dynamic Robot Initiative), 8 DoF: no hip abduction. The paper's target robot. Keys: docs/robots.md.
name: solo8
description: Solo8, 8 DoF (HFE and KFE only), about 2.2 kg in the URDF
urdf: solo8
base_link: base_link
standing:                        # docs/robots.md, Sources: front HFE 0.8 / KFE -1.6, hind HFE -0.8 / KFE 1.6 (example-robot-data's SRDF "standing" too)
  base_height: 0.24              # docs/robots.md, Sources (about 0.24 m)
  joints:
    FL_HFE: 0.8
    FL_KFE: -1.6
    FR_HFE: 0.8
    FR_KFE: -1.6
    HL_HFE: -0.8
    HL_KFE: 1.6
    HR_HFE: -0.8
    HR_KFE: 1.6
pd:
  kp: 3.0
  kd: 0.3
  source: the paper, section IV-B ("common values for Solo8"), as in Opt-Mimic
torque_limits:
  default: 2.7
  source: Opt-Mimic's Solo8 simulation limit (docs/robots.md, Sources; hardware about 3.4 Nm); the URDF says 1000
joint_limits:                    # the URDF's +-10 rad are placeholders
  source: >-
    Not measured hardware stops: HFE and KFE one half-turn either way (Solo's legs can swing through, but more
    than a turn is never meaningful).
  joints:
    FL_HFE: [-3.1416, 3.1416]
    FL_KFE: [-3.1416, 3.1416]
    FR_HFE: [-3.1416, 3.1416]
    FR_KFE: [-3.1416, 3.1416]
    HL_HFE: [-3.1416, 3.1416]
    HL_KFE: [-3.1416, 3.1416]
    HR_HFE: [-3.1416, 3.1416]
    HR_KFE: [-3.1416, 3.1416]
