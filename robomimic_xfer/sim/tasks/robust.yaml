# The default task with domain randomisation (`--task robust`; the leaderboards' "PPO + DR" rows): each episode's
# copy gets its own floor friction, payload, motor strength, PD gains and pushes, the critic sees them, and the
# actor's proprioception is noisy, so the policy cannot rely on the nominal model. No action latency: trained under
# 0-20 ms of it, a policy tracked the nominal model about twice as badly, for no gain in the robustness sweep, where
# latency points hardly ever fail (docs/experiments_randomisation.md, "One factor at a time"). docs/train.md ("Domain
# randomisation") documents every key; `xfer eval --protocol robustness` measures what it buys.
extends: faithful
randomization:
  friction: [0.5, 1.25]          # sliding friction of every contact (the models' own: 1.0)
  payload_fraction: [0.0, 0.2]   # mass added to the base, as a fraction of the robot's
  com_offset_m: 0.01             # the base's centre of mass moved by up to 1 cm along each axis
  motor_strength: [0.85, 1.0]    # applied torques and torque limits times this
  pd_gains: [0.9, 1.1]           # kp and kd times this
  push_mps: [0.0, 0.3]           # each push changes the base's horizontal velocity by this much ...
  pushes:
    interval_s: [1.0, 3.0]       # ... every 1-3 s
  observation_noise:
    joint_pos_rad: 0.01          # std of the noise on the observed joint angles
    joint_vel_radps: 0.2         # ... joint velocities
    base_quat: 0.01              # ... base quaternion components
