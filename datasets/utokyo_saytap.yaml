# Dataset card: the quadruped episodes of Open X-Embodiment (SayTap, Unitree Go1). Keys: docs/datasets.md.
name: utokyo_saytap
title: SayTap (Open X-Embodiment), Unitree Go1 locomotion from language commands
id_prefix: saytap
robot: go1
licence: CC-BY-4.0
attribution: >-
  Tang, Yu, Tan, Zen, Faust, Harada, "SayTap: Language to Quadrupedal Locomotion", arXiv 2306.07580 (2023),
  CC-BY-4.0; distributed in Open X-Embodiment as utokyo_saytap_converted_externally_to_rlds.
homepage: https://saytap.github.io
formats: [rlds, saytap-csv, lerobot]
location: gs://gresearch/robotics/utokyo_saytap_converted_externally_to_rlds/0.1.0
fps: 50
rlds:
  dataset_name: utokyo_saytap_converted_externally_to_rlds
  frame_vector: steps/observation/state
  label: steps/language_instruction
  source_file: episode_metadata/file_path
lerobot:
  features: [observation.state]  # lerobot/utokyo_saytap on the Hugging Face Hub: the same 30 values
frame_width: 30
frame:
  base_lin_vel: [0, 3]
  base_ang_vel: [3, 6]
  joint_pos: [6, 18]
  joint_vel: [18, 30]
# Data order FL, FR, RL, RR x (hip, thigh, calf). Positions are offsets from the default pose (0, 0.8, -1.7).
joints:
  - {name: FL_hip_joint, canonical: FL_HAA}
  - {name: FL_thigh_joint, canonical: FL_HFE, offset: 0.8}
  - {name: FL_calf_joint, canonical: FL_KFE, offset: -1.7}
  - {name: FR_hip_joint, canonical: FR_HAA}
  - {name: FR_thigh_joint, canonical: FR_HFE, offset: 0.8}
  - {name: FR_calf_joint, canonical: FR_KFE, offset: -1.7}
  - {name: RL_hip_joint, canonical: HL_HAA}
  - {name: RL_thigh_joint, canonical: HL_HFE, offset: 0.8}
  - {name: RL_calf_joint, canonical: HL_KFE, offset: -1.7}
  - {name: RR_hip_joint, canonical: HR_HAA}
  - {name: RR_thigh_joint, canonical: HR_HFE, offset: 0.8}
  - {name: RR_calf_joint, canonical: HR_KFE, offset: -1.7}
