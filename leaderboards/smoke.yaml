# A few minutes on two cores: the whole bench path on one motion. docs/leaderboards.md documents every key.
description: >
  Smoke suite: Go1 "trot forward slowly" (bundled SayTap sample) on Solo8, the open-loop baselines of both
  retargeting methods against short PPO runs. It checks that the bench runs end to end; its training budget is far
  too small for the numbers to mean much.
dataset: sample
motions: [trot forward slowly]
robots: [solo8]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop}
  - {name: open loop (ik), retarget: ik, policy: open-loop}
  - {name: PPO (mask), retarget: mask, policy: ppo}
  - {name: PPO + PCA (mask), retarget: mask, policy: ppo, pca: true}
seeds: [0]
budget:
  iterations: 200
  minutes: 3
