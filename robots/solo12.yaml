# Solo12 (Open Dynamic Robot Initiative), 12 DoF. Keys: docs/robots.md.
name: solo12
description: Solo12, 12 DoF, about 2.5 kg in the URDF
urdf: solo12
base_link: base_link
standing:                        # as solo8, with HAA 0 (example-robot-data's SRDF "standing" splays HAA 0.1)
  base_height: 0.24              # docs/robots.md, Sources (about 0.24 m)
  joints:
    FL_HAA: 0.0
    FL_HFE: 0.8
    FL_KFE: -1.6
    FR_HAA: 0.0
    FR_HFE: 0.8
    FR_KFE: -1.6
    HL_HAA: 0.0
    HL_HFE: -0.8
    HL_KFE: 1.6
    HR_HAA: 0.0
    HR_HFE: -0.8
    HR_KFE: 1.6
pd:
  kp: 3.0
  kd: 0.3
  source: the paper, section IV-B ("common values for Solo8"), as in Opt-Mimic
torque_limits:
  default: 2.7
  source: "Solo8's, same motors: Opt-Mimic's simulation limit (docs/robots.md, Sources; hardware about 3.4 Nm); the URDF says 1000"
joint_limits:                    # the URDF's +-10 rad are placeholders
  source: >-
    Not measured hardware stops: HFE and KFE one half-turn either way (Solo's legs can swing through, but more
    than a turn is never meaningful), HAA +-1.2 rad (about 70 degrees) of abduction.
  joints:
    FL_HAA: [-1.2, 1.2]
    FL_HFE: [-3.1416, 3.1416]
    FL_KFE: [-3.1416, 3.1416]
    FR_HAA: [-1.2, 1.2]
    FR_HFE: [-3.1416, 3.1416]
    FR_KFE: [-3.1416, 3.1416]
    HL_HAA: [-1.2, 1.2]
    HL_HFE: [-3.1416, 3.1416]
    HL_KFE: [-3.1416, 3.1416]
    HR_HAA: [-1.2, 1.2]
    HR_HFE: [-3.1416, 3.1416]
    HR_KFE: [-3.1416, 3.1416]
