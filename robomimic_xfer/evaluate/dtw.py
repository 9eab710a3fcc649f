"""Dynamic time warping of two trajectories (the classic O(n m) recurrence, no window)."""

from __future__ import annotations

import numpy as np


def dtw_distance(sample: np.ndarray, reference: np.ndarray) -> float:
    """Mean per-frame distance of (n, d) ``sample`` to (m, d) ``reference`` after the best monotone time alignment:
    the least total cost over warping paths from (0, 0) to (n-1, m-1) (steps (1, 0), (0, 1), (1, 1)), divided by m.
    The frame cost is the RMS over the d coordinates, so for joint angles it is in rad, like a joint RMSE; for equal
    lengths it never exceeds the mean unaligned per-frame RMS."""
    cost = np.sqrt(np.mean(np.square(sample[:, None, :] - reference[None, :, :]), axis=-1)).tolist()
    n, m = len(cost), len(cost[0])
    previous = list(np.cumsum(cost[0]))
    for i in range(1, n):
        row = cost[i]
        current = [previous[0] + row[0]] + [0.0] * (m - 1)
        for j in range(1, m):
            current[j] = row[j] + min(previous[j - 1], previous[j], current[j - 1])
        previous = current
    return float(previous[-1] / m)
