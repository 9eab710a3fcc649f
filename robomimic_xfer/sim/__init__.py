"""The imitation environment: vectorised MuJoCo copies of a robot tracking a reference motion with a residual."""
