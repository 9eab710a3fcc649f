"""Many copies of one MuJoCo model stepped together in C threads (``mujoco.rollout``), states as arrays."""

from __future__ import annotations

import numpy as np

from ..robots.mjcf import SimModel


class BatchSim:
    """Steps ``(envs, nstate)`` full-physics states under constant controls; probes single states for contacts."""

    def __init__(self, sim: SimModel, threads: int = 2):
        import mujoco
        from mujoco import rollout

        self.sim = sim
        self.model = sim.model
        self.spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
        self.nstate = mujoco.mj_stateSize(self.model, self.spec)
        self.threads = threads
        self._datas = [mujoco.MjData(self.model) for _ in range(threads)]
        self._probe = mujoco.MjData(self.model)
        self._rollout = rollout.Rollout(nthread=threads)
        self.qpos = slice(1, 1 + self.model.nq)
        self.qvel = slice(1 + self.model.nq, 1 + self.model.nq + self.model.nv)

    def state_of(self, data) -> np.ndarray:
        import mujoco

        state = np.empty(self.nstate)
        mujoco.mj_getState(self.model, data, state, self.spec)
        return state

    def step(self, states: np.ndarray, ctrl: np.ndarray, substeps: int) -> np.ndarray:
        """(envs, substeps, nstate): the states after each physics step, controls (envs, nu) held throughout.
        The solver's warm start is zeroed at the start of every call, so results do not depend on threads."""
        warmstart = np.zeros((len(states), self.model.nv))
        out, _ = self._rollout.rollout(
            self.model, self._datas, states, ctrl[:, None, :], nstep=substeps, initial_warmstart=warmstart
        )
        return out

    def probe(self, state: np.ndarray):
        """A scratch ``MjData`` at ``state`` with positions, frames and contacts computed (valid until the next call)."""
        import mujoco

        mujoco.mj_setState(self.model, self._probe, state, self.spec)
        mujoco.mj_fwdPosition(self.model, self._probe)
        return self._probe

    def close(self) -> None:
        self._rollout.close()
