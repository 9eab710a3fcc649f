# The robustness protocol (`xfer eval --protocol robustness`; docs/metrics.md, "Robustness"): the default protocol's
# nominal rollouts, then a sweep over each randomisation factor on its own, several seeds at each value.
seeds: [0, 1, 2]             # joint-noise draws: the nominal rollouts (per gain scale) and every sweep value
joint_noise_rad: 0.02        # rad, standard deviation of the perturbation of each starting joint angle
gain_scales: [1.0, 0.9, 1.1] # PD gains (kp and kd) times each, for the nominal rollouts
fall_height_fraction: 0.5    # fallen: base below half the robot's standing height...
fall_tilt_rad: 1.0           # ... or its up axis more than 1 rad (57 degrees) from vertical
threads: 2                   # MuJoCo threads (results do not depend on it)
sweep:                       # factor (robomimic_xfer/sim/randomization.py FACTORS) -> values, each swept alone
  friction: [0.4, 0.6, 0.8, 1.2]          # sliding friction of every contact (nominal 1.0)
  payload_fraction: [0.1, 0.2, 0.3]       # mass added to the base, of the robot's mass
  latency_ms: [10, 20, 40]                # PD targets applied this late
  motor_strength: [0.8, 0.9]              # torques and torque limits times this
  push_mps: [0.25, 0.5]                   # base pushed sideways or along by this, every 1-3 s
