# Dataset card: AMP for hardware's retargeted dog motion-capture clips on Unitree A1, the mocap_motions_a1 folder
# (FrameDuration 0.01677 s; the older mocap_motions folder is the amp_for_hardware card). Keys: docs/datasets.md.
# Data: CC BY-NC 4.0 (AI4Animation mocap): read from ../shared/data, never copy into this repository.
name: amp_for_hardware_a1
title: AMP for hardware, Unitree A1 clips (retargeted AI4Animation dog motion capture)
id_prefix: amp
robot: a1
licence: CC-BY-NC-4.0
attribution: >-
  Escontrela, Peng, Yu, Zhang, Iscen, Goldberg, Abbeel, "Adversarial Motion Priors Make Good Substitutes for Complex
  Reward Functions" (IROS 2022), Alescontrela/AMP_for_hardware (code BSD-3); motion capture from AI4Animation, CC BY-NC 4.0.
homepage: https://github.com/Alescontrela/AMP_for_hardware
formats: [deepmimic]
frame_width: 61
frame:
  base_pos: [0, 3]
  base_quat: [3, 7]
  joint_pos: [7, 19]
  base_lin_vel: [31, 34]
  base_ang_vel: [34, 37]
  joint_vel: [37, 49]
quaternion_order: xyzw
# Data order FR, FL, RR, RL x (hip, thigh, calf): PyBullet's, which AMP for hardware's own loader reorders on load
# (rsl_rl/datasets/motion_loader.py, reorder_from_pybullet_to_isaac); absolute Unitree-convention angles, joint
# velocities in the same order. Toe positions and velocities are not stored.
joints:
  - {name: FR_hip_joint, canonical: FR_HAA}
  - {name: FR_thigh_joint, canonical: FR_HFE}
  - {name: FR_calf_joint, canonical: FR_KFE}
  - {name: FL_hip_joint, canonical: FL_HAA}
  - {name: FL_thigh_joint, canonical: FL_HFE}
  - {name: FL_calf_joint, canonical: FL_KFE}
  - {name: RR_hip_joint, canonical: HR_HAA}
  - {name: RR_thigh_joint, canonical: HR_HFE}
  - {name: RR_calf_joint, canonical: HR_KFE}
  - {name: RL_hip_joint, canonical: HL_HAA}
  - {name: RL_thigh_joint, canonical: HL_HFE}
  - {name: RL_calf_joint, canonical: HL_KFE}
