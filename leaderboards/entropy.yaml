# The exploration std's collapse: the faithful task without an entropy bonus (`ppo.entropy_coef` 0) against rsl-rl's
# default bonus, 0.01 (docs/experiments_ppo.md, "An entropy bonus"). docs/leaderboards.md documents every key.
description: >
  Whether the exploration noise should be kept up: the faithful task learns its action std with no entropy bonus,
  and in its generalist over the library the std falls from 0.25 to under 0.05 rad in 1500 iterations on Go1
  (leaderboards/desired_kl.md, where larger updates made it fall faster and tracked worse). The default task's
  generalist over the eight motions of the bundled SayTap library (mask references) without a bonus (the default)
  and with rsl-rl's default bonus (`ppo.entropy_coef: 0.01`), on Go1 (the source robot) and Solo8 (8 DoF, open loop
  far off). A fixed iteration budget (1500 iterations, 1.15M policy steps), two training seeds.
dataset: sample
motions:
  - trot forward slowly
  - trot backward slowly
  - bound forward slowly
  - move forward slowly in pacing gait
  - move backward slowly in pacing gait
  - move backward fast in pacing gait
  - trot in place
  - raise your front right leg
robots: [go1, solo8]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop}
  - {name: PPO generalist (mask), retarget: mask, policy: ppo, train_on: suite}
  - {name: "PPO generalist, entropy bonus 0.01 (mask)", retarget: mask, policy: ppo, train_on: suite,
     overrides: {ppo.entropy_coef: 0.01}}
seeds: [0, 1]
budget:
  iterations: 1500
  minutes: 15
