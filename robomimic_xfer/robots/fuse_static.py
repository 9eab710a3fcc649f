"""Links fixed to their parent fused into it, as MuJoCo's ``fusestatic`` does, the feet kept as bodies of their own.

A URDF gives every frame a link (ANYmal C has 79, for 13 moving bodies), and MuJoCo spends time on each body at
every step (kinematics, inertia, velocities). A body without joints moves with its parent, so merging it there (its
geoms moved, its inertia summed) leaves the physics as it was with fewer bodies (docs/benchmarks_training.md,
"Fused static bodies"). The feet stay: the contact rule and every foot position read their bodies
(``SimModel.foot_bodies``).
"""

from __future__ import annotations

KEEP_SENSOR = "xfer_keep_"  # MuJoCo does not fuse a body a sensor refers to: these sensors keep the feet, then go


def fuse_static(spec, compiled, keep: list[str]):
    """``spec`` (an ``MjSpec`` of a robot on a free joint; ``compiled``, its compiled model) with every jointless
    body but ``keep`` fused into the nearest body that stays, and which body each fused link went into:
    (new spec, {link: body}). ``spec`` itself is used up: it gets the keeping sensors and ``fusestatic``."""
    import mujoco

    keep = [name for name in keep if mujoco.mj_name2id(compiled, mujoco.mjtObj.mjOBJ_BODY, name) >= 0]  # others: the caller's error
    for body in keep:
        spec.add_sensor(name=KEEP_SENSOR + body, type=mujoco.mjtSensor.mjSENS_FRAMEPOS, objtype=mujoco.mjtObj.mjOBJ_BODY, objname=body)
    spec.compiler.fusestatic = True
    spec.compile()
    fused = mujoco.MjSpec.from_string(spec.to_xml())  # the compiled tree, its static bodies fused
    for sensor in list(fused.sensors):
        if sensor.name.startswith(KEEP_SENSOR):
            fused.delete(sensor)
    fused.compiler.fusestatic = False
    fused_into = _nearest_kept(compiled, {body.name for body in fused.worldbody.find_all(mujoco.mjtObj.mjOBJ_BODY)})
    return fused, {link: body for link, body in fused_into.items() if link != body}


def _nearest_kept(model, kept: set[str]) -> dict[str, str]:
    """Every body of ``model`` (before fusion) and the body it is part of after: itself if kept, else its parent's."""
    import mujoco

    names = [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body) for body in range(model.nbody)]
    into = list(range(model.nbody))
    for body in range(1, model.nbody):  # parents come before their children
        if names[body] not in kept:
            into[body] = into[model.body_parentid[body]]
    return {names[body]: names[into[body]] for body in range(1, model.nbody)}
