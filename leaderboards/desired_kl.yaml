# The adaptive learning rate's trust region: the faithful task's KL target (`ppo.desired_kl` 0.01) against 0.03 and
# 0.1 (docs/experiments_ppo.md, "The adaptive learning rate's KL target"). docs/leaderboards.md documents every key.
description: >
  How far each PPO update may move the policy: rsl-rl's adaptive schedule lowers the learning rate 1.5 times after
  every mini-batch whose KL divergence from the iteration's starting policy passes twice `ppo.desired_kl`, and
  raises it when it is under half of it. With the faithful task's exploration noise (std 0.25 on 12 joints) a KL
  of 0.01 is a small step, and its generalist over the library spends every iteration back at rsl-rl's floor
  learning rate (1e-5). The default task's generalist over the eight motions of the bundled SayTap library (mask
  references) with the KL target at 0.01 (the default), 0.03 and 0.1, on Go1 (the source robot) and Solo8 (8 DoF,
  open loop far off). A fixed iteration budget (1500 iterations, 1.15M policy steps), two training seeds.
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
  - {name: "PPO generalist, KL target 0.03 (mask)", retarget: mask, policy: ppo, train_on: suite,
     overrides: {ppo.desired_kl: 0.03}}
  - {name: "PPO generalist, KL target 0.1 (mask)", retarget: mask, policy: ppo, train_on: suite,
     overrides: {ppo.desired_kl: 0.1}}
seeds: [0, 1]
budget:
  iterations: 1500
  minutes: 15
