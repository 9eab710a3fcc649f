# A fresh policy's first corrections: rsl-rl's initial actor against ones whose last layer starts 10 and 100 times
# smaller (`ppo.output_init_scale`; docs/experiments_ppo.md, "Where a fresh policy starts"). docs/leaderboards.md
# documents every key.
description: >
  Where a fresh residual policy starts: the default task's generalist over the eight motions of the bundled SayTap
  library (mask references) with rsl-rl's initial actor, whose random last layer adds corrections of about 0.08 rad RMS
  to the reference from the first step, against the same with that layer's weights scaled by 0.01 and its bias
  zeroed (`ppo.output_init_scale: 0.01`), so training starts at the open-loop playback, and by 0.1 (corrections
  of about 0.01 rad at the start). On Go1 (the source robot, where open loop already tracks closely), ANYmal (knees
  the other way, open loop full of knee contacts) and Solo8 (8 DoF, open loop far off). A fixed iteration budget
  (1500 iterations, 1.15M policy steps: 7 to 9 minutes a run here), two training seeds.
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
robots: [go1, anymal, solo8]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop}
  - {name: PPO generalist (mask), retarget: mask, policy: ppo, train_on: suite}
  - {name: "PPO generalist, output init 0.01 (mask)", retarget: mask, policy: ppo, train_on: suite,
     overrides: {ppo.output_init_scale: 0.01}}
  - {name: "PPO generalist, output init 0.1 (mask)", retarget: mask, policy: ppo, train_on: suite,
     overrides: {ppo.output_init_scale: 0.1}}
seeds: [0, 1]
budget:
  iterations: 1500
  minutes: 15
