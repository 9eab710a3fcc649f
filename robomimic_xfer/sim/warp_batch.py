"""The ``warp`` backend: every copy of the environment stepped at once on one MuJoCo Warp device.

The same ``MjModel`` (the MjSpec build) moved to the device with ``put_model``, one Warp world per copy, the same
actuator PD at the model's 1 kHz and the same floor-contact rule as ``BatchSim``, which this class stands in for:
``step`` and ``ground_contacts`` run on the device, the single-state helpers (settling a start pose, probing one
state) stay in the C engine, so both backends start from the same states. MuJoCo Warp computes in float32, so the
two backends agree within tolerances, not bit for bit (tests/sim/test_warp_backend.py states them).
"""

from __future__ import annotations

import numpy as np

from ..errors import XferError
from ..robots.mjcf import SimModel
from .backends import import_warp
from .batch import BatchSim
from .randomization import MODEL_FIELDS

CONTACTS_PER_COPY = 48  # contact slots per world: four feet, knees and the lower legs' mesh contacts, with room
CONSTRAINT_ROWS_PER_CONTACT = 4  # a pyramidal friction cone of condim 3 has four rows


class WarpBatchSim(BatchSim):
    """``BatchSim`` on MuJoCo Warp for exactly ``envs`` copies on ``device`` (``"cuda:0"``, ``"cpu"``, ...)."""

    def __init__(self, sim: SimModel, envs: int, device: str):
        import mujoco
        import mujoco_warp as mjw

        wp = import_warp()
        super().__init__(sim, threads=1)
        self._wp, self._mjw, self.device, self.envs = wp, mjw, device, envs
        njmax = CONTACTS_PER_COPY * CONSTRAINT_ROWS_PER_CONTACT + 2 * self.model.nv  # contacts, joint limits
        data = mujoco.MjData(self.model)  # no contacts yet: every call sets its states first
        with wp.ScopedDevice(device):
            self.device_model = mjw.put_model(self.model, batch_sizes={name: envs for name in MODEL_FIELDS})
            self.device_data = mjw.put_data(self.model, data, nworld=envs, nconmax=CONTACTS_PER_COPY, njmax=njmax)
            self._state = wp.zeros((envs, self.nstate), dtype=wp.float32)
            self._trajectory: dict[int, object] = {}  # substeps -> (substeps, envs, nstate) device buffer
        self._fields = None  # the per-copy model fields last put on the device (None: every world nominal)
        self._naconmax, self._njmax = envs * CONTACTS_PER_COPY, njmax

    def _put_states(self, states: np.ndarray) -> None:
        if states.shape != (self.envs, self.nstate):
            raise ValueError(f"states {states.shape}: the warp backend was built for ({self.envs}, {self.nstate})")
        self._state.assign(states.astype(np.float32))
        self._mjw.set_state(self.device_model, self.device_data, self._state, int(self.spec))

    def step(self, states: np.ndarray, ctrl: np.ndarray, substeps: int, warmstart: np.ndarray | None = None,
             models: list | None = None, model_fields: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """``BatchSim.step`` on the device: (envs, substeps, nstate) float64 states after each physics step. Per-copy
        models come as ``model_fields`` (``randomization.MODEL_FIELDS`` name -> (envs, ...)), one world each."""
        if models is not None and model_fields is None:
            raise ValueError("the warp backend takes per-copy models as model_fields")
        wp, mjw, data = self._wp, self._mjw, self.device_data
        controls = ctrl[:, None, :] if ctrl.ndim == 2 else ctrl
        with wp.ScopedDevice(self.device):
            if model_fields is not self._fields:  # a new dict: some copies started episodes with new factors
                for name, value in (model_fields or {}).items():
                    getattr(self.device_model, name).assign(value.astype(np.float32))
                self._fields = model_fields
            self._put_states(states)
            if warmstart is None:
                data.qacc_warmstart.zero_()
            else:
                data.qacc_warmstart.assign(np.broadcast_to(warmstart, (self.envs, self.model.nv)).astype(np.float32))
            trajectory = self._trajectory.get(substeps)
            if trajectory is None:
                trajectory = self._trajectory[substeps] = wp.zeros((substeps, self.envs, self.nstate), dtype=wp.float32)
            for k in range(substeps):
                if k < controls.shape[1]:
                    data.ctrl.assign(controls[:, k].astype(np.float32))
                mjw.step(self.device_model, data)
                mjw.get_state(self.device_model, data, trajectory[k], int(self.spec))
            self._check_sizes()
            return trajectory.numpy().astype(np.float64).transpose(1, 0, 2)

    def ground_contacts(self, states: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``BatchSim.ground_contacts`` on the device: kinematics and collision detection of every copy at once."""
        wp, mjw, data = self._wp, self._mjw, self.device_data
        with wp.ScopedDevice(self.device):
            self._put_states(states)
            mjw.kinematics(self.device_model, data)
            mjw.collision(self.device_model, data)
            count = self._check_sizes()
            contact = data.contact
            owner = contact.worldid.numpy()[:count].astype(np.int64)
            geoms = contact.geom.numpy()[:count].astype(np.int64)
            points = contact.pos.numpy()[:count].astype(np.float64)
            feet = data.xpos.numpy()[:, self.foot_bodies].astype(np.float64)
        down, nonfoot = self.sim.ground_contacts_flat(owner, geoms, points, feet)
        return down, nonfoot, feet

    def sync(self) -> None:
        """Wait for the device's queued work (for timing)."""
        self._wp.synchronize_device(self.device)

    def _check_sizes(self) -> int:
        """The number of contacts found; an error where the device buffers overflowed (results would be wrong)."""
        count = int(self.device_data.nacon.numpy()[0])
        rows = int(self.device_data.nefc.numpy().max())
        if count > self._naconmax or rows > self._njmax:
            raise XferError(f"the warp backend's buffers overflowed ({count} contacts for {self._naconmax} slots, {rows} "
                            f"constraint rows for {self._njmax}): raise CONTACTS_PER_COPY in robomimic_xfer/sim/warp_batch.py")
        return count
