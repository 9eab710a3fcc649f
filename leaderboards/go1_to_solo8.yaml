# The paper's transfer: Go1 gaits on the 8-DoF Solo8. docs/leaderboards.md documents every key.
description: >
  Go1 to Solo8, the paper's experiment (section IV): the SayTap trot forward, trot backward and bound forward
  episodes of the bundled sample (the sample has no bound backward) on Solo8, retargeted by the paper's DoF mask
  and by our foot-trajectory IK, played open loop and tracked by residual PPO policies: the default `faithful`
  task (with and without the PCA motion reward) and, for comparison, the paper's own task (`--task paper`); then
  one generalist policy over all three motions, and leave-one-out policies trained on two motions and evaluated on
  the third, each on the budget of one specialist and again on the budget of all the specialists of the motions it
  trains on (three and two); and the default task with domain randomisation (`--task robust`).
  Every cell is also scored under the robustness protocol's sweep (friction, payload, latency, motor strength,
  pushes) and played in PyBullet (sim-to-sim). One training seed per cell on a fixed wall-clock budget, so the
  numbers are for these 2-core machines and a short budget, not the paper's 80M steps.
dataset: sample
motions: [trot forward slowly, trot backward slowly, bound forward slowly]
robots: [solo8]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop}
  - {name: open loop (ik), retarget: ik, policy: open-loop}
  - {name: PPO (mask), retarget: mask, policy: ppo}
  - {name: PPO + PCA (mask), retarget: mask, policy: ppo, pca: true}
  - {name: PPO (ik), retarget: ik, policy: ppo}
  - {name: PPO paper task (mask), retarget: mask, policy: ppo, task: paper}
  - {name: PPO generalist (mask), retarget: mask, policy: ppo, train_on: suite}
  - {name: PPO leave-one-out (mask), retarget: mask, policy: ppo, train_on: others}
  - {name: "PPO generalist (mask), 3x budget", retarget: mask, policy: ppo, train_on: suite, budget_per: motion}
  - {name: "PPO leave-one-out (mask), 2x budget", retarget: mask, policy: ppo, train_on: others, budget_per: motion}
  - {name: PPO + DR (mask), retarget: mask, policy: ppo, task: robust}
seeds: [0]
budget:
  minutes: 6
protocol: robustness   # the default protocol's rollouts (3 seeds) plus the robustness sweep (docs/metrics.md)
engines: [pybullet]    # every cell also played in PyBullet
