"""Training residual imitation policies with PPO (rsl-rl-lib) on the imitation environment."""
