"""Many copies of one MuJoCo model stepped together in C threads (``mujoco.rollout``), states as arrays."""

from __future__ import annotations

import numpy as np

from ..robots.mjcf import SimModel


class BatchSim:
    """Steps ``(envs, nstate)`` full-physics states under constant controls in the C engine; reads every copy's
    floor contacts; settles and probes single states. The ``mujoco`` backend (``backends.py``)."""

    def __init__(self, sim: SimModel, threads: int = 2):
        import mujoco
        from mujoco import rollout

        from ..canonical import LEGS

        self.sim = sim
        self.foot_bodies = np.array([sim.foot_bodies[leg] for leg in LEGS])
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

    def step(self, states: np.ndarray, ctrl: np.ndarray, substeps: int, warmstart: np.ndarray | None = None,
             models: list | None = None, model_fields: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """(envs, substeps, nstate): the states after each physics step, controls (envs, nu) held throughout or
        (envs, substeps, nu) one per step. The solver starts from ``warmstart`` (envs, nv), zeros by default, so
        results do not depend on threads. ``models``: one ``MjModel`` per copy (domain randomisation), else this one;
        ``model_fields``: the same as arrays (what the warp backend steps; unused here)."""
        return self._rollout_step(states, ctrl, substeps, warmstart, models)

    def step_with_applied_forces(self, states: np.ndarray, ctrl: np.ndarray, applied: np.ndarray, substeps: int,
                                 warmstart: np.ndarray | None = None) -> np.ndarray:
        """``step`` with generalised forces ``applied`` (envs, nv; MuJoCo's ``qfrc_applied``) held throughout, beside
        the controls (envs, nu): a push from outside the robot, as the assisted replay's (retarget/playback.py)."""
        import mujoco

        return self._rollout_step(states, np.concatenate([ctrl, applied], axis=-1), substeps, warmstart,
                                  spec=int(mujoco.mjtState.mjSTATE_CTRL) | int(mujoco.mjtState.mjSTATE_QFRC_APPLIED))

    def _rollout_step(self, states: np.ndarray, ctrl: np.ndarray, substeps: int, warmstart: np.ndarray | None = None,
                      models: list | None = None, spec: int | None = None) -> np.ndarray:
        import mujoco

        if warmstart is None:
            warmstart = np.zeros((len(states), self.model.nv))
        controls = ctrl[:, None, :] if ctrl.ndim == 2 else ctrl
        out, _ = self._rollout.rollout(
            self.model if models is None else models, self._datas, states, controls, nstep=substeps, initial_warmstart=warmstart,
            control_spec=int(mujoco.mjtState.mjSTATE_CTRL) if spec is None else spec,
        )
        return out

    def final_warmstart(self) -> np.ndarray:
        """(1, nv): the solver's warm start after the last step of a one-copy, one-thread ``step``; passed to the next
        call, a sequence of calls steps exactly as one uninterrupted ``mj_step`` loop does."""
        if self.threads != 1:
            raise ValueError("final_warmstart needs a one-thread BatchSim")
        return self._datas[0].qacc_warmstart[None].copy()

    def settled_state(self, pose: np.ndarray, hold_s: float) -> np.ndarray:
        """The robot placed just above the floor in joint ``pose`` and held there under PD for ``hold_s``: where the
        replay and every environment episode start."""
        import mujoco

        data = mujoco.MjData(self.model)
        self.sim.standing_state(data, height_margin=0.002, pose=pose)
        steps = int(round(hold_s / self.model.opt.timestep))
        if steps == 0:
            return self.state_of(data)
        return self._rollout_step(self.state_of(data)[None], data.ctrl[None].copy(), steps)[0, -1]

    def ground_contacts(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Every copy's floor contacts at ``states`` (envs, nstate), by ``SimModel``'s one rule: feet down
        (envs, 4) bool, non-foot floor contacts (envs,) and the foot frames' world positions (envs, 4, 3)."""
        feet = np.empty((len(states), len(self.foot_bodies), 3))
        contacts = []
        for env, state in enumerate(states):
            data = self.probe(state)
            contacts.append(self.sim.contacts_of(data))
            feet[env] = data.xpos[self.foot_bodies]
        down, nonfoot = self.sim.ground_contacts_of(contacts, feet)
        return down, nonfoot, feet

    def probe(self, state: np.ndarray):
        """A scratch ``MjData`` at ``state`` with body frames and contacts computed (valid until the next call):
        kinematics and collision detection only, the contacts ``mj_step`` would find there."""
        import mujoco

        mujoco.mj_setState(self.model, self._probe, state, self.spec)
        mujoco.mj_kinematics(self.model, self._probe)
        mujoco.mj_collision(self.model, self._probe)
        return self._probe

    def close(self) -> None:
        self._rollout.close()
