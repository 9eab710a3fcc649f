# Dataset card: motion_imitation's retargeted dog motion-capture clips on Laikago. Keys: docs/datasets.md.
# Data: CC BY-NC 4.0 (AI4Animation mocap): read from ../shared/data, never copy into this repository.
name: motion_imitation_laikago
title: motion_imitation Laikago clips (retargeted AI4Animation dog motion capture)
id_prefix: mimic
robot: laikago
licence: CC-BY-NC-4.0
attribution: >-
  Peng, Coumans, Zhang, Lee, Tan, Levine, "Learning Agile Robotic Locomotion Skills by Imitating Animals" (RSS 2020),
  google-research/motion_imitation (code Apache-2.0); motion capture from AI4Animation (Zhang et al. 2018), CC BY-NC 4.0.
homepage: https://github.com/google-research/motion_imitation
formats: [deepmimic]
frame_width: 19
frame:
  base_pos: [0, 3]
  base_quat: [3, 7]
  joint_pos: [7, 19]
quaternion_order: xyzw
# The clips' base frame is motion_imitation's rotated Laikago base; removing this rotation gives x forward, z up.
base_quat_offset: [0.5, 0.5, 0.5, 0.5]
# Data order FR, FL, RR, RL x (hip, upper, lower), in motion_imitation's URDF convention:
# Unitree-convention angle = direction * (value + offset), directions [-1,1,1, 1,1,1, -1,1,1, 1,1,1],
# offsets (0, +0.6, -0.66) undo motion_imitation's (0, -0.6, 0.66).
joints:
  - {name: FR_hip_joint, canonical: FR_HAA, direction: -1}
  - {name: FR_thigh_joint, canonical: FR_HFE, offset: 0.6}
  - {name: FR_calf_joint, canonical: FR_KFE, offset: -0.66}
  - {name: FL_hip_joint, canonical: FL_HAA}
  - {name: FL_thigh_joint, canonical: FL_HFE, offset: 0.6}
  - {name: FL_calf_joint, canonical: FL_KFE, offset: -0.66}
  - {name: RR_hip_joint, canonical: HR_HAA, direction: -1}
  - {name: RR_thigh_joint, canonical: HR_HFE, offset: 0.6}
  - {name: RR_calf_joint, canonical: HR_KFE, offset: -0.66}
  - {name: RL_hip_joint, canonical: HL_HAA}
  - {name: RL_thigh_joint, canonical: HL_HFE, offset: 0.6}
  - {name: RL_calf_joint, canonical: HL_KFE, offset: -0.66}
