"""``--method mask``, the paper's retargeting: copy the joints the target has (matched by canonical role) and drop
the rest; base motion and contacts unchanged. Go1 -> Solo8 keeps HFE and KFE: the paper's 30 columns (6 base
velocities, 8 angles, 8 velocities, 4 quaternion values, 4 contacts), plus base position."""

from __future__ import annotations

import numpy as np

from ..canonical import field_columns
from ..motion import Motion
from ..robots.morphology import Morphology


def mask_retarget(source: Motion, source_robot: Morphology, target: Morphology, own_knees: bool = False) -> tuple[dict, dict]:
    """Target columns and a report. ``own_knees`` mirrors HFE and KFE of every leg whose knee bends the other way
    on the target (Solo's and ANYmal's hind legs against Go1's); the paper's plain copy leaves them as they are."""
    missing = [joint for joint in target.canonical_joints if joint not in source.canonical_joints]
    if missing:
        raise ValueError(f"motion {source.motion_id} has no {', '.join(missing)}: cannot mask it onto {target.robot}")
    data = {c: source.frames[c].to_numpy() for c in source.frames.columns if not c.startswith(("joint_", "frame", "time"))}
    mirrored = [
        leg for leg, info in target.legs.items() if own_knees and info.knee_direction != source_robot.legs[leg].knee_direction
    ]
    for field in ("joint_pos", "joint_vel"):
        for joint, column in zip(target.canonical_joints, field_columns(field, target.canonical_joints)):
            sign = -1.0 if joint.split("_")[0] in mirrored and not joint.endswith("HAA") else 1.0
            data[column] = sign * source.frames[column].to_numpy()
    dropped = [joint for joint in source.canonical_joints if joint not in target.canonical_joints]
    return data, {"dropped_joints": dropped, "mirrored_legs": mirrored}


def knee_mirror_signs(source_robot: Morphology, target: Morphology) -> np.ndarray:
    """Per target joint, -1 where ``own_knees`` mirrors it, else 1 (for tests and documentation)."""
    return np.array(
        [
            -1.0 if j.role != "HAA" and target.legs[j.leg].knee_direction != source_robot.legs[j.leg].knee_direction else 1.0
            for j in target.joints
        ]
    )
