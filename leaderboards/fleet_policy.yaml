# One policy for every robot: a policy over Go1, A1 and Go2, zero-shot on each from the other two, fine-tuned, and
# the specialists and generalists to judge them by (docs/train.md, "One policy, many robots"). docs/leaderboards.md
# documents every key.
description: >
  One policy for every robot, on the eight motions of the bundled SayTap library (mask references) on Go1, A1 and Go2:
  one policy over the three robots (the canonical layout, 32 copies a robot) on the budget of one run per robot (18
  minutes, 96 copies), and, for each robot, one trained on the other two (12 minutes, 64 copies) and played on it
  zero-shot, that policy fine-tuned on each motion for a sixth of a specialist's budget (1 min, 32 copies), and a
  specialist per motion (6 min) to judge it by. Each robot's own generalist over the eight motions twice: at one
  robot's share of the fleet's budget (6 minutes, 96 copies: the three together cost what the fleet does) and at three
  times that (18 minutes, 96 copies: go1_to_fleet's generalist row until 2026-12-25, when that board's took a joint
  kernel of sigma 0.2). Against open loop (mask). The fleet issue's rows were on go1_to_fleet until 2026-12-25.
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
robots: [go1, a1, go2]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop}
  - {name: PPO generalist 96 copies (mask), retarget: mask, policy: ppo, train_on: suite, overrides: {ppo.envs: 96}}
  - {name: PPO generalist 18 min 96 copies (mask), retarget: mask, policy: ppo, train_on: suite,
     budget: {minutes: 18}, overrides: {ppo.envs: 96}}
  - {name: "PPO fleet of Go1, A1, Go2 (mask)", retarget: mask, policy: ppo, train_on: robots, budget_per: robot,
     overrides: {ppo.envs: 96}}
  - {name: PPO zero-shot from the other two (mask), retarget: mask, policy: ppo, train_on: other_robots, budget_per: robot,
     overrides: {ppo.envs: 64}}
  - {name: PPO zero-shot then fine-tuned (mask), retarget: mask, policy: ppo, init_from: PPO zero-shot from the other two (mask),
     budget: {minutes: 1}}
  - {name: PPO specialist (mask), retarget: mask, policy: ppo}
budget:
  minutes: 6
