# The whole bundled SayTap library on every shipped robot: open loop and a generalist per robot. docs/leaderboards.md documents every key.
description: >
  Go1 to the fleet: every motion of the bundled SayTap library (the eight excerpts: trots, paces, a bound, trotting in
  place, a leg raise) on every shipped robot, retargeted by the paper's DoF mask and by our foot-trajectory IK and
  played open loop, against one PPO generalist per robot trained over all eight motions (mask references; on HyQ,
  ANYmal and ANYmal C, whose knees the Go1's angles put on the floor, also one on the IK references, and on HyQ only
  that one: its mask references fall in every rollout, trained or not) and, on Solo8, leave-one-out PPO (each motion
  played by a policy trained on the seven others, on one specialist's budget, 6 min). Each generalist trains for 18
  minutes on 96 copies (leaderboards/generalist_budget.md: what a generalist over the eight motions needs; at one
  specialist's budget, 6 minutes on 32 copies, the Go1 generalist tracked joints worse than open loop on every motion)
  with a joint kernel of sigma 0.2 rad instead of Opt-Mimic's 0.3 (leaderboards/joint_kernel.md: it tracked joints
  better on four robots; until 2026-12-25 this board's generalists had 0.3). The fleet issue's rows (one policy over
  Go1, A1 and Go2, zero-shot from two of them, fine-tuned, and their specialists) were on this board until 2026-12-25
  and are on leaderboards/fleet_policy.md since, so that this one runs within three hours.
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
  - {name: PPO generalist joint sigma 0.2 (mask), retarget: mask, policy: ppo, train_on: suite,
     budget: {minutes: 18}, overrides: {ppo.envs: 96, rewards.sigmas.joints: 0.2},
     robots: [go1, a1, go2, laikago, b1, solo8, solo12, anymal, anymal_c]}
  - {name: PPO generalist joint sigma 0.2 (ik), retarget: ik, policy: ppo, train_on: suite,
     budget: {minutes: 18}, overrides: {ppo.envs: 96, rewards.sigmas.joints: 0.2}, robots: [hyq, anymal, anymal_c]}
  - {name: PPO leave-one-out (mask), retarget: mask, policy: ppo, train_on: others, robots: [solo8]}
budget:
  minutes: 6
