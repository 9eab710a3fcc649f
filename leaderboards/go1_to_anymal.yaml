# Go1 trot on the 12-DoF ANYmals: no joint is dropped, the legs are twice as long. docs/leaderboards.md documents every key.
description: >
  Go1 to ANYmal (B) and ANYmal C: the SayTap "trot forward slowly" episode of the bundled sample on both 12-DoF
  ANYmals, retargeted by the paper's DoF mask (which keeps the Go1's base height, so the feet start below the floor)
  and by our foot-trajectory IK, played open loop and tracked by residual PPO. One training seed per cell on a
  fixed wall-clock budget. The joint-weighted row is the default task with the joint term's weight raised from 0.3
  to 0.4 and the contact term's lowered from 0.3 to 0.2 (docs/train.md, "ANYmal (B)"): the mask reference is not
  feasible on ANYmal (B), so its joint and contact tracking pull against each other.
dataset: sample
motions: [trot forward slowly]
robots: [anymal, anymal_c]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop}
  - {name: open loop (ik), retarget: ik, policy: open-loop}
  - {name: PPO (mask), retarget: mask, policy: ppo}
  - {name: PPO (ik), retarget: ik, policy: ppo}
  - name: PPO joint-weighted (mask)
    retarget: mask
    policy: ppo
    overrides: {rewards.weights.joints: 0.4, rewards.weights.foot_contact: 0.2}
seeds: [0]
budget:
  minutes: 10
