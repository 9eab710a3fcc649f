# ANYbotics ANYmal B, 12 DoF. Keys: docs/robots.md.
name: anymal
description: ANYbotics ANYmal B, 12 DoF
urdf: anymal
base_link: base
standing:                        # docs/robots.md, Sources: HAA 0, front HFE 0.4 / KFE -0.8, hind HFE -0.4 / KFE 0.8
  joints:
    LF_HAA: 0.0
    LF_HFE: 0.4
    LF_KFE: -0.8
    RF_HAA: 0.0
    RF_HFE: 0.4
    RF_KFE: -0.8
    LH_HAA: 0.0
    LH_HFE: -0.4
    LH_KFE: 0.8
    RH_HAA: 0.0
    RH_HFE: -0.4
    RH_KFE: 0.8
pd:
  kp: 200.0
  kd: 20.0
  source: the paper, section IV-C (ANYmal and ANYmal C)
# torque limits: the URDF's effort limits (80 Nm)
