# Unitree Go1, 12 DoF, the SayTap data source robot. Keys: docs/robots.md.
name: go1
description: Unitree Go1, 12 DoF, the SayTap data source robot
urdf: go1                       # example-robot-data robot name
base_link: base
standing:                        # SayTap default pose (hip 0, thigh 0.8, calf -1.7 rad), the origin of the data offsets
  joints:
    FL_hip_joint: 0.0
    FL_thigh_joint: 0.8
    FL_calf_joint: -1.7
    FR_hip_joint: 0.0
    FR_thigh_joint: 0.8
    FR_calf_joint: -1.7
    RL_hip_joint: 0.0
    RL_thigh_joint: 0.8
    RL_calf_joint: -1.7
    RR_hip_joint: 0.0
    RR_thigh_joint: 0.8
    RR_calf_joint: -1.7
pd:
  kp: 100.0
  kd: 2.0
  source: >-
    docs/robots.md, Sources: Go1 open-loop replay of the SayTap data with kp 100 / kd 2 (implicitfast, 1 kHz)
    matched the recorded forward speed (0.31 vs 0.28 m/s); SayTap's own kp 20 / kd 0.5 let the robot sag.
# torque limits: the URDF's effort limits
