# The paper's task (`--task paper`): its reward weights with Opt-Mimic's sigmas, the paper's observation, episodes
# ended on non-foot contact (and a 1 rad orientation error), no reference state initialisation. docs/train.md
# documents every key.
control:
  action_scale: 0.5          # rad; docs/experiments.md, "Earlier measurements": 0.5 tracked joints best
  velocity_scale: 0.0        # rad/s; Opt-Mimic corrects angles only; > 0 also corrects velocities (eq. 1)
  hold_s: 2.0                # s standing in the reference's first pose before an episode
observation:
  reference_frames: 0        # eq. 3: no upcoming reference frames, the phase only
rewards:
  weights:                   # the paper, section IV-B
    orientation: 0.2
    joints: 0.2
    foot_contact: 0.3
    action_difference: 0.2
    max_torque: 0.1
  sigmas:                    # Opt-Mimic's (docs/train.md, the task table)
    orientation: 0.14
    joints: 0.3
    action_difference: 0.35
  torque_sigma_per_limit: 1.111   # Opt-Mimic's 3.0 Nm for Solo8's 2.7 Nm limit
  joint_error: norm          # the norm over all joints (eq. 5)
  foot_contact_match: all    # 1 when all four feet match
terminations:
  nonfoot_contact: true      # as Opt-Mimic; docs/experiments.md, "Earlier measurements": this is what removes the knee contacts
  orientation_error_rad: 1.0
  joint_rmse_rad: null
reference_state_init: false  # the paper turned it off
motion_sampling:             # the paper trains one motion per policy; with several (`xfer train --motions`), drawn
  kind: uniform              # every motion equally often
pca:
  enabled: false             # --pca turns it on
  window: 16
  components: 16
  sigma: 2.0
  weight: 0.2
randomization: {}           # none: the paper trained on the nominal model
ppo:
  envs: 32                   # docs/experiments.md, "Earlier measurements": 32 copies did as well as 64 for the same wall time
  steps_per_env: 24
  iterations: 100
  hidden_dims: [128, 128]
  activation: elu
  init_std: 0.4
  obs_normalization: true    # running mean/std normalisation of actor and critic inputs (measured: better tracking)
  learning_rate: 0.001
  epochs: 5
  mini_batches: 4
  gamma: 0.99
  lam: 0.95
  clip: 0.2
  entropy_coef: 0.0
  desired_kl: 0.01
  save_interval: 50
threads: 2
