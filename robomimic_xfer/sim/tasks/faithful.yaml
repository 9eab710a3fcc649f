# The default task: the paper's residual PPO with the changes measured in docs/train.md ("The faithful recipe")
# so that a policy follows its reference better than the open-loop playback. `--task paper` is the paper's own.
# docs/train.md documents every key.
control:
  action_scale: 0.5          # rad; docs/experiments.md, "Earlier measurements": 0.5 tracked joints best
  velocity_scale: 0.0        # rad/s; angles only, as Opt-Mimic
  hold_s: 2.0                # s standing in the reference's first pose before an episode
observation:
  reference_frames: 2        # the actor sees the joint targets and contacts of this frame and the next
rewards:
  weights:
    orientation: 0.2
    joints: 0.3
    foot_contact: 0.3
    action_difference: 0.1
    max_torque: 0.1
  sigmas:                    # Opt-Mimic's
    orientation: 0.14
    joints: 0.3
    action_difference: 0.35
  torque_sigma_per_limit: 1.111
  joint_error: norm          # the paper's kernels: they tracked better than rms (sigma 0.15) and per_foot (docs/train.md)
  foot_contact_match: all
terminations:
  nonfoot_contact: true      # what removes the knee contacts (docs/experiments.md, "Earlier measurements")
  orientation_error_rad: 0.35  # Opt-Mimic's 2.5 sigma: tracking failures end the episode
  joint_rmse_rad: 0.25
reference_state_init: true   # episodes start at random frames, feet on the floor
motion_sampling:             # with several motions (`xfer train --motions`): which one each episode plays
  kind: tracking_error       # weighted by each motion's running joint RMSE, so the worst tracked get the most practice
  uniform_share: 0.3         # ... but this share of the draws stays uniform, so no motion is forgotten
  smoothing: 0.01            # weight of each policy step in a motion's running joint RMSE
pca:
  enabled: false             # --pca turns it on
  window: 16
  components: 16
  sigma: 2.0
  weight: 0.2
randomization: {}           # none: the nominal model (the `robust` task randomises; docs/train.md)
ppo:
  envs: 32
  steps_per_env: 24
  iterations: 100
  hidden_dims: [128, 128]
  activation: elu
  init_std: 0.25             # smaller exploration: corrections of about 0.12 rad at the start
  obs_normalization: true
  learning_rate: 0.001
  epochs: 5
  mini_batches: 4
  gamma: 0.95               # a shorter horizon: surviving is worth less against tracking each step (docs/train.md)
  lam: 0.95
  clip: 0.2
  entropy_coef: 0.0
  desired_kl: 0.01
  save_interval: 50
threads: 2
