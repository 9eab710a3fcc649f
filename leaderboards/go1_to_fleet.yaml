# The whole bundled SayTap library on every shipped robot: open loop and a generalist per robot. docs/leaderboards.md documents every key.
description: >
  Go1 to the fleet: every motion of the bundled SayTap library (the eight excerpts: trots, paces, a bound, trotting
  in place, a leg raise) on every shipped robot, retargeted by the paper's DoF mask and by our foot-trajectory IK and
  played open loop, against one PPO generalist per robot trained over all eight motions (mask references; on HyQ,
  ANYmal and ANYmal C, whose knees the Go1's angles put on the floor, also one on the IK references) and, on
  Solo8, leave-one-out PPO (each motion played by a policy trained on the seven others). Every trained run gets one
  specialist's budget (below) for all its motions: an eighth (a seventh) of what the specialists of its motions
  would get in all (`budget_per: motion`), which would take about 7 hours on 2 cores. On Go1, A1 and Go2 also one
  policy over the three robots (the canonical layout, 32 copies a robot) on the three generalists' budget together,
  and, for each of them, one trained on the other two (on their two generalists' budget) and played on it zero-shot, that policy fine-tuned on each
  motion for a sixth of a specialist's budget (1 min, 32 copies), and a specialist per motion (6 min) to judge it by.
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
robots: [go1, a1, go2, laikago, b1, hyq, solo8, solo12, anymal, anymal_c]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop}
  - {name: open loop (ik), retarget: ik, policy: open-loop}
  - {name: PPO generalist (mask), retarget: mask, policy: ppo, train_on: suite}
  - {name: PPO generalist (ik), retarget: ik, policy: ppo, train_on: suite, robots: [hyq, anymal, anymal_c]}
  - {name: PPO leave-one-out (mask), retarget: mask, policy: ppo, train_on: others, robots: [solo8]}
  - {name: "PPO fleet of Go1, A1, Go2 (mask)", retarget: mask, policy: ppo, train_on: robots, budget_per: robot,
     robots: [go1, a1, go2], overrides: {ppo.envs: 96}}
  - {name: PPO zero-shot from the other two (mask), retarget: mask, policy: ppo, train_on: other_robots, budget_per: robot,
     robots: [go1, a1, go2], overrides: {ppo.envs: 64}}
  - {name: PPO zero-shot then fine-tuned (mask), retarget: mask, policy: ppo, init_from: PPO zero-shot from the other two (mask),
     budget: {minutes: 1}, robots: [go1, a1, go2]}
  - {name: PPO specialist (mask), retarget: mask, policy: ppo, robots: [go1, a1, go2]}
budget:
  minutes: 6
