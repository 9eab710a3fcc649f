# What a generalist needs: copies per iteration and minutes (docs/experiments_ppo.md, "A generalist's budget").
# docs/leaderboards.md documents every key.
description: >
  What one policy over the eight motions of the bundled SayTap library needs to beat open loop: go1_to_fleet gave
  each generalist one specialist's budget (6 minutes, 32 copies; until 2026-12-25, when it took this board's 18
  minutes with 96), and there the Go1 generalist tracked joints worse than open loop on every motion while the
  policy over Go1, A1 and Go2 (18 minutes, 96 copies) tracked better. The default task's generalist (mask
  references) at 6 minutes with 32 copies (go1_to_fleet's then), at 6 minutes with 96
  copies (equal wall-clock, a bigger batch per update), and at 18 minutes with 96 copies (the fleet's budget for
  one robot); on Go1 also at 18 minutes with 32 copies, which tells the batch from the minutes. On Go1 (the source
  robot), A1 (a smaller Unitree), B1 (a large one) and Solo8 (8 DoF). With go1_to_fleet's joint kernel of sigma 0.2
  (its generalist row since 2026-12-25) at 18 minutes on those four and Laikago, and at 36 minutes with 96 copies
  on B1 and Laikago, the two robots go1_to_fleet's generalist left falling (B1's slow backward pace, Laikago's
  forward pace): is it minutes they lack? One training seed.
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
robots: [go1, a1, b1, solo8, laikago]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop}
  - {name: PPO generalist 18 min 96 copies (mask), retarget: mask, policy: ppo, train_on: suite,
     budget: {minutes: 18}, overrides: {ppo.envs: 96}}
  - {name: PPO generalist 18 min (mask), retarget: mask, policy: ppo, train_on: suite, robots: [go1],
     budget: {minutes: 18}}
  - {name: PPO generalist (mask), retarget: mask, policy: ppo, train_on: suite, robots: [go1, a1, b1, solo8]}
  - {name: PPO generalist 96 copies (mask), retarget: mask, policy: ppo, train_on: suite, overrides: {ppo.envs: 96},
     robots: [go1, a1, b1, solo8]}
  - {name: PPO generalist joint sigma 0.2 (mask), retarget: mask, policy: ppo, train_on: suite,
     budget: {minutes: 18}, overrides: {ppo.envs: 96, rewards.sigmas.joints: 0.2}}
  - {name: PPO generalist 36 min joint sigma 0.2 (mask), retarget: mask, policy: ppo, train_on: suite,
     budget: {minutes: 36}, overrides: {ppo.envs: 96, rewards.sigmas.joints: 0.2}, robots: [b1, laikago]}
budget:
  minutes: 6
