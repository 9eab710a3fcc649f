# The evaluation protocol (docs/metrics.md documents every key). Copy it and pass --protocol to change anything.
seeds: [0, 1]                # joint-noise draws: one rollout per seed and gain scale, 6 in all
joint_noise_rad: 0.02        # rad, standard deviation of the perturbation of each starting joint angle
gain_scales: [1.0, 0.9, 1.1] # PD gains (kp and kd) times each: the policy must not rely on exact gains
fall_height_fraction: 0.5    # fallen: base below half the robot's standing height...
fall_tilt_rad: 1.0           # ... or its up axis more than 1 rad (57 degrees) from vertical
threads: 2                   # MuJoCo threads (results do not depend on it)
