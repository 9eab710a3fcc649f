# The training recipe's ablation (docs/train.md, "The faithful recipe"): the shipped `faithful` task, the paper's
# task, and the faithful task with one lever put back as the paper had it, on the same motions and budget.
description: >
  Ablation of the training recipe on Go1 to Solo8 (the paper's DoF mask): the three SayTap motions of the bundled
  sample, open loop, the paper's task (`--task paper`), the default `faithful` task, and the faithful task with one
  of its changes undone per row. One training seed per cell on a fixed wall-clock budget.
dataset: sample
motions: [trot forward slowly, trot backward slowly, bound forward slowly]
robots: [solo8]
methods:
  - {name: open loop, retarget: mask, policy: open-loop}
  - {name: paper task, retarget: mask, policy: ppo, task: paper}
  - {name: faithful, retarget: mask, policy: ppo}
  - name: faithful, no tracking terminations
    retarget: mask
    policy: ppo
    overrides: {terminations.orientation_error_rad: 1.0, terminations.joint_rmse_rad: null}
  - name: faithful, no reference state init
    retarget: mask
    policy: ppo
    overrides: {reference_state_init: false}
  - name: faithful, RMS joint and per-foot contact kernels
    retarget: mask
    policy: ppo
    overrides: {rewards.joint_error: rms, rewards.sigmas.joints: 0.15, rewards.foot_contact_match: per_foot}
  - name: faithful, no reference frames observed
    retarget: mask
    policy: ppo
    overrides: {observation.reference_frames: 0}
  - name: faithful, paper's discount 0.99
    retarget: mask
    policy: ppo
    overrides: {ppo.gamma: 0.99}
seeds: [0]
budget:
  minutes: 2
