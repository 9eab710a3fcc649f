# The training physics rate at equal policy steps (docs/benchmarks.md, "Training physics rate"). docs/leaderboards.md
# documents every key.
description: >
  The training physics rate (`control.physics_hz`) at equal policy steps: the default task trained with physics at
  1 kHz (the models' own), 500 Hz and 250 Hz under the same 50 Hz policy, every policy evaluated at 1 kHz, on the
  trot and the bound of the bundled sample on Solo8 and ANYmal C (mask retargeting). A fixed iteration budget, not
  wall time, so every cell gets the same policy steps: what a coarser rate buys is in docs/benchmarks.md, this
  table says what it costs in fidelity. Two training seeds per cell: their spread is the noise a difference must beat.
dataset: sample
motions: [trot forward slowly, bound forward slowly]
robots: [solo8, anymal_c]
methods:
  - {name: open loop (mask), retarget: mask, policy: open-loop}
  - {name: PPO 1 kHz (mask), retarget: mask, policy: ppo}
  - {name: PPO 500 Hz (mask), retarget: mask, policy: ppo, overrides: {control.physics_hz: 500}}
  - {name: PPO 250 Hz (mask), retarget: mask, policy: ppo, overrides: {control.physics_hz: 250}}
seeds: [0, 1]
budget:
  iterations: 260
  minutes: 30
