"""How the policy's observations and actions hold a robot's joints (the task key ``observation.layout``).

``robot``: every joint block (angles, velocities, reference targets, the actor's memory, actions) holds the robot's
own joints in canonical order, as many as it has: a policy for that robot alone. ``canonical``: every joint block
holds the 12 canonical slots (``FL_HAA`` ... ``HR_KFE``), 0 where the robot has no joint (Solo8's HAA), the actor
also observes the robot's morphology descriptor (``robots/descriptor.py``), and the actions are 12 slots a robot
takes its own joints from. Every robot then has the same observation and action sizes, so one policy can drive
robots it was not trained on (``xfer eval RUN --robot``) and start another robot's training (``--init-from``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..canonical import CANONICAL_JOINTS
from ..robots.descriptor import morphology_descriptor
from ..robots.morphology import Morphology

LAYOUTS = {  # name -> what a joint block holds
    "robot": "the robot's own joints, canonical order (a policy for this robot only)",
    "canonical": "the 12 canonical joint slots, 0 where the robot has no joint, and the robot's morphology descriptor "
                 "(one policy for robots of any joint count)",
}
DEFAULT_LAYOUT = "robot"


@dataclass(frozen=True)
class JointLayout:
    """Where a robot's joints sit in a joint block of ``width`` values, and the features the actor observes of the
    robot itself (none in the ``robot`` layout)."""

    name: str
    slots: np.ndarray  # (dof,) each robot joint's index in a block
    width: int
    descriptor: np.ndarray

    def widen(self, values: np.ndarray) -> np.ndarray:
        """(..., dof) -> (..., width): the robot's joints in their slots, 0 elsewhere."""
        if self.width == len(self.slots):
            return values
        out = np.zeros(values.shape[:-1] + (self.width,))
        out[..., self.slots] = values
        return out

    def narrow(self, values: np.ndarray) -> np.ndarray:
        """(..., width) -> (..., dof): the robot's joints out of their slots."""
        return values if self.width == len(self.slots) else values[..., self.slots]

    def widen_actions(self, actions: np.ndarray) -> np.ndarray:
        """(envs, parts x dof) -> (envs, parts x width): actions of one or two parts (angles, then velocities)."""
        parts = actions.shape[-1] // len(self.slots)
        return self.widen(actions.reshape(len(actions), parts, -1)).reshape(len(actions), -1)

    def narrow_actions(self, actions: np.ndarray) -> np.ndarray:
        """(envs, parts x width) -> (envs, parts x dof)."""
        parts = actions.shape[-1] // self.width
        return self.narrow(actions.reshape(len(actions), parts, -1)).reshape(len(actions), -1)


def joint_layout(name: str, morphology: Morphology) -> JointLayout:
    """``morphology``'s joints in layout ``name`` (one of ``LAYOUTS``)."""
    if name == "robot":
        return JointLayout(name, np.arange(morphology.dof), morphology.dof, np.zeros(0))
    if name == "canonical":
        slots = np.array([CANONICAL_JOINTS.index(joint.canonical) for joint in morphology.joints])
        return JointLayout(name, slots, len(CANONICAL_JOINTS), morphology_descriptor(morphology))
    raise ValueError(f"unknown observation layout {name!r}; expected one of {', '.join(LAYOUTS)}")
