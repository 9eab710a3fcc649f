# A tighter joint kernel for the generalist (docs/experiments_ppo.md, "The joint kernel's width"). docs/leaderboards.md documents every key.
description: >
  Where go1_to_fleet's generalists (18 minutes, 96 copies; until 2026-12-25, when they took this board's
  sigma of 0.2) missed, they mostly tracked the joints worse than open loop
  (on the paces and the bound, against an open loop that falls or kneels while its joints follow the reference).
  The joint term is exp(-e^2 / 2 sigma^2) of the norm e of the twelve joint errors with Opt-Mimic's sigma of 0.3
  rad, nearly flat where a trained policy tracks (0.05 rad RMS on twelve joints is e = 0.17, a reward of 0.85).
  That generalist against the same with `rewards.sigmas.joints: 0.2`, on Go1 (the source robot), A1, Laikago
  (mask references) and ANYmal (IK references). One training seed.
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
robots: [go1, a1, laikago, anymal]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop, robots: [go1, a1, laikago]}
  - {name: open loop (ik), retarget: ik, policy: open-loop, robots: [anymal]}
  - {name: PPO generalist 18 min 96 copies (mask), retarget: mask, policy: ppo, train_on: suite,
     budget: {minutes: 18}, overrides: {ppo.envs: 96}, robots: [go1, a1, laikago]}
  - {name: PPO generalist 18 min 96 copies (ik), retarget: ik, policy: ppo, train_on: suite,
     budget: {minutes: 18}, overrides: {ppo.envs: 96}, robots: [anymal]}
  - {name: PPO generalist joint sigma 0.2 (mask), retarget: mask, policy: ppo, train_on: suite,
     budget: {minutes: 18}, overrides: {ppo.envs: 96, rewards.sigmas.joints: 0.2}, robots: [go1, a1, laikago]}
  - {name: PPO generalist joint sigma 0.2 (ik), retarget: ik, policy: ppo, train_on: suite,
     budget: {minutes: 18}, overrides: {ppo.envs: 96, rewards.sigmas.joints: 0.2}, robots: [anymal]}
budget:
  minutes: 6
