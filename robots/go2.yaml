# Unitree Go2, 12 DoF. Keys: docs/robots.md.
name: go2
description: Unitree Go2, 12 DoF
urdf: go2                       # example-robot-data robot name
base_link: base
standing:                        # example-robot-data go2 SRDF "standing" is (0.068, 0.785, -1.44); rounded here to a symmetric (0, 0.8, -1.5)
  joints:
    FL_hip_joint: 0.0
    FL_thigh_joint: 0.8
    FL_calf_joint: -1.5
    FR_hip_joint: 0.0
    FR_thigh_joint: 0.8
    FR_calf_joint: -1.5
    RL_hip_joint: 0.0
    RL_thigh_joint: 0.8
    RL_calf_joint: -1.5
    RR_hip_joint: 0.0
    RR_thigh_joint: 0.8
    RR_calf_joint: -1.5
pd:
  kp: 100.0
  kd: 2.0
  source: >-
    Same as go1 (same family, 16 kg).
    docs/robots.md, Sources: Go1 open-loop replay of the SayTap data with kp 100 / kd 2 (implicitfast, 1 kHz)
    matched the recorded forward speed (0.31 vs 0.28 m/s); SayTap's own kp 20 / kd 0.5 let the robot sag.
# torque limits: the URDF's effort limits
